"""Core solver physics: conservation, the exact energy budget, determinism, where schemes fail."""
import math

import numpy as np
import pytest

import rhodsph
from rhodsph import cases
from rhodsph.kernel import w_np
from rhodsph.neighbours import neighbour_list
from rhodsph.fields import Y_U
from rhodsph.solver import ENERGY_GUARD, Solver
from rhodsph.terms import continuity, riemann

from conftest import lattice, pairs

SCHEMES = ["rhod", "delta-plus", "plain"]


def rotating_drop(N, omega=1.0, **opts):
    x, y, dx = cases.ring_disc(N)
    return cases.from_particles(x, y, -omega * y, omega * x, dx, volume=math.pi / x.size, **opts)


def test_psi_and_unlimited_muscl_jump_vanish_on_linear_density():
    dx = 0.05
    x, y = lattice(12, dx, jitter=0.3)
    rho = 1.0 + 0.02 * x - 0.03 * y
    g = np.array([0.02, -0.03])
    i, j, _ = pairs(x, y, 4 * dx)
    worst_psi = worst_jump = 0.0
    biggest_raw = 0.0
    for a, b in zip(i[:400], j[:400]):
        r = math.hypot(x[b] - x[a], y[b] - y[a])
        s = np.array([x[b] - x[a], y[b] - y[a]]) / r
        gs = float(g @ s)
        psi_s = continuity.psi_dot_s(rho[b] - rho[a], r, gs, gs)
        rl, rr = riemann.reconstruct(rho[a], rho[b], gs * r, gs * r, 3)  # 3 = unlimited
        worst_psi = max(worst_psi, abs(psi_s))
        worst_jump = max(worst_jump, abs(rr - rl))
        biggest_raw = max(biggest_raw, abs(2 * (rho[b] - rho[a]) / r))
        # the unlimited jump is exactly psi.x_ji / 2 for any field: check on a perturbed one
        rb = rho[b] + 1e-3
        rl2, rr2 = riemann.reconstruct(rho[a], rb, gs * r, gs * r, 3)
        assert (rr2 - rl2) == pytest.approx(0.5 * r * continuity.psi_dot_s(rb - rho[a], r, gs, gs), abs=1e-14)
    assert biggest_raw > 1e-2  # the field is not trivially flat
    assert worst_psi < 1e-12 and worst_jump < 1e-14


def test_limiters_are_tvd_and_symmetric():
    for kind in range(3):
        assert riemann.limit(1.0, -1.0, kind) == 0.0
        for a, b in [(1.0, 2.0), (0.3, 0.1), (-2.0, -0.5)]:
            lim = riemann.limit(a, b, kind)
            assert lim == pytest.approx(riemann.limit(b, a, kind))
            assert abs(lim) <= 2 * min(abs(a), abs(b)) + 1e-15
    assert riemann.limit(1.0, 3.0, 0) == pytest.approx(1.5)   # van Leer: harmonic mean
    assert riemann.limit(1.0, 3.0, 1) == pytest.approx(1.0)   # minmod
    assert riemann.limit(0.7, -5.0, 3) == 0.7                  # unlimited


def test_van_leer_reconstruction_stays_finite_and_bounded_ahead_of_an_acoustic_front():
    """The reconstruction is homogeneous of degree one in (q, slopes) wherever doubles resolve it,
    and its midpoint states lie between q_i and q_j (TVD). Ahead of an acoustic front the velocity
    and its gradient are ~1e-170 (a drop released at p = 0 at N = 80 reaches them by step 3),
    where the branch-free van Leer's shared denominator (|a| + |b|)(|c| + |b|) underflows to 0
    and a single division would give NaN: there it must stay finite and bounded."""
    pairs_ = [(0.0, 3e-3, 1e-3, 2e-3), (1e-3, 0.0, 4e-3, -1e-3), (0.0, 0.0, 0.0, 0.0), (2e-3, 1e-3, 0.0, 5e-3),
              (0.0, 1e-3, 0.0, 0.0)]
    for qi, qj, gi, gj in pairs_:
        ref = riemann.reconstruct(qi, qj, gi, gj, 0)
        assert ref == pytest.approx((qi + 0.5 * riemann.limit(gi, qj - qi, 0), qj - 0.5 * riemann.limit(gj, qj - qi, 0)))
        for scale in (1e-100, 1e-150, 1e-160, 1e-170):
            got = riemann.reconstruct(qi * scale, qj * scale, gi * scale, gj * scale, 0)
            lo, hi = min(qi, qj) * scale, max(qi, qj) * scale
            assert all(math.isfinite(g) and lo <= g <= hi for g in got), (scale, qi, qj, gi, gj, got)
            if scale >= 1e-100:  # the slopes' products are normal doubles: exact scaling
                assert got == pytest.approx((ref[0] * scale, ref[1] * scale), rel=1e-12, abs=0.0)


