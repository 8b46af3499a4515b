"""rhodsph.validation: the analytic references (Monaghan's ODE, Lamb frequency, viscous damping,
Laplace pressure), the error measures on particle sets with known answers, the error dataset,
and one short solver run per reference at N = 10 within stated tolerances."""
from __future__ import annotations

import math

import numpy as np
import pytest

from conftest import benchmark

import rhodsph
from rhodsph import cases, validation as V
from rhodsph.errors import InputError


def test_ellipse_ode_conserves_area_and_kinetic_energy():
    t = np.linspace(0.0, 1.5, 31)
    A, a, b = V.elliptical_drop_axes(t, A0=1.0)
    np.testing.assert_allclose(a * b, 1.0, rtol=1e-9)  # incompressible: ab = R^2
    ek = A * A * (a * a + b * b)  # kinetic energy / (pi rho0 ab / 8)
    np.testing.assert_allclose(ek, ek[0], rtol=1e-9)
    assert np.all(np.diff(a) > 0) and np.all(np.diff(A) < 0)


def test_ellipse_ode_small_time_expansion():
    # A' = 0 at t = 0 (a = b), A'' = -2 A0^3: A = A0 - A0^3 t^2, a = 1 + A0 t + A0^2 t^2/2 + O(t^3)
    A0, t = 1.7, 1e-3
    A, a, b = V.elliptical_drop_axes([t], A0=A0)[:, 0]
    assert A == pytest.approx(A0 - A0 ** 3 * t * t, abs=10 * A0 ** 4 * t ** 3)
    assert a == pytest.approx(1 + A0 * t + 0.5 * A0 * A0 * t * t, abs=5 * A0 ** 3 * t ** 3)
    assert b == pytest.approx(1 - A0 * t + 0.5 * A0 * A0 * t * t, abs=5 * A0 ** 3 * t ** 3)
    # any order of times, and the shape scales with A0 t
    r = V.elliptical_drop_axes([0.5, 0.1, 0.0], A0=1.0)
    assert r[1, 2] == 1.0 and r[1, 0] > r[1, 1]
    assert np.array_equal(V.elliptical_drop_axes([0.0], A0=1.0)[:, 0], [1.0, 1.0, 1.0])  # t = 0 alone: the initial state
    assert V.elliptical_drop_axes([0.5], A0=2.0)[1, 0] == pytest.approx(V.elliptical_drop_axes([1.0], A0=1.0)[1, 0])
    with pytest.raises(InputError, match="t must"):
        V.elliptical_drop_axes([-1.0])


def test_lamb_frequency_and_damping():
    assert V.lamb_frequency(2, 1.0) == pytest.approx(math.sqrt(6.0))
    assert V.lamb_frequency(3, 2.0, rho0=1.0, R=2.0) == pytest.approx(math.sqrt(24 * 2.0 / 8.0))
    assert V.viscous_damping(2, 0.01) == pytest.approx(0.04)
    # the paper's scene: a = 1.25, We = 9.375 gives A0 = a omega_2 = 1 (cases.oscillating_drop)
    assert 1.25 * V.lamb_frequency(2, cases.sigma_from_we(9.375)) == pytest.approx(1.0)


