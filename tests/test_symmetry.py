"""Mirror symmetry (option symmetry = "half" / "quarter"): the modelled part and its mirror ghosts
give the whole scene's fields, energies and datasets."""
import math

import numpy as np
import pytest

import rhodsph
from rhodsph import cases, fields
from rhodsph.errors import InputError
from rhodsph.solver import Solver


def first_stage(case):
    s = Solver(case)
    s.dt()
    _, pw = s.rhs(s.Y, 0)
    return s, pw


@pytest.mark.parametrize("scene", ["coalescence", "oscillating-drop"])
@pytest.mark.parametrize("symmetry", ["half", "quarter"])
@pytest.mark.parametrize("scheme", ["rhod", "delta-plus"])
def test_ghosts_give_the_whole_scene_fields(scene, symmetry, scheme):
    # every field of every pass, on the modelled particles, equals the whole-domain run's on the
    # same particles; the powers are the whole scene's
    part = cases.build(scene, N=12, symmetry=symmetry, scheme=scheme)
    whole = cases.unfold(part)
    assert whole.n == part.n * (2 if symmetry == "half" else 4)
    sp, pp = first_stage(part)
    sw, pw = first_stage(whole)
    for name in fields.BY_NAME:
        a = sp.field(name)
        b = sw.field(name)[: part.n]
        scale = np.max(np.abs(b)) + 1e-300
        assert np.max(np.abs(a - b)) <= 1e-10 * scale + 1e-14, name
    for p in ("P_v", "P_N", "P_sigma", "P_corr"):
        assert getattr(pp, p) == pytest.approx(getattr(pw, p), rel=1e-9, abs=1e-12), p


def test_ghosts_give_the_whole_scene_thread_flags():
    """riemann_beta c0-band-thread's flags (rhs.thread_flags) read the ghosts' first-pass fields: a
    strip four particles thick along the y = 0 mirror (both faces in every support, one face
    modelled, the other the ghosts') flags the same particles, and gets the same force, as the
    whole strip."""
    dx = 0.05
    gx, gy = np.meshgrid((np.arange(30) + 0.5) * dx, (np.arange(2) + 0.5) * dx)
    rng = np.random.default_rng(11)
    u, v = rng.normal(0, 0.3, gx.size), rng.normal(0, 0.3, gx.size)
    part = cases.from_particles(gx.ravel(), gy.ravel(), u, v, dx, riemann_beta="c0-band-thread", symmetry="quarter")
    sp, _ = first_stage(part)
    sw, _ = first_stage(cases.unfold(part))
    inner = gx.ravel() < 30 * dx - 2 * 4.0 * dx  # two supports from the strip's end
    assert np.all(sp.field("thread")[inner] == 1.0)
    for name in ("thread", "acc_x", "acc_y"):
        a, b = sp.field(name), sw.field(name)[: part.n]
        assert np.max(np.abs(a - b)) <= 1e-10 * (np.max(np.abs(b)) + 1e-300), name


def test_quarter_run_is_the_whole_domain_run_where_that_keeps_its_symmetry():
    # without shifting nothing in the scheme switches on a threshold, the whole-domain run stays
    # mirror-symmetric to round-off, and the quarter run is the same run: energies to 1e-13
    # E_K(0), positions to 1e-13 R (measured 8e-15 and 5e-15)
    part = cases.oscillating_drop(N=12, symmetry="quarter", shifting=False)
    rq = rhodsph.simulate(part, t_end=1.0, snapshots=2, progress=False)
    rf = rhodsph.simulate(cases.unfold(part), t_end=1.0, snapshots=2, progress=False)
    ek0 = float(rf.E_K[0])
    for v in ("E_K", "E_C", "Q_diss", "W_sigma", "E_tot"):
        assert np.max(np.abs(rq[v].values - rf[v].values)) < 1e-13 * ek0, v
    for v in ("x", "y", "u", "v", "rho"):
        assert np.max(np.abs(rq[v].values[-1] - rf[v].values[-1])) < 1e-13, v


