"""The paper's two scenes (issue 5), fast low-N checks, and the CLI's handling of bad input."""
import math
import subprocess
import sys

import numpy as np
import pytest

import rhodsph
from rhodsph import cases
from rhodsph.errors import InputError


def test_coalescence_setup():
    c = cases.coalescence(N=20)
    a = c.attrs
    sigma = 1.0 / (2 - math.sqrt(2))
    assert c.We == pytest.approx(2 - math.sqrt(2)) and c.Re == 242.0
    assert np.sum(c.m / c.rho) == pytest.approx(2 * math.pi, rel=1e-12)  # ring lattice area
    assert np.sum(c.m) == pytest.approx(2 * math.pi, rel=2e-2)  # rho = rho0 + sigma/(R c0^2)
    ek0 = 0.5 * np.sum(c.m * (c.u ** 2 + c.v ** 2))
    # E_K(0) = M0 U0^2/2 = dE/2, with M0 the mass at the Laplace density rho0 + sigma/c0^2
    c0 = c.options["c0"]
    assert ek0 == pytest.approx(a["dE"] / 2 * (1 + sigma / c0 ** 2), rel=1e-12)
    assert ek0 == pytest.approx(a["dE"] / 2, rel=5e-3)
    assert a["dE"] == pytest.approx(2 * math.pi * sigma * (2 - math.sqrt(2)))
    assert a["E_sigma0"] == pytest.approx(4 * math.pi * sigma)
    assert a["E_sigma_inf"] == pytest.approx(2 * math.sqrt(2) * math.pi * sigma)
    n = a["n_left"]
    d = np.mean(c.x[n:]) - np.mean(c.x[:n])
    assert d == pytest.approx(2 + 4 / 20, abs=1e-12)  # 2R + R_W
    assert a["t0"] == pytest.approx(0.5 * 4 / 20)
    # each drop starts at its Laplace pressure sigma/R
    assert np.allclose((c.rho - 1) * c.options["c0"] ** 2, sigma)


def test_coalescence_first_touch_and_merging():
    c = cases.coalescence(N=15)
    t0 = c.attrs["t0"]
    n = c.attrs["n_left"]
    early = rhodsph.simulate(c, t_end=1.6 * t0, snapshots=32, progress=False)
    assert early.attrs["status"] == "complete", early.attrs["status_reason"]
    dx = c.dx
    touch = None
    for k in range(early.sizes["t_snap"]):
        x, y = early.x[k].values, early.y[k].values
        gap = np.min(np.hypot(x[:n, None] - x[None, n:], y[:n, None] - y[None, n:]))
        if gap < dx:
            touch = float(early.t_snap[k])
            break
    # kinematics: the outer rings are R_W + dx apart and close at 2 U0, so particles come
    # within dx at (R_W + dx - dx)/(2 U0) = t0 exactly, if the drops did not deform first
    assert touch is not None and 0.75 * t0 <= touch <= 1.5 * t0
    run = rhodsph.simulate(c, t_end=t0 + 2.0, snapshots=4, progress=False)
    assert run.attrs["status"] == "complete", run.attrs["status_reason"]
    surf = rhodsph.levelset.surface(run)
    assert int(surf.n_drops[0]) == 2
    # one drop, no spray: without "strand-tension" the single-file jets at the ends of the
    # contact line shed ~2 % of the particles (28 at N = 15) and the level set sees 2 drops
    assert int(surf.n_drops[-1]) == 1 and int(surf.n_fragments[-1]) == 0
    assert main_body_fraction(run.x[-1].values, run.y[-1].values, 2 * c.dx) == 1.0
    # physical cap: the kinetic energy can never exceed its initial value plus dE
    assert float(run.E_K.max()) <= float(run.E_K[0]) + c.attrs["dE"]