@pytest.mark.parametrize("n", [2, 3])
def test_exact_viscous_mode_closes_its_energy_budget(n):
    """The exact linear mode of a viscous 2D drop (validation.viscous_mode): at every instant
    dE_K/dt + dE_sigma/dt = -2 mu int e:e dA, with the velocity gradients taken by finite
    differences of the profiles (so the check does not reuse the root condition's algebra): it
    holds only if the flow solves the Stokes equations and both stress conditions. Mode 2 at
    Re = 100 is 4.6 % below the weak-damping rate 2n(n - 1)nu, and the gap closes as nu^(1/2)."""
    nu, sigma = 0.05, 1.0
    gam, om = V.viscous_mode(n, nu, sigma)
    s = complex(-gam, om)
    r = np.linspace(1e-4, 1.0, 20001)
    ur, ut = V.viscous_mode_profiles(r, s, n, nu)
    dur, dut = np.gradient(ur, r), np.gradient(ut, r)
    e_rr, e_tt, e_rt = dur, (n * ut + ur) / r, 0.5 * (dut - ut / r - n * ur / r)
    eta = ur[-1] / s
    trap = lambda f: float(np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(r)))
    for t in (0.0, 0.3, 0.9):
        e = np.exp(s * t)
        re = lambda c: (c * e).real
        dek = math.pi * trap((re(ur) * re(s * ur) + re(ut) * re(s * ut)) * r)
        des = sigma * math.pi * (n * n - 1) * re(eta) * re(s * eta)
        diss = 2.0 * nu * math.pi * trap((re(e_rr) ** 2 + re(e_tt) ** 2 + 2.0 * re(e_rt) ** 2) * r)
        assert dek + des + diss == pytest.approx(0.0, abs=2e-4 * diss)
    # the tangential stress vanishes at the surface; the weak-damping limit; the boundary-layer gap
    assert abs(dut[-1] - ut[-1] - n * ur[-1]) < 1e-3 * abs(ur[-1])
    g100, w100 = V.viscous_mode(2, 0.01, 1.0)
    assert g100 / V.viscous_damping(2, 0.01) == pytest.approx(0.954, abs=1e-3)
    assert w100 / V.lamb_frequency(2, 1.0) == pytest.approx(0.9992, abs=1e-4)
    gaps = [1.0 - V.viscous_mode(2, nu_, 1.0)[0] / V.viscous_damping(2, nu_) for nu_ in (1e-3, 1e-4)]
    assert gaps[0] / gaps[1] == pytest.approx(math.sqrt(10.0), rel=0.1)
    # scaling: sigma = 4, R = 2 is the unit problem at Ohnesorge nu sqrt(rho0/(sigma R)), times sqrt(sigma/R^3)
    g4, w4 = V.viscous_mode(n, 0.2, 4.0, R=2.0)
    g1, w1 = V.viscous_mode(n, 0.2 * math.sqrt(1.0 / 8.0), 1.0)
    assert (g4, w4) == pytest.approx((g1 * math.sqrt(0.5), w1 * math.sqrt(0.5)), rel=1e-9)


def _uniform_ellipse(a, b, n=400):
    g = (np.arange(n) + 0.5) / n * 2 - 1
    x, y = np.meshgrid(a * g, b * g)
    inside = (x / a) ** 2 + (y / b) ** 2 <= 1
    return x[inside], y[inside]


def test_semi_axis_measures_on_a_filled_ellipse():
    x, y = _uniform_ellipse(2.0, 0.5)
    am, bm = V.moment_semi_axes(x + 3.0, y - 1.0, np.ones_like(x))  # centroid removed
    assert am == pytest.approx(2.0, rel=2e-3) and bm == pytest.approx(0.5, rel=5e-3)
    # rotated by 30 degrees: the eigenvalues do not change
    c, s = math.cos(0.5236), math.sin(0.5236)
    am2, bm2 = V.moment_semi_axes(c * x - s * y, s * x + c * y, np.ones_like(x))
    assert am2 == pytest.approx(am, rel=1e-9) and bm2 == pytest.approx(bm, rel=1e-9)
    # the ring disc: extreme coordinate + dx/2 is the radius
    xd, yd, dx = cases.ring_disc(20)
    ae, be = V.extent_semi_axes(xd, yd, dx)
    assert ae == pytest.approx(1.0, abs=1e-3) and be == pytest.approx(1.0, abs=1e-2)


def test_deformation_and_fit_recover_a_damped_oscillation():
    # r = 1 + eps cos 2 theta: D = 2 eps (to first order)
    xd, yd, _ = cases.ring_disc(60)
    r, th = np.hypot(xd, yd), np.arctan2(yd, xd)
    eps = 0.01
    rr = r * (1 + eps * np.cos(2 * th))
    vol = rr ** 2 / r ** 2  # area element of the mapped disc
    assert V.deformation(rr * np.cos(th), rr * np.sin(th), vol) == pytest.approx(2 * eps, rel=0.05)
    # mode n, r = 1 + eps Re(c e^{i n theta}) in the orientation of cases.mode_phase:
    # amplitude (n + 2) eps/2, and nothing of the mode turned by pi/(2n) or of the other modes
    for n in (2, 3, 4):
        c = cases.mode_phase(n)
        for k, phase in ((n, c), (n, c * np.exp(0.5j * math.pi)), (n + 1, cases.mode_phase(n + 1))):
            rr = r * (1 + eps * (phase * np.exp(1j * k * th)).real)
            vol = rr ** 2 / r ** 2
            a = V.mode_amplitude(rr * np.cos(th), rr * np.sin(th), vol, n)
            if k == n and phase == c:
                assert a == pytest.approx(0.5 * (n + 2) * eps, rel=0.05), n
            else:
                assert abs(a) < 0.02 * eps, (n, k)
    t = np.linspace(0, 7.7, 61)
    d = 0.2 * np.exp(-0.04 * t) * np.sin(2.45 * t + 0.1) + 0.003
    w, g = V.fit_damped_oscillation(t, d, 2.3, 0.02)
    assert w == pytest.approx(2.45, rel=1e-6) and g == pytest.approx(0.04, rel=1e-5)
    assert all(map(math.isnan, V.fit_damped_oscillation(t[:3], d[:3], 2.3, 0.02)))