def test_quarter_run_follows_the_whole_domain_run_as_closely_as_it_keeps_its_own_symmetry():
    # with shifting, the free-surface and cap switches of Michel's law make the whole-domain run
    # drift off mirror symmetry: a round-off difference between mirror particles flips a switch
    # (positions 1e-4 R apart by t = 0.2 here, 0.1 R by t = 1); the quarter run is the symmetric
    # solution, so it differs from the whole run by about as much as the whole run differs from
    # its own mirror image, and its energies by a share of E_K(0) of that order
    part = cases.oscillating_drop(N=12, symmetry="quarter")
    rq = rhodsph.simulate(part, t_end=1.0, snapshots=2, progress=False)
    rf = rhodsph.simulate(cases.unfold(part), t_end=1.0, snapshots=2, progress=False)
    ek0 = float(rf.E_K[0])
    n = part.n
    x, y = rf.x.values[-1], rf.y.values[-1]
    own = max(np.max(np.abs(x[:n] + x[n:2 * n])), np.max(np.abs(y[:n] - y[n:2 * n])))  # vs its x-image
    diff = max(np.max(np.abs(rq.x.values[-1] - x)), np.max(np.abs(rq.y.values[-1] - y)))
    assert diff <= 3.0 * own + 1e-12
    for v in ("E_K", "E_C", "Q_diss", "W_sigma", "E_tot"):
        assert np.max(np.abs(rq[v].values - rf[v].values)) < max(1e-5, 0.1 * own) * ek0, v  # measured 4e-3 (E_K), own 0.13
    # the snapshots hold the whole drop, images included, in the unfolded order
    assert rq.sizes["particle"] == rf.sizes["particle"] == 4 * n
    assert rq.attrs["symmetry"] == "quarter" and rq.attrs["n_particles_whole"] == 4 * n
    assert float(rq.m.sum()) == pytest.approx(float(rf.m.sum()), rel=1e-12)


def test_quarter_coalescence_closes_its_energy_through_contact():
    # through the contact, where particles meet their own images across x = 0
    run = rhodsph.simulate(cases.coalescence(N=12, symmetry="quarter"), t_end=1.0, snapshots=2, progress=False)
    assert run.attrs["status"] == "complete", run.attrs["status_reason"]
    e = run.E_tot.values
    assert np.max(np.abs(e - e[0])) < 1e-3 * run.attrs["dE"]
    # the surface of the whole scene: two drops, then one merging, from the unfolded snapshots
    surf = rhodsph.levelset.surface(run)
    assert float(surf.L_F[0]) == pytest.approx(2 * 2 * math.pi, rel=0.02)
    assert int(surf.n_drops[0]) == 2 and int(surf.n_drops[-1]) == 1


def test_mirror_symmetric_filling_has_no_particle_on_a_mirror():
    x, y, dx = cases.ring_disc(20, mirror_symmetric=True)
    assert np.min(np.abs(x)) > 0.3 * dx and np.min(np.abs(y)) > 0.3 * dx
    # symmetric about both axes: the set of points maps onto itself
    key = lambda a, b: set(zip(np.round(a, 12), np.round(b, 12)))
    assert key(x, y) == key(-x, y) == key(x, -y)
    assert np.sum(math.pi / x.size * np.ones(x.size)) == pytest.approx(math.pi)


def test_a_particle_that_crosses_a_mirror_swaps_with_its_image():
    part = cases.oscillating_drop(N=12, symmetry="half")
    s = Solver(part)
    Y = s.Y.copy()
    Y[0, 0], Y[2, 0] = -0.01, -0.3
    s._reflect(Y)
    assert Y[0, 0] == 0.01 and Y[2, 0] == 0.3
    assert np.all(Y[0] > 0)


def test_symmetry_input_errors():
    with pytest.raises(InputError, match="symmetry must be one of none, half, quarter"):
        cases.coalescence(N=10, symmetry="eighth")
    x, y, dx = cases.ring_disc(10)
    with pytest.raises(InputError, match="only the modelled part"):
        cases.from_particles(x, y, 0 * x, 0 * x, dx, symmetry="half")
    keep = (x > 0) & (y > 0)
    c = cases.from_particles(x[keep], y[keep], 0 * x[keep], 0 * x[keep], dx, symmetry="quarter")
    assert c.n == int(keep.sum())