@pytest.mark.parametrize("scheme,ale", [(s, False) for s in SCHEMES] + [("rhod", True), ("delta-plus", True)])
def test_rotating_viscous_drop_closes_energy(scheme, ale):
    case = rotating_drop(20, Re=50.0, scheme=scheme, ale=ale)
    run = rhodsph.simulate(case, t_end=1.0, snapshots=1, progress=False)
    assert run.attrs["status"] == "complete", run.attrs["status_reason"]
    ek0 = float(run.E_K[0])
    drift = float(np.max(np.abs(run.E_tot - run.E_tot[0])))
    assert drift < 1e-4 * ek0
    # viscous power is never positive, and it is not trivially zero
    assert float(run.P_v.max()) <= 1e-14 * ek0
    assert float(run.P_v.min()) < -1e-5 * ek0
    # mass: particle masses are fixed and sum to the disc area (ring lattice: exact by construction)
    assert float(run.m.sum()) == pytest.approx(math.pi, rel=1e-12)


def test_ale_terms_are_the_transport_by_the_shifting_velocity():
    """On a regular lattice with u = A x and rho linear, the ALE terms of a shifting velocity du
    are (du.grad) u and du.grad rho in the bulk (shifting.ale_pair, rhs.pass_ale)."""
    from rhodsph import rhs
    from rhodsph.fields import Y_RHO, Y_U, Y_V, Y_X, Y_Y
    from rhodsph.solver import Solver

    dx = 0.05
    x, y = lattice(30, dx)
    A = np.array([[0.3, -0.5], [0.2, 0.1]])
    u, v = A[0, 0] * x + A[0, 1] * y, A[1, 0] * x + A[1, 1] * y
    case = cases.from_particles(x, y, u, v, dx, volume=dx * dx, Re=100.0)
    g_rho = np.array([0.01, -0.02])
    case.rho[:] = 1.0 + g_rho[0] * x + g_rho[1] * y
    case.m[:] = case.rho * dx * dx
    s = Solver(case)
    s.rhs(s.Y, 0)  # the pair geometry of this state
    Y = s.Y
    n = s.n
    bulk = (np.abs(Y[Y_X]) < 0.45) & (np.abs(Y[Y_Y]) < 0.45)  # 5 dx inside the patch's edge
    assert bulk.sum() > 300
    rng = np.random.default_rng(5)
    for du in (np.array([0.1, -0.05]), rng.standard_normal(2)):
        dux, duy = np.full(n, du[0]), np.full(n, du[1])
        ax, ay, drho, power = (np.empty(n) for _ in range(4))
        rho = Y[Y_RHO]
        rhs.pass_ale(Y[Y_X], Y[Y_Y], Y[Y_U], Y[Y_V], rho, s.m, s.m / rho, s.start, s.stop_in, s.nbr_in, s.h, dux, duy,
                     s.rho0, s.c0, n, ax, ay, drho, power)
        want = A @ du
        tol = 5e-3 * np.abs(want).max()
        assert np.abs(ax[bulk] - want[0]).max() < tol and np.abs(ay[bulk] - want[1]).max() < tol
        assert np.abs(drho[bulk] - g_rho @ du).max() < 5e-3 * abs(g_rho @ du)
        # the power is that of the two additions on E_K + E_C
        p = s.c0 ** 2 * (rho - s.rho0)
        np.testing.assert_allclose(power, s.m * (Y[Y_U] * ax + Y[Y_V] * ay) + s.m * p / rho ** 2 * drho,
                                   rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize("scheme,shifting", [("plain", False), ("delta-plus", False)])
def test_linear_momentum_conserved_to_roundoff(scheme, shifting):
    x, y, dx = cases.ring_disc(15)
    rng = np.random.default_rng(3)
    u, v = 0.01 * rng.standard_normal(x.size), 0.01 * rng.standard_normal(x.size)
    case = cases.from_particles(x, y, u, v, dx, volume=math.pi / x.size, Re=100.0,
                                scheme=scheme, shifting=shifting, cfl=0.25)
    # compressed start (p = 4): for t < R/(5 c0) no negative pressure appears, so delta-plus'
    # tensile control (which is not antisymmetric) stays off
    case.rho[:] = 1.01
    case.m[:] = case.rho * math.pi / x.size
    run = rhodsph.simulate(case, t_end=0.01, snapshots=1, progress=False)
    assert float(run.p.min()) > 0 and run.attrs["n_steps"] >= 5
    m = run.m.values
    px0, py0 = np.sum(m * run.u[0].values), np.sum(m * run.v[0].values)
    px1, py1 = np.sum(m * run.u[-1].values), np.sum(m * run.v[-1].values)
    scale = np.sum(m * np.hypot(run.u[-1].values, run.v[-1].values))
    assert scale > 1e-3
    assert abs(px1 - px0) < 1e-13 and abs(py1 - py0) < 1e-13


def test_bitwise_identical_with_one_and_two_threads():
    case = cases.oscillating_drop(N=12, scheme="rhod")
    a = rhodsph.simulate(case, t_end=0.1, snapshots=1, threads=1, progress=False)
    b = rhodsph.simulate(case, t_end=0.1, snapshots=1, threads=2, progress=False)
    assert a.attrs["threads"] == 1 and b.attrs["threads"] == 2
    for name in ("x", "y", "u", "v", "rho"):
        assert np.array_equal(a[name].values, b[name].values), name
    for name in ("E_K", "E_C", "W_sigma", "Q_diss", "E_tot"):
        assert np.array_equal(a[name].values, b[name].values), name


def pressure_noise(run, k=-1):
    """RMS of p minus its Shepard-smoothed value, relative to the RMS pressure."""
    x, y, p = run.x[k].values, run.y[k].values, run.p[k].values
    dx = run.attrs["dx"]
    h = 2 * dx
    start, nbr = neighbour_list(x, y, 2 * h)
    i = np.repeat(np.arange(x.size), np.diff(start))
    wij = w_np(np.hypot(x[i] - x[nbr], y[i] - y[nbr]), h)
    w0 = w_np(0.0, h)
    num = np.bincount(i, wij * p[nbr], minlength=x.size) + w0 * p
    den = np.bincount(i, wij, minlength=x.size) + w0
    smooth = num / den
    return float(np.sqrt(np.mean((p - smooth) ** 2)) / np.sqrt(np.mean(p ** 2)))


def test_stretching_drop_plain_fails_where_rhod_and_delta_stay_smooth():
    x, y, dx = cases.ring_disc(20)
    noise = {}
    status = {}
    for scheme in SCHEMES:
        case = cases.from_particles(x, y, x, -y, dx, volume=math.pi / x.size, scheme=scheme)
        run = rhodsph.simulate(case, t_end=0.6, snapshots=2, progress=False)
        status[scheme] = run.attrs["status"]
        noise[scheme] = pressure_noise(run)
    assert status["rhod"] == "complete" and status["delta-plus"] == "complete"
    # plain is noisy (or already unstable); the stabilised schemes are several times smoother
    assert status["plain"] == "unstable" or noise["plain"] > 3 * max(noise["rhod"], noise["delta-plus"])
    assert noise["rhod"] < 0.3 and noise["delta-plus"] < 0.3


@pytest.mark.parametrize("bad,match", [
    (dict(scheme="sph"), "scheme"), (dict(c0=-1.0), "c0"), (dict(c0=float("nan")), "c0"),
    (dict(cfl=0.0), "cfl"), (dict(kernel_ratio=1.0), "kernel_ratio"), (dict(limiter="x"), "limiter"),
    (dict(riemann_beta="roe"), "riemann_beta"), (dict(bogus=1), "bogus"),
])
def test_bad_options_raise_naming_the_option(bad, match):
    x, y, dx = cases.ring_disc(6)
    with pytest.raises(ValueError, match=match):
        cases.from_particles(x, y, 0 * x, 0 * y, dx, **bad)


def test_bad_arrays_and_run_arguments():
    x, y, dx = cases.ring_disc(6)
    z = np.zeros_like(x)
    with pytest.raises(ValueError, match="x"):
        cases.from_particles(np.where(x > 0, np.nan, x), y, z, z, dx)
    with pytest.raises(ValueError, match="equal length"):
        cases.from_particles(x, y[:-1], z, z, dx)
    with pytest.raises(ValueError, match="dx"):
        cases.from_particles(x, y, z, z, 0.0)
    with pytest.raises(ValueError, match="at least"):
        cases.from_particles(x[:5], y[:5], z[:5], z[:5], dx)
    case = cases.from_particles(x, y, z, z, dx)
    with pytest.raises(ValueError, match="t_end"):
        rhodsph.simulate(case, t_end=0.0, progress=False)
    with pytest.raises(ValueError, match="snapshots"):
        rhodsph.simulate(case, t_end=1.0, snapshots=0, progress=False)
    with pytest.raises(ValueError, match="Re"):
        cases.static_drop(N=10, Re=-1.0)
    with pytest.raises(ValueError, match="N"):
        cases.static_drop(N=3)


def test_unstable_run_stops_keeps_last_good_state_and_says_so(tmp_path):
    # cfl = 3 is 1.2 times every scheme's linear RK4 limit (2.5): rhod's grid-scale mode grows
    # until a guard trips, near t = 1.1. Which guard trips first, the density's or the energy's,
    # follows the rounding of the passes, which depends on the CPU, so either is accepted
    case = cases.oscillating_drop(N=10, scheme="rhod", c0=20.0, cfl=3.0)
    path = tmp_path / "run.nc"
    run = rhodsph.simulate(case, t_end=1.5, snapshots=5, path=path, progress=False)
    assert run.attrs["status"] == "unstable"
    reason = run.attrs["status_reason"]
    assert ("density" in reason or "E_tot moved" in reason) and "t =" in reason
    # the last good state still closes its energy to within the guard
    e_scene = float(run.E_K[0] + run.E_C[0]) + case.attrs["E_sigma0"]
    assert abs(float(run.E_tot[-1] - run.E_tot[0])) <= ENERGY_GUARD * e_scene
    # no NaN anywhere: the energy rows and the snapshots stop at the last good state
    for name in ("E_K", "E_C", "E_tot", "W_sigma", "Q_diss", "x", "y", "u", "v", "rho", "p"):
        assert np.all(np.isfinite(run[name].values)), name
    t_last = float(run.t_snap[-1])
    assert t_last == pytest.approx(float(run.t[-1])) and t_last < 1.5
    assert float(run.rho[-1].min()) >= 0.5 and float(run.rho[-1].max()) <= 1.5
    on_disk = rhodsph.io.read(path)
    assert on_disk.attrs["status"] == "unstable" and not list(tmp_path.glob("*.part"))


def test_energy_guard_rejects_the_step_that_moves_e_tot_past_it_and_keeps_the_state_before(monkeypatch, tmp_path):
    """The energy guard (simulate, solver.ENERGY_GUARD) on a run whose closure is fine at the real
    guard: tightened to half the run's own largest E_tot drift, it must reject the step that moves
    E_tot past it, stop the run there as unstable with the reason, and keep and write the state
    before that step (every energy row inside the tightened guard)."""
    import sys

    sim = sys.modules["rhodsph.simulate"]  # the module (rhodsph.simulate is also the function's name)
    case = cases.oscillating_drop(N=10, scheme="rhod")
    full = rhodsph.simulate(case, t_end=0.2, snapshots=2, progress=False)
    assert full.attrs["status"] == "complete"
    e_scene = float(full.E_K[0] + full.E_C[0]) + case.attrs["E_sigma0"]
    drift = np.abs(full.E_tot.values - full.E_tot.values[0]) / e_scene
    assert 0.0 < drift.max() < 1e-3 * ENERGY_GUARD  # far inside the real guard
    tight = 0.5 * drift.max()
    monkeypatch.setattr(sim, "ENERGY_GUARD", tight)
    path = tmp_path / "run.nc"
    run = rhodsph.simulate(case, t_end=0.2, snapshots=2, path=path, progress=False)
    assert run.attrs["status"] == "unstable" and "E_tot moved" in run.attrs["status_reason"]
    assert run.attrs["n_steps"] < full.attrs["n_steps"]
    assert np.all(np.abs(run.E_tot.values - run.E_tot.values[0]) <= tight * e_scene)
    assert float(run.t[-1]) < 0.2 and rhodsph.io.read(path).attrs["status"] == "unstable"


def test_riemann_betas_dissipate_the_pairs_they_name():
    """riemann.solve: c0-approaching is c0 on an approaching pair and the limiter (no
    dissipation) on a separating one, c0-band c0 on a band pair and the limiter elsewhere; and
    the options give different right-hand sides in the solver (each reaches its own pair loop)."""
    rho_l, rho_r, rho0, c0 = 1.001, 1.0005, 1.0, 20.0
    for ul, ur in ((0.3, 0.1), (0.1, 0.3)):  # approaching, then separating
        for in_band in (False, True):
            out = {b: riemann.solve(rho_l, rho_r, ul, ur, rho0, c0, 1.0, k, in_band)
                   for k, b in enumerate(riemann.BETAS)}
            assert out["c0-approaching"] == (out["c0"] if ul > ur else out["zhang-hu-adams"])
            assert out["c0-band"] == (out["c0"] if in_band else out["zhang-hu-adams"])
            assert out["c0-band-thread"] == out["c0-band"]  # the thread test is the caller's, in in_band
            if ul < ur:  # no dissipation: p* is the mean pressure
                assert out["zhang-hu-adams"][1] == pytest.approx(0.5 * c0 * c0 * (rho_l + rho_r - 2.0 * rho0))
    x, y, dx = cases.ring_disc(10)
    rng = np.random.default_rng(3)
    u, v = rng.normal(0, 0.3, x.size), rng.normal(0, 0.3, x.size)
    acc = {}
    for b in riemann.BETAS:
        s = Solver(cases.from_particles(x, y, u, v, dx, riemann_beta=b, We=math.inf, Re=math.inf))
        K, _ = s.rhs(s.Y, 0)
        acc[b] = K[Y_U].copy()
    names = list(acc)
    for i in range(len(names)):
        for j in range(i + 1, len(names)):
            if {names[i], names[j]} == {"c0-band", "c0-band-thread"}:
                # a resolved disc has no thread: the two are the same there (the strip test below),
                # to rounding (c0-band has a vector instance of its own, c0-band-thread the general one)
                assert np.abs(acc[names[i]] - acc[names[j]]).max() <= 1e-12 * np.abs(acc[names[i]]).max()
                continue
            assert not np.array_equal(acc[names[i]], acc[names[j]]), (names[i], names[j])


def _riemann_accelerations(x, y, u, v, dx, betas, field):
    """({beta: (acc_x, acc_y)} of one right-hand side per riemann_beta with no viscosity and no
    surface tension (the Riemann pressure force alone), the last case, and ``field`` of its solver)."""
    acc = {}
    for b in betas:
        case = cases.from_particles(x, y, u, v, dx, riemann_beta=b, We=math.inf, Re=math.inf)
        s = Solver(case)
        s.rhs(s.Y, 0)
        acc[b] = np.stack([s.field("acc_x"), s.field("acc_y")])
    return acc, case, s.field(field)


def test_c0_band_thread_leaves_a_thread_to_the_limiter_and_a_resolved_surface_to_c0_band():
    """riemann_beta c0-band-thread (rhs.thread_flags): on a strip three particles thick (both
    faces in every support, back to back) every particle away from the ends is a thread particle
    and is accelerated as under the limiter; on a disc no particle is, nor on two discs whose
    faces look at each other across a gap of 1.5 dx (drops about to meet: opposed normals in one
    support, but no fluid between them), nor on a strip eight particles thick (7 dx, its faces
    farther apart than the support R_W = 4 dx; positions jittered by 0.02 dx, so that the inner
    band rows' normals, of no strength, point by noise, some inward against the face above them),
    and the right-hand side is c0-band's; the pair test keeps the total force zero (to
    rounding)."""
    dx = 0.05
    gx, gy = np.meshgrid(np.arange(60) * dx, np.arange(3) * dx)
    sx, sy = gx.ravel() - gx.mean(), gy.ravel() - gy.mean()
    dsx, dsy, ddx = cases.ring_disc(14)
    shift = 1.0 + 0.75 * ddx  # each disc's edge particles dx/2 inside its radius: a gap of 1.5 dx between them
    pair_x, pair_y = np.concatenate([dsx - shift, dsx + shift]), np.concatenate([dsy, dsy])
    rng = np.random.default_rng(7)
    gx, gy = np.meshgrid(np.arange(60) * dx, np.arange(8) * dx)
    wx = gx.ravel() - gx.mean() + rng.normal(0, 0.02 * dx, gx.size)
    wy = gy.ravel() - gy.mean() + rng.normal(0, 0.02 * dx, gx.size)
    for x, y, h in ((sx, sy, dx), (dsx, dsy, ddx), (pair_x, pair_y, ddx), (wx, wy, dx)):
        u, v = rng.normal(0, 0.3, x.size), rng.normal(0, 0.3, x.size)
        acc, case, thread = _riemann_accelerations(x, y, u, v, h, ("zhang-hu-adams", "c0-band", "c0-band-thread"),
                                                   "thread")
        scale = np.abs(acc["c0-band"]).max()
        total = (acc["c0-band-thread"] * case.m).sum(axis=1)
        assert np.abs(total).max() <= 1e-12 * scale * case.m.sum()
        if x is sx:
            inner = np.abs(x) < x.max() - 2 * 4.0 * dx  # two supports from the ends
            assert np.all(thread[inner] == 1.0)
            assert np.abs(acc["c0-band-thread"][:, inner] - acc["zhang-hu-adams"][:, inner]).max() <= 1e-12 * scale
            assert np.abs(acc["c0-band"][:, inner] - acc["zhang-hu-adams"][:, inner]).max() > 1e-3 * scale
        else:
            assert not thread.any()
            assert np.abs(acc["c0-band-thread"] - acc["c0-band"]).max() <= 1e-12 * scale


def test_c0_band_thread_takes_a_thread_s_speed_relative_to_its_piece():
    """riemann_beta c0-band-thread drops the thread flag of a particle moving faster than
    riemann.THREAD_MACH c0 relative to its piece of fluid (rhs.piece_relative_speed2): a strip
    three particles thick that leaves a disc at rest at 0.3 U_ref (a thread pulled from a drop)
    is flagged along its length, and flagged alike when the whole scene moves at 2 THREAD_MACH c0
    (the test is Galilean invariant); the same strip leaving at 2.5 THREAD_MACH c0 relative to
    the disc (the sheet a contact's cusp ejects) is not flagged anywhere, and its forces are
    c0-band's (beyond a support of the two disc particles at the strip's root, which are flagged
    at any strip speed: they move with the disc)."""
    dsx, dsy, dx = cases.ring_disc(14)
    gx, gy = np.meshgrid(1.0 + (np.arange(40) + 0.5) * dx, (np.arange(3) - 1.0) * dx)
    x, y = np.concatenate([dsx, gx.ravel()]), np.concatenate([dsy, gy.ravel()])
    strip = np.arange(x.size) >= dsx.size
    c0 = cases.from_particles(x, y, 0 * x, 0 * y, dx).options["c0"]
    fast = riemann.THREAD_MACH * c0
    # the strip's particles two supports (R_W = 4 dx) from its tip and from the disc's edge
    inner = strip & (x > 1.0 + 2 * 4.0 * dx) & (x < x.max() - 2 * 4.0 * dx)
    assert inner.sum() >= 40
    rng = np.random.default_rng(3)
    noise_u, noise_v = rng.normal(0, 0.05, x.size), rng.normal(0, 0.05, x.size)
    flags = {}
    for label, u_strip, u_all in (("slow", 0.3, 0.0), ("slow, moving scene", 0.3, 2.0 * fast), ("fast", 2.5 * fast, 0.0)):
        u = u_all + np.where(strip, u_strip, 0.0) + noise_u
        acc, case, flags[label] = _riemann_accelerations(x, y, u, noise_v, dx, ("c0-band", "c0-band-thread"), "thread")
        flagged = flags[label] == 1.0
        r_flag = np.hypot(x[flagged][:, None] - x[None, :], y[flagged][:, None] - y[None, :]).min(axis=0)
        apart = strip & (r_flag > 1.001 * 4.0 * dx)  # no flagged particle in the support
        scale = np.abs(acc["c0-band"]).max()
        diff = np.abs(acc["c0-band-thread"] - acc["c0-band"])
        if label == "fast":
            assert not flags[label][strip].any()
            assert apart.sum() >= 100
            assert diff[:, apart].max() <= 1e-12 * scale
        else:
            assert np.all(flags[label][inner] == 1.0), label
            assert diff[:, inner].max() > 1e-3 * scale  # the limiter's force there, not c0-band's
    assert np.array_equal(flags["slow"], flags["slow, moving scene"])


def test_c0_band_is_c0_on_the_band_the_limiter_in_the_bulk_and_conserves_momentum():
    """riemann_beta c0-band on a disc with a random velocity (no viscosity, no surface tension,
    so the acceleration is the Riemann pressure force alone): a particle whose pairs are all in
    the band (its own lambda below st.BAND_LAMBDA) is accelerated as under c0, one with no band
    particle in its support as under the limiter; the band test is the pair's, so the pair
    forces stay antisymmetric and the total force vanishes (to rounding)."""
    from rhodsph.terms import surface_tension as st

    x, y, dx = cases.ring_disc(14)
    rng = np.random.default_rng(5)
    u, v = rng.normal(0, 0.3, x.size), rng.normal(0, 0.3, x.size)
    acc, case, lam = _riemann_accelerations(x, y, u, v, dx, ("zhang-hu-adams", "c0", "c0-band"), "lam")
    m = case.m
    band = lam < st.BAND_LAMBDA
    # no band particle within the support (R_W = 4 dx) of a bulk particle
    r_band = np.hypot(x[band][:, None] - x[None, :], y[band][:, None] - y[None, :]).min(axis=0)
    bulk = r_band > 4.0 * dx
    assert band.sum() > 50 and bulk.sum() > 50
    scale = np.abs(acc["c0"]).max()
    assert np.abs(acc["c0-band"][:, band] - acc["c0"][:, band]).max() <= 1e-12 * scale
    assert np.abs(acc["c0-band"][:, bulk] - acc["zhang-hu-adams"][:, bulk]).max() <= 1e-12 * scale
    mid = ~band & ~bulk  # bulk particles with band neighbours: some pairs of each kind
    assert np.abs(acc["c0-band"][:, mid] - acc["c0"][:, mid]).max() > 1e-6 * scale
    assert np.abs(acc["c0-band"][:, mid] - acc["zhang-hu-adams"][:, mid]).max() > 1e-6 * scale
    total = (acc["c0-band"] * m).sum(axis=1)
    assert np.abs(total).max() <= 1e-12 * scale * m.sum()