def test_build_and_bad_input():
    c = V.build("elliptical-drop", 10, scheme="plain")
    assert c.options["scheme"] == "plain" and math.isinf(c.Re) and math.isinf(c.We) and c.N == 10
    np.testing.assert_allclose(c.u, c.x) and np.testing.assert_allclose(c.v, -c.y)
    assert c.rho.max() > c.rho.min()  # the exact pressure rho0 A0^2 (1 - r^2)/2 through the EOS
    np.testing.assert_allclose(c.m / c.rho, math.pi / c.n)  # m/rho is the particle volume
    cap = V.build("capillary-oscillation", 10)
    assert cap.attrs["a"] == V.CAP_AMPLITUDE and cap.attrs["validation_reference"] == "capillary-oscillation"
    t_end, snaps = V.run_length("capillary-oscillation")
    assert t_end == pytest.approx(V.CAP_PERIODS * 2 * math.pi / math.sqrt(6.0)) and snaps == 60
    for bad, match in [(lambda: V.build("square", 10), "reference"), (lambda: V.build("static-drop", 3), "N"),
                       (lambda: V.build("elliptical-drop", 10, scheme="sph"), "scheme"),
                       (lambda: V.elliptical_drop(10, A0=-1.0), "A0"), (lambda: V.validation_dataset([]), "at least one")]:
        with pytest.raises(InputError, match=match):
            bad()


@pytest.fixture(scope="module")
def runs_N10():
    """One short run per reference at N = 10 with rhod, and the static drop with plain too (seconds each)."""
    import rhodsph

    out = {}
    for ref in V.REFERENCES:
        t_end, snaps = V.run_length(ref)
        for scheme in ("rhod", "plain") if ref == "static-drop" else ("rhod",):
            out[ref, scheme] = rhodsph.simulate(V.build(ref, 10, scheme=scheme), t_end=t_end, snapshots=snaps,
                                                progress=False)
    return out


# tolerances at N = 10 (measured: elliptical 0.4 %, frequency 1-2 %, pressure 10 %, damping 30-75 %)
TOLERANCE = {"elliptical-drop": 0.03, "capillary-oscillation": 0.06, "static-drop": 0.2}


@pytest.mark.parametrize("ref", V.REFERENCES)
def test_runs_at_N10_are_within_tolerance(runs_N10, ref):
    m = V.measure(runs_N10[ref, "rhod"])
    assert runs_N10[ref, "rhod"].attrs["status"] == "complete"
    assert 0 <= m["error"] < TOLERANCE[ref], m
    if ref == "elliptical-drop":
        assert m["a_exact"] == pytest.approx(V.elliptical_drop_axes([V.ELLIPSE_T_END])[1, 0])
        assert m["error_extent"] < 0.05
    if ref == "capillary-oscillation":
        assert m["gamma"] > 0 and math.isfinite(m["error_gamma"])


def test_validation_dataset(runs_N10):
    ref = "static-drop"
    ds = V.validation_dataset([runs_N10[ref, "plain"], runs_N10[ref, "rhod"]])
    assert ds["error"].dims == ("scheme", "N") and list(ds["scheme"].values) == ["rhod", "plain"]
    assert list(ds["N"].values) == [10]
    r = runs_N10[ref, "rhod"]
    assert int(ds["particle_steps"].sel(scheme="rhod", N=10)) == r.attrs["n_steps"] * r.attrs["n_particles"]
    assert float(ds["wall_time_s"].sel(scheme="rhod", N=10)) == r.attrs["wall_time_s"]
    assert float(ds["error"].sel(scheme="rhod", N=10)) == pytest.approx(V.measure(r)["error"])
    assert ds.attrs["validation_reference"] == ref
    for v in ds.data_vars:
        assert "long_name" in ds[v].attrs
    with pytest.raises(InputError, match="one reference"):
        V.validation_dataset([runs_N10[ref, "rhod"], runs_N10["elliptical-drop", "rhod"]])
    with pytest.raises(InputError, match="not a validation run"):
        V.measure(runs_N10[ref, "rhod"].assign_attrs(validation_reference="x", scene_json="{}"))