def main_body_fraction(x, y, radius):
    """Fraction of particles in the largest cluster connected by links shorter than radius."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    from rhodsph.neighbours import neighbour_list

    start, nbr = neighbour_list(x, y, radius)
    i = np.repeat(np.arange(x.size), np.diff(start))
    g = coo_matrix((np.ones(i.size), (i, nbr)), shape=(x.size, x.size))
    _, labels = connected_components(g, directed=False)
    return np.bincount(labels).max() / x.size


def test_oscillating_drop_setup():
    c = cases.oscillating_drop(N=30)
    a = c.attrs
    assert c.We == 9.375 and c.Re == 194.0
    assert a["omega2"] == pytest.approx(math.sqrt(6 / 9.375))
    assert a["A0"] == pytest.approx(1.0)  # U_ref = a omega2 = 1
    ek0 = 0.5 * np.sum(c.m / c.rho * (c.u ** 2 + c.v ** 2))
    assert ek0 == pytest.approx(math.pi / 4, rel=1e-2)
    assert a["dE"] == pytest.approx(math.pi / 4)
    # mode 2 with A0 = 1: u = x, v = -y
    np.testing.assert_allclose(c.u, c.x, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(c.v, -c.y, rtol=1e-12, atol=1e-15)
    c3 = cases.oscillating_drop(N=30, mode=3)
    z = (c3.x + 1j * c3.y) ** 2
    np.testing.assert_allclose(c3.u - 1j * c3.v, 1j * c3.attrs["A0"] * z)  # turned by pi/2


@pytest.mark.parametrize("mode, symmetry", [(2, "quarter"), (3, "half"), (4, "quarter"), (5, "half")])
def test_a_mode_is_oriented_so_that_its_mirror_run_models_its_flow(mode, symmetry):
    """The mirror run of a mode-n drop, unfolded, carries the whole-domain builder's flow
    u - i v = c A0 z^(n-1), c = mode_phase(n). An odd mode as cos(n theta) reverses under x -> -x,
    so the half run's ghosts would model another flow: it is turned by pi/2, and refused on a
    quarter."""
    whole = cases.unfold(cases.oscillating_drop(N=20, a=0.1, We=1.0, mode=mode, symmetry=symmetry))
    z = whole.x + 1j * whole.y
    c = cases.mode_phase(mode)
    assert abs(c) == 1.0 and (c.real == 1.0 if mode % 2 == 0 else c.real == 0.0)
    np.testing.assert_allclose(whole.u - 1j * whole.v, c * whole.attrs["A0"] * z ** (mode - 1), atol=1e-12)
    if mode % 2:
        for build in (cases.oscillating_drop, cases.straining_drop):
            with pytest.raises(InputError, match="quarter"):
                build(N=10, mode=mode, symmetry="quarter")


def test_a_symmetric_builder_refuses_a_scene_its_mirrors_do_not_map_onto_itself():
    x, y, dx = cases.ring_disc(16, mirror_symmetric=True)
    args = (dx, 10.0, 1.0, 16, {})
    for u, v, which in ((np.ones_like(x), 0 * x, "u"), (0 * x, x, "v")):  # uniform u; v odd in x
        with pytest.raises(InputError, match=f"{which} is not mirror-symmetric about x = 0"):
            cases._finalise("test", x, y, u, v, *args, symmetry="half")
    with pytest.raises(InputError, match="particles are not mirror-symmetric"):
        cases._finalise("test", x + 0.1 * dx, y, 0 * x, 0 * x, *args, symmetry="half")
    with pytest.raises(InputError, match="p is not mirror-symmetric about y = 0"):
        cases._finalise("test", x, y, 0 * x, 0 * x, *args, p=1.0 + y, symmetry="quarter")
    c = cases._finalise("test", x, y, x * y * y, y * x * x, *args, p=1.0 + x * x, symmetry="quarter")
    assert c.n == x.size // 4  # u odd in x and even in y, v the other way round: a quarter scene


def test_oscillating_drop_stretches_without_energy_injection():
    c = cases.oscillating_drop(N=15)
    run = rhodsph.simulate(c, t_end=5.0, snapshots=20, progress=False)
    assert run.attrs["status"] == "complete", run.attrs["status_reason"]
    half = 0.5 * c.attrs["period"]
    aspect = []
    for k in range(run.sizes["t_snap"]):
        if float(run.t_snap[k]) <= half:
            x, y = run.x[k].values, run.y[k].values
            aspect.append(np.ptp(x) / np.ptp(y))
    assert max(aspect) > 2.0
    ek = run.E_K.values
    t = run.t.values
    assert np.all(ek[t > 0.1] <= ek[0] + float(run.E_C[0]))


def test_break_up_thread_thins_to_3dx_and_breaks_while_the_bulbs_return():
    # physics.md section 4's bar at low N: the thread must thin smoothly and break only when
    # it is a few particles thick (measured at N = 20: 2-3 dx from t = 3.8, a single file from
    # 4.5, the level set sees two pieces at 4.9; before the "same-face" correction the neck
    # collapsed at ~6 dx, t ~ 3.7), after the maximum elongation (t ~ 4.3 here), so that the
    # bulbs are already moving back toward each other and can reconnect.
    from rhodsph.analysis import thread_thickness

    c = cases.oscillating_drop(N=20)
    run = rhodsph.simulate(c, t_end=5.4, snapshots=54, progress=False)
    assert run.attrs["status"] == "complete", run.attrs["status_reason"]
    surf = rhodsph.levelset.surface(run)
    nd = surf.n_drops.values
    k = int(np.argmax(nd > 1))
    assert nd[k] > 1, "the thread did not break by t = 5.4"
    t_break = float(run.t_snap[k])
    dx = c.dx
    thick = [thread_thickness(run.x[j].values, run.y[j].values, dx) for j in range(k)]
    t = run.t_snap.values[:k]
    assert max(th for th, tt in zip(thick, t) if tt >= 3.0) > 4.5  # a real thread at t = 3 ...
    assert min(thick) <= 3.0  # ... thinned to at most 3 dx before it broke
    assert 4.3 <= t_break <= 5.4
    right = run.x[k].values > 0
    m = run.m.values
    assert np.sum(m[right] * run.u[k].values[right]) < 0.0  # the right bulb is on its way back
    assert float(run.E_K.max()) <= float(run.E_K[0]) + float(run.E_C[0])


def test_re_and_we_reach_the_run():
    a = cases.oscillating_drop(N=10, Re=194.0)
    b = cases.oscillating_drop(N=10, Re=300.0)
    assert a.mu == pytest.approx(1 / 194) and b.mu == pytest.approx(1 / 300)
    for name in ("x", "y", "u", "v", "rho", "m"):
        assert np.array_equal(getattr(a, name), getattr(b, name))
    assert a.options == b.options and a.attrs == b.attrs and a.We == b.We
    ra = rhodsph.simulate(a, t_end=0.02, snapshots=1, progress=False)
    rb = rhodsph.simulate(b, t_end=0.02, snapshots=1, progress=False)
    assert ra.attrs["mu"] == pytest.approx(1 / 194) and rb.attrs["mu"] == pytest.approx(1 / 300)
    assert ra.attrs["sigma"] == rb.attrs["sigma"] == pytest.approx(1 / 9.375)
    assert float(ra.P_v[0]) != float(rb.P_v[0])


def cli(*args):
    return subprocess.run([sys.executable, "-m", "rhodsph.cli", *args], capture_output=True, text=True)


@pytest.mark.parametrize("args,word", [
    (["case", "droplet", "--N", "10", "-o", "x.nc"], "known cases: coalescence, oscillating-drop, static-drop"),
    (["case", "coalescence", "--N", "3", "-o", "x.nc"], "N"),
    (["case", "coalescence", "--N", "ten", "-o", "x.nc"], "N"),
    (["case", "oscillating-drop", "--N", "10", "--set", "a=-1", "-o", "x.nc"], "a (the linear amplitude)"),
    (["case", "static-drop", "--N", "10", "--set", "colour=red", "-o", "x.nc"], "valid keys"),
    (["run", "missing.nc", "--t-end", "1", "-o", "r.nc"], "missing.nc"),
    (["figure", "fig9", "a.nc", "-o", "f.png"], "known figures"),
])
def test_cli_bad_input_is_one_sentence_exit_2(tmp_path, args, word):
    args = [a if not a.endswith(".nc") else str(tmp_path / a) for a in args]
    res = cli(*args)
    assert res.returncode == 2
    assert word in res.stderr and "Traceback" not in res.stderr
    assert len(res.stderr.strip().splitlines()) == 1


def test_cli_case_run_info_roundtrip(tmp_path):
    case, run = tmp_path / "case.nc", tmp_path / "run.nc"
    assert cli("case", "static-drop", "--N", "8", "--We", "1", "--set", "scheme=delta-plus", "-o", str(case)).returncode == 0
    res = cli("run", str(case), "--t-end", "0.05", "--snapshots", "2", "--no-progress", "-o", str(run))
    assert res.returncode == 0, res.stderr
    ds = rhodsph.io.read(run)
    assert ds.attrs["scheme"] == "delta-plus" and ds.attrs["We"] == 1.0 and ds.attrs["status"] == "complete"
    info = cli("info", str(run))
    assert info.returncode == 0 and "energy closure" in info.stdout and "delta-plus" in info.stdout


def test_analysis_helpers_on_known_shapes():
    import xarray as xr

    from rhodsph import analysis

    dx = 0.05
    gx = np.arange(-2, 2, dx)
    x = np.concatenate([gx, gx, gx])
    y = np.concatenate([np.zeros_like(gx), np.full_like(gx, dx), np.full_like(gx, 2 * dx)])
    assert analysis.thread_thickness(x, y, dx) == pytest.approx(3.0)
    keep = np.abs(x) > 0.2  # a cut thread: empty columns
    assert analysis.thread_thickness(x[keep], y[keep], dx) == 0.0
    s = xr.Dataset({"n_drops": ("t_snap", [1, 1, 3, 3, 1])}, coords={"t_snap": [0, 1, 2, 3, 4]})
    assert analysis.drop_events(s) == ([2.0], [4.0])

    # the particles part from the first snapshot of the empty-column run that lasts to t_max; a
    # column that empties for one snapshot and fills again (a stretched neck's lattice) is no part
    cut = np.where(keep, x, 3.0)  # the cut's particles moved off the thread, beyond its end
    xs = np.array([x, cut, x, cut, cut])
    ys = np.array([y] * 5)
    run = xr.Dataset({"x": (("t_snap", "particle"), xs), "y": (("t_snap", "particle"), ys)},
                     coords={"t_snap": [0.0, 1.0, 2.0, 3.0, 4.0]}, attrs={"dx": dx})
    assert analysis.particles_part(run, 4.0) == 3.0
    assert analysis.particles_part(run, 1.0) == 1.0
    assert analysis.particles_part(run, 2.0) is None
    assert analysis.thread_before_breakup(run, 4.0) == (3.0, pytest.approx(3.0))


def test_sigma_and_mu_from_the_dimensionless_groups():
    assert cases.sigma_from_we(4.0) == 0.25 and cases.mu_from_re(200.0) == 0.005
    assert cases.sigma_from_we(math.inf) == 0.0 and cases.mu_from_re(math.inf) == 0.0
    c = cases.static_drop(N=10, We=4.0, Re=math.inf)
    assert c.sigma == 0.25 and c.mu == 0.0
    assert c.attrs["p_laplace"] == 0.25 and c.attrs["E_sigma0"] == pytest.approx(2 * math.pi * 0.25)
    assert cases.static_drop(N=10, We=math.inf).attrs["dE"] == 1.0  # no surface tension: dE = 1


@pytest.mark.parametrize("build", [
    lambda: cases.coalescence(N=3),
    lambda: cases.oscillating_drop(N=10, We=math.inf),
    lambda: cases.static_drop(N=10, c0=-1.0),
    lambda: cases.static_drop(N=10, csf_corrections=["same-face", "bogus"]),
    lambda: cases.build("nope", N=10),
], ids=["N", "We-inf", "c0", "csf", "name"])
def test_bad_input_is_an_input_error_and_a_value_error(build):

    with pytest.raises(InputError) as info:
        build()
    assert isinstance(info.value, ValueError)


@pytest.mark.parametrize("mirror", [False, True])
def test_ring_disc_positions_are_machine_independent(mirror):
    """Each ring's particles sit at r (cos th, sin th) with the C library's cos and sin, bit for bit,
    not numpy's ufuncs (whose implementation numpy may pick by the CPU's SIMD features), so a run
    starts from the same bits on any x86-64; the filling is a disc of radius R (area pi R^2)."""
    N = 9
    x, y, dx = cases.ring_disc(N, mirror_symmetric=mirror)
    i = 0
    for k in range(N):
        r = (k + 0.5) * dx
        n = 4 * max(1, round(2 * math.pi * r / dx / 4)) if mirror else max(1, round(2 * math.pi * r / dx))
        off = 0.5 if mirror else 0.5 * (k % 2)
        for j in range(n):
            th = 2.0 * math.pi * (j + off) / n
            assert (x[i], y[i]) == (r * math.cos(th), r * math.sin(th))
            i += 1
    assert i == x.size
    assert np.max(np.hypot(x, y)) == pytest.approx(1.0 - dx / 2, rel=1e-14)


def test_compressible_energy_is_the_eos_integral():
    """E_C = sum m c0^2 (ln r + 1/r - 1), r = rho/rho0, with the C library's log (machine-independent
    bits), and to second order sum m p^2 / (2 rho0^2 c0^2) for small compressions."""
    from rhodsph.eos import compressible_energy

    rho = 1.0 + np.linspace(-1e-3, 1e-3, 101)
    m = np.full(rho.size, 0.01)
    c0 = 20.0
    exact = sum(0.01 * c0 * c0 * (math.log(r) + 1.0 / r - 1.0) for r in rho)
    assert compressible_energy(m, rho, 1.0, c0) == pytest.approx(exact, rel=1e-13)
    p = c0 * c0 * (rho - 1.0)
    assert compressible_energy(m, rho, 1.0, c0) == pytest.approx(np.sum(m * p * p) / (2 * c0 * c0), rel=2e-3)