def test_drop_released_at_zero_pressure_breathes_at_the_acoustic_frequency_and_settles():
    # released at p = 0, surface tension compresses the drop: the interior pressure rings in the
    # breathing mode (period 2 pi R/(j01 c0), j01 the first zero of J0), viscosity damps it, and
    # its mean is the Laplace pressure (measured at N = 20: period 0.130 against 0.1306, mean
    # +5 %, amplitude 1.39 -> 0.29 sigma by t = 10; benchmarks/rest_pressure.py)
    bm = benchmark("rest_pressure")
    BREATHING_J01, interior_pressure, oscillation = bm.BREATHING_J01, bm.interior_pressure, bm.oscillation

    c0, t_end = 20.0, 6.0
    case = cases.static_drop(N=20, We=1.0, Re=100.0, c0=c0, symmetry="quarter", initial_pressure="zero")
    run = rhodsph.simulate(case, t_end=t_end, snapshots=600, progress=False)
    t = run.t_snap.values
    pm = interior_pressure(run, c0, 1.0) / case.sigma
    period, a_early, a_late, _ = oscillation(t, pm, t_end)
    assert period == pytest.approx(2.0 * math.pi / (BREATHING_J01 * c0), rel=0.02)
    assert a_late < 0.6 * a_early
    assert float(pm[t >= 0.6 * t_end].mean()) == pytest.approx(1.0, abs=0.08)


@pytest.mark.parametrize("scheme", ["rhod", "delta-plus"])
def test_viscous_operator_dissipates_the_potential_flow_at_the_free_surface(scheme):
    """The Monaghan-Cleary operator on a drop without surface tension carrying the mode-n
    potential flow: the flow is harmonic, so all of the viscous force sits in the kernel-truncated
    surface rows, and its power at t = 0 must approach the continuum's 4 pi mu (n - 1) A0^2
    (Lamb's dissipation method; cases.straining_drop) at first order in dx. Measured
    (benchmarks/viscous_dissipation.py): mode 2 -6.3 / -3.2 / -1.6 %, mode 3 -12.8 / -7.1 / -4.0 %
    at N = 20 / 40 / 80, for every scheme."""
    err = {}
    for mode in (2, 3):
        for N in (20, 40):
            case = cases.straining_drop(N=N, mode=mode, Re=100.0, scheme=scheme)
            run = rhodsph.simulate(case, t_end=2.5 * case.dx / case.options["c0"], snapshots=1, progress=False)
            assert run.attrs["status"] == "complete"
            err[mode, N] = abs(float(run.P_v.values[0]) / case.attrs["P_v_exact"] - 1.0)
    assert err[2, 40] < 0.05 and err[3, 40] < 0.10
    for mode in (2, 3):
        assert err[mode, 40] < 0.65 * err[mode, 20]  # first order: halves with dx
    with pytest.raises(InputError, match="mode"):
        cases.straining_drop(N=10, mode=1)
    with pytest.raises(InputError, match="A0"):
        cases.straining_drop(N=10, A0=-1.0)


@pytest.mark.parametrize("scheme, deficit_low", [("rhod", 0.3), ("delta-plus", 0.1)])
def test_capillary_modes_missing_damping_is_circulatory_csf_work_not_the_viscous_operator(scheme, deficit_low):
    """Mode 2 linearised about the drop at rest (benchmarks/csf_flutter.py --viscous-split; N = 20,
    quarter, We = 1, Re = 100, limiter=none). The balance of cycle-mean powers on the viscous
    eigenvector closes, and it puts the missing damping in the CSF's circulatory stiffness, not in
    the viscous operator: the viscous dissipation of the discrete mode is 0.954 (rhod) / 0.964
    (delta-plus) of the exact root's rate, the pressure's stiffness is symmetric, and the
    antisymmetric part of the CSF stiffness feeds 0.42 / 0.13 of it back, so that the mode damps
    at 0.57 / 0.83 of the root (physics.md §9). A viscosity off by a few per cent, or a pump that
    is not the CSF's, would fail the first or the last assertion."""
    split = benchmark("csf_flutter").viscous_split(
        20, {"symmetry": "quarter", "limiter": "none", "scheme": scheme}, 100.0, 1.0, 2)
    g, r = split["gamma"], split["nu"]
    assert r["cos2"] > 0.95 and r["omega"] == pytest.approx(split["omega"], rel=0.01)
    assert 0.93 < r["visc"][0] / g < 1.0
    assert abs(r["p_asym"][0]) < 1e-3 * g
    balance = -r["visc"][0] + r["riemann"][0] + r["csf_asym"][0] + r["p_asym"][0]
    assert abs(r["growth"] - balance) < 0.06 * g
    deficit = 1.0 + r["growth"] / g  # the share of the root's damping the mode lacks
    assert deficit > deficit_low
    assert r["csf_asym"][0] / g > 0.6 * deficit


@pytest.mark.parametrize("mode, symmetry, periods, gamma_low, omega_tol",
                         [(2, "quarter", 3, 0.82, 0.035), (3, "half", 2, 0.76, 0.02)])
def test_viscous_capillary_mode_decays_at_the_exact_linear_rate_where_viscosity_holds_the_flutter(
        mode, symmetry, periods, gamma_low, omega_tol):
    """Modes 2 and 3 (a = 0.1, We = 1) at Re = 10, `rhod`, N = 20: the fitted decay rate of the
    mode's amplitude (from half a period on, past the start's vortical transient) is 0.88 (mode 2)
    and 0.82 (mode 3) of the exact linear root, the frequency +2.3 % and -0.9 % off the root's
    (physics.md §9, converging with N to 0.91 / 0.90 at N = 40). The weak-damping rate 2n(n - 1)nu
    would read 0.73 / 0.63 of its value, and a viscosity off by a factor of two would move the
    ratio by about that factor (gamma ~ nu). Mode 3 runs on the half domain, which
    cases.mode_phase's orientation (symmetric about x = 0) makes possible: oriented as
    cos 3 theta, the half run's ghosts would carry a reversed flow and the fit would read about
    0.35 and -19 %. At Re >= 30 the surface-tension flutter pumps the mode and this does not
    hold (#13)."""
    case = cases.oscillating_drop(N=20, a=0.1, Re=10.0, We=1.0, mode=mode, symmetry=symmetry)
    g_ref, w_ref = V.viscous_mode(mode, case.mu / case.options["rho0"], case.sigma)
    period = 2 * math.pi / V.lamb_frequency(mode, case.sigma)
    run = rhodsph.simulate(case, t_end=periods * period, snapshots=20 * periods, progress=False)
    ts, m = run.t_snap.values, run.m.values
    d = np.array([V.mode_amplitude(run.x.values[k], run.y.values[k], m, mode) for k in range(ts.size)])
    late = ts >= 0.5 * period
    w, g = V.fit_damped_oscillation(ts[late], d[late], w_ref, g_ref)
    assert gamma_low < g / g_ref < 1.05
    assert abs(w / w_ref - 1) < omega_tol


@pytest.mark.parametrize("extra, held", [(("spread-force",), True), ((), False)])
def test_capillary_mode_is_not_pumped_at_re100_once_the_csf_force_is_spread(extra, held):
    """Mode 2 (a = 0.1, We = 1) at Re = 100, `rhod`, quarter, N = 30, three periods. The drop
    starts and ends near the circle, so the CSF work over the run should be about 0. Under the
    default set the surface-tension flutter pumps the mode: W_sigma ~ 2.8 E_K(0) over the run,
    all of it drained by viscosity (#13), and the fitted decay means nothing. With "spread-force"
    the CSF force no longer works on the kernel-scale velocity: W_sigma falls to 0.19 E_K(0)
    (0.10 at N = 40), and the decay rate fitted from half a period on is 0.71 of the exact root's
    (0.83 at N = 40; fitted from 0: 0.93 / 0.985), the frequency about 3 % high (+3.0 %),
    which this test bounds at 5 % (physics.md §9)."""
    from rhodsph.options import DEFAULT_CSF
    case = cases.oscillating_drop(N=30, a=0.1, Re=100.0, We=1.0, symmetry="quarter",
                                  csf_corrections=list(DEFAULT_CSF) + list(extra))
    g_ref, w_ref = V.viscous_mode(2, case.mu / case.options["rho0"], case.sigma)
    period = 2 * math.pi / V.lamb_frequency(2, case.sigma)
    run = rhodsph.simulate(case, t_end=3 * period, snapshots=60, progress=False)
    w_sigma = float(run.W_sigma.values[-1]) / float(run.E_K.values[0])  # both of the whole scene
    if not held:
        assert w_sigma > 1.0
        return
    ts, m = run.t_snap.values, run.m.values
    d = np.array([V.mode_amplitude(run.x.values[k], run.y.values[k], m, 2) for k in range(ts.size)])
    late = ts >= 0.5 * period
    w, g = V.fit_damped_oscillation(ts[late], d[late], w_ref, g_ref)
    assert w_sigma < 0.5
    assert 0.6 < g / g_ref < 1.1
    assert abs(w / w_ref - 1) < 0.05
