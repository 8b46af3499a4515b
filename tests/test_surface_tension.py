"""CSF surface tension: curvature, surface delta, Laplace pressure, relaxation, energy, threads."""
import math

import numpy as np
import pytest

import rhodsph
from rhodsph.terms import surface_tension as st
from rhodsph import cases
from rhodsph.solver import Solver
from rhodsph import validation
from rhodsph.options import DEFAULT_CSF
from rhodsph.terms.surface_tension import CORRECTIONS

from conftest import benchmark, lattice


def csf_fields(x, y, dx, vol, u=None, **opts):
    """kappa, delta_F and the CSF acceleration of every particle, in the input order."""
    u = 0 * x if u is None else u
    case = cases.from_particles(x, y, u, 0 * x, dx, volume=vol, We=1.0, Re=20.0, **opts)
    s = Solver(case)
    s.dt()
    s.rhs(s.Y, 0)
    acc = np.stack([s.field("acc_sigma_x"), s.field("acc_sigma_y")], axis=1)
    return s.field("kappa"), s.field("delta_f"), acc


def disc_errors(N, R, **opts):
    x, y, dx = cases.ring_disc(N, R)
    vol = math.pi * R * R / x.size
    kap, df, _ = csf_fields(x, y, dx, vol, **opts)
    outer = np.hypot(x, y) > R - dx
    has = kap != 0
    median = abs(np.median(kap[outer]) * R + 1)
    weighted = abs(np.sum(kap * df * has) / np.sum(df * has) * R + 1)
    length = np.sum(vol * df) / (2 * math.pi * R) - 1
    return median, weighted, length


@pytest.mark.parametrize("R", [0.5, 1.0, 2.0])
def test_curvature_on_ring_discs_converges(R):
    err = {N: disc_errors(N, R) for N in (20, 40, 80)}
    assert err[40][0] < 0.05 and err[80][0] < 0.03
    assert err[20][0] > 1.7 * err[40][0] > 1.7 * 1.7 * err[80][0]  # at least ~first order
    assert err[40][1] < 0.03
    for N in (20, 40, 80):
        assert abs(err[N][2]) < 0.02  # sum V delta_F = perimeter


def test_renormalised_subset_is_what_makes_kappa_right():
    # with normals only in the band, the bare sum of Eq. 4 treats every interior neighbour as
    # n_j = 0 and is far off; renormalised on the valid subset it is within a few per cent.
    # (physics.md's 8 / 3.8 / 1.8 % for the bare formula hold for the looser band
    # "lambda < 0.95 or |grad lambda| R_W > 0.1", which crumbles threads: see surface_tension.py)
    for N in (20, 40, 80):
        bare = disc_errors(N, 1.0, csf_corrections=["band", "thin-thread", "isolated", "surface-offset"])
        full = disc_errors(N, 1.0)
        assert bare[0] > 0.5 and full[0] < 0.06
    # the surface offset: without it the outer ring sits at 1/(R - dx/2) and more
    no_offset = [disc_errors(N, 1.0, csf_corrections=["band", "renormalise", "thin-thread", "isolated"])[0]
                 for N in (20, 40, 80)]
    with_offset = [disc_errors(N, 1.0)[0] for N in (20, 40, 80)]
    assert all(w < 0.7 * n for w, n in zip(with_offset, no_offset))


def test_depth_profile_is_the_kernels_half_space_moment():
    """lambda of a particle at depth d below a flat free surface: exactly 1/2 on the surface (half
    the support, by symmetry), 1 a support deep, increasing in between; and on the ring lattice the
    rows at depths 0.5 / 1.5 / 2.5 dx read it back to within 0.1 dx ("surface-depth")."""
    d, lam = st.DEPTH_D, st.DEPTH_LAMBDA
    assert lam[0] == pytest.approx(0.5, abs=1e-6) and lam[-1] == 1.0 and d[-1] == 2.0
    assert np.all(np.diff(lam) > 0)
    N = 20
    x, y, dx = cases.ring_disc(N)
    case = cases.from_particles(x, y, 0 * x, 0 * x, dx, volume=math.pi / x.size, We=1.0, Re=20.0)
    s = Solver(case)
    s.dt()
    s.rhs(s.Y, 0)
    lam_p, r = s.field("lam"), np.hypot(x, y)
    h = s.h
    for depth in (1.5, 2.5):  # the outer row (0.5) sits where the profile is flat: it takes dx/2
        row = np.abs(1.0 - r - depth * dx) < 0.1 * dx
        got = np.interp(lam_p[row], lam, d) * h / dx
        assert np.all(np.abs(got - depth) < 0.1), (depth, got.min(), got.max())


def test_surface_depth_moves_the_inner_rows_curvature_to_the_surface():
    """"surface-depth" (opt-in): a band particle's curvature is moved out to the surface by its own
    depth, not by dx/2 for every row. On a ring disc the second row (depth 1.5 dx, 27 % of
    sum V delta_F) then carries 1/R within 1 % (N = 20, 40), where the default gives it its own
    level line's curvature moved out by dx/2 (+5.8 % / +2.7 %); the outer row keeps dx/2 and its
    one-sided error (+5.3 % / +2.6 %), so the band's delta_F-weighted excess falls by about a
    third, not to zero (docs/physics.md §9)."""
    for N, default_err in ((20, 0.045), (40, 0.022)):
        x, y, dx = cases.ring_disc(N)
        vol = math.pi / x.size
        r = np.hypot(x, y)
        kap_d, df, _ = csf_fields(x, y, dx, vol)
        kap_s, _, _ = csf_fields(x, y, dx, vol, csf_corrections=list(DEFAULT_CSF) + ["surface-depth"])
        row = np.abs(1.0 - r - 1.5 * dx) < 0.1 * dx
        assert abs(np.mean(kap_s[row]) + 1.0) < 0.01
        assert abs(np.mean(kap_d[row]) + 1.0) > default_err
        forced = kap_d != 0
        excess = [np.sum(np.abs(k) * df * forced) / np.sum(df * forced) - 1.0 for k in (kap_d, kap_s)]
        assert 0 < excess[1] < 0.8 * excess[0]
        outer = r > 1.0 - dx
        assert np.max(np.abs(kap_s[outer] / kap_d[outer] - 1.0)) < 0.01  # the outer row keeps ~dx/2


def test_staircase_lattice_curvature_is_poor():
    N = 30
    dx = 1.0 / N
    x, y = lattice(2 * N + 2, dx)
    keep = np.hypot(x, y) < 1.0
    x, y = x[keep], y[keep]
    kap, df, _ = csf_fields(x, y, dx, dx * dx)
    r = np.hypot(x, y)
    outer = r > 1 - dx
    rel = np.abs(kap[outer] + 1.0)
    # documented in physics.md §1: 20-40 % errors at the kernel scale on a clipped lattice
    assert np.percentile(rel, 90) > 0.2


def interior_pressure(N, t_end=5.0, **opts):
    """Mean pressure of the particles at r < R/2 over t in [t_end/2, t_end] (100 snapshots, so the
    mean runs over ~19 periods of the breathing mode, 0.13 R/U_ref at c0 = 20, without aliasing),
    and the largest speed at the end, of a drop at rest (We = 1, Re = 20, quarter)."""
    run = rhodsph.simulate(cases.static_drop(N=N, We=1.0, Re=20.0, symmetry="quarter", **opts), t_end=t_end,
                           snapshots=100, progress=False)
    assert run.attrs["status"] == "complete", run.attrs["status_reason"]
    t = run.t_snap.values
    p = [np.mean(run.p[k].values[np.hypot(run.x[k].values, run.y[k].values) < 0.5]) for k in range(t.size)]
    return float(np.mean(np.array(p)[t >= t_end / 2])), float(np.hypot(run.u[-1], run.v[-1]).max())


def test_static_drop_laplace_pressure_converges_to_sigma_over_R():
    """A drop at rest holds p = sigma/R (= 1 here) inside. The CSF force is spread over the band
    of surface rows, each with the curvature of its own level line, so the discrete jump is
    sigma/R_eff with R_eff about 1.2-1.3 dx inside R: a first-order error in dx (measured, mean over
    t in [2.5, 5]: 1.0597 / 1.0444 / 1.0326 at N = 20 / 30 / 40; error ratio 0.745 from 20 to 30,
    first order gives 0.667), whose Richardson extrapolation from N = 20 and 30 is sigma/R to
    1.4 % (from 30 and 40: 0.3 %)."""
    p20, u20 = interior_pressure(20)
    p30, u30 = interior_pressure(30)
    e20, e30 = p20 - 1.0, p30 - 1.0
    assert 0 < e30 < e20 < 0.08
    assert 0.55 < e30 / e20 < 0.85  # first order: (20/30)^1 = 0.667; second order would be 0.44
    assert (30 * p30 - 20 * p20) / 10 == pytest.approx(1.0, abs=0.025)
    assert max(u20, u30) < 1e-2  # * sqrt(sigma/(rho0 R)) = 1: spurious currents stay small


def test_surface_depth_holds_the_laplace_pressure_within_3_percent_at_N30():
    """With "surface-depth" the band's inner rows pull with the surface's curvature, and the drop
    at rest reads sigma/R within 3 % at N = 30 (measured 1.0226; the default set 1.0444): what is
    left is the outer row's one-sided curvature error."""
    p30, u30 = interior_pressure(30, csf_corrections=list(DEFAULT_CSF) + ["surface-depth"])
    assert p30 == pytest.approx(1.0, abs=0.03)
    assert u30 < 1e-2


def test_square_drop_relaxes_to_circle():
    dx = 1.0 / 15
    x, y = lattice(30, dx)  # side 2
    case = cases.from_particles(x, y, 0 * x, 0 * x, dx, We=1.0, Re=50.0)
    run = rhodsph.simulate(case, t_end=3.0, snapshots=12, progress=False)
    assert run.attrs["status"] == "complete", run.attrs["status_reason"]
    m = run.m.values
    area = np.array([np.sum(m / run.rho[k].values) for k in range(run.sizes["t_snap"])])
    assert np.max(np.abs(area / 4.0 - 1)) < 0.005
    t = run.t_snap.values
    circle = 2 * math.pi * 2 / math.sqrt(math.pi)
    L = rhodsph.levelset.surface(run).L_F.values
    # Measured (level set): 7.80 (the square, corners rounded), 7.15, 11.1 (t = 0.5: the corners
    # shed a burst of particles), 7.12, 7.34, 7.16, 7.19, 7.14, 7.19, 7.22, 7.08, 7.15, 7.08.
    # At Re = 50 the n = 4 capillary mode is underdamped (omega ~ 6.4 against a viscous decay
    # ~ 0.4 U_ref/R): the perimeter falls toward the circle's with a decaying overshoot.
    assert L[0] == pytest.approx(8.0, rel=0.03)
    assert np.max(np.abs(L[t >= 2.0] / circle - 1)) < 0.025
    assert abs(L[-1] / circle - 1) < 0.01
    assert np.max(np.abs(L[t >= 2.0] - circle)) < np.max(np.abs(L[(t >= 0.75) & (t < 2.0)] - circle))


@pytest.mark.parametrize("scheme", ["rhod", "delta-plus"])
def test_oscillating_drop_energy_closure(scheme):
    case = cases.oscillating_drop(N=20, a=0.2, We=1.0, Re=100.0, scheme=scheme)
    period = case.attrs["period"]
    run = rhodsph.simulate(case, t_end=2 * period, snapshots=2, progress=False)
    assert run.attrs["status"] == "complete", run.attrs["status_reason"]
    ek0 = float(run.E_K[0])
    assert np.max(np.abs(run.E_tot - run.E_tot[0])) < 1e-3 * ek0
    # surface tension did real work: the drop oscillated (E_K went down to a fraction and back)
    assert float(run.E_K.min()) < 0.5 * ek0 and abs(float(run.W_sigma.min())) > 0.3 * ek0


def dumbbell(dx):
    xs, ys = [], []
    for cx in (-0.8, 0.8):
        x, y, _ = cases.ring_disc(int(round(0.5 / dx)), 0.5)
        xs.append(x + cx)
        ys.append(y)
    xd, yd = np.concatenate(xs), np.concatenate(ys)
    gx = np.arange(-0.45, 0.45 + 1e-9, dx)
    xn = np.concatenate([gx, gx])
    yn = np.concatenate([np.full(gx.size, -dx / 2), np.full(gx.size, dx / 2)])  # neck 2 dx wide
    d = np.min(np.hypot(xn[:, None] - xd[None, :], yn[:, None] - yd[None, :]), axis=1)
    keep = d > 0.8 * dx
    return np.concatenate([xd, xn[keep]]), np.concatenate([yd, yn[keep]])


def test_thin_thread_curvature_is_bounded():
    dx = 1.0 / 40
    x, y = dumbbell(dx)
    kap, df, acc = csf_fields(x, y, dx, dx * dx)
    assert np.all(np.isfinite(kap)) and np.all(np.isfinite(acc))
    assert np.max(np.abs(kap)) <= 0.5 / dx + 1e-12
    neck = np.abs(x) < 0.3
    # the neck carries a surface force (geometric normals where the lambda gradient vanishes)
    assert np.count_nonzero(kap[neck]) > 0.5 * np.count_nonzero(neck)
    kap_off, _, acc_off = csf_fields(x, y, dx, dx * dx, csf_corrections=["band", "renormalise"])
    # without the thin-thread correction: curvatures beyond what the lattice resolves, and a
    # neck with no surface force at all (lambda is symmetric across a two-particle thread)
    assert np.max(np.abs(kap_off)) > 0.5 / dx or not np.all(np.isfinite(kap_off))
    assert np.count_nonzero(kap_off[neck]) < 0.2 * np.count_nonzero(neck)


@pytest.mark.parametrize("We", [0.0, -1.0, float("nan")])
def test_bad_weber_number(We):
    with pytest.raises(ValueError, match="We"):
        cases.static_drop(N=10, We=We)


def test_unknown_correction_lists_the_allowed_names():
    with pytest.raises(ValueError, match="allowed: " + ", ".join(CORRECTIONS)):
        cases.static_drop(N=10, csf_corrections=["band", "magic"])


def test_isolated_particles_carry_no_force():
    # a drop plus a little cluster of three particles flung off it (lambda < 0.2 there)
    x, y, dx = cases.ring_disc(20)
    xc = np.array([1.6, 1.6 + dx, 1.6 + 0.5 * dx])
    yc = np.array([0.0, 0.0, 0.8 * dx])
    X, Y = np.concatenate([x, xc]), np.concatenate([y, yc])
    vol = np.full(X.size, math.pi / x.size)
    # (without "strand-tension", which leaves clusters with no body alone anyway: tested below)
    plain_csf = [c for c in DEFAULT_CSF if c != "strand-tension"]
    _, _, acc_on = csf_fields(X, Y, dx, vol, csf_corrections=plain_csf)
    # "same-face" alone also silences it (the three normals are 120 degrees apart, so each
    # particle's curvature sum is empty): switch both off to see the raw force
    _, _, acc_off = csf_fields(X, Y, dx, vol, csf_corrections=[c for c in plain_csf if c not in ("isolated", "same-face")])
    _, _, acc_iso = csf_fields(X, Y, dx, vol, csf_corrections=[c for c in plain_csf if c != "same-face"])
    cluster = slice(x.size, None)
    assert np.all(acc_on[cluster] == 0.0) and np.all(acc_iso[cluster] == 0.0)
    assert np.max(np.abs(acc_off[cluster])) > 0.0
    # the drop itself is untouched by the switch
    assert np.array_equal(acc_on[: x.size], acc_off[: x.size])


def sheet(dx, rows=6, half_length=1.0):
    """A flat sheet ``rows`` particles thick (hexagonal rows), the shape of a thinning thread."""
    gx = np.arange(-half_length, half_length + 1e-9, dx)
    xs = [gx + (0.5 * dx if k % 2 else 0.0) for k in range(rows)]
    ys = [np.full(gx.size, (k - (rows - 1) / 2) * dx * math.sqrt(3) / 2) for k in range(rows)]
    return np.concatenate(xs), np.concatenate(ys), dx * dx * math.sqrt(3) / 2


@pytest.mark.parametrize("rows", [4, 6])
def test_same_face_keeps_a_thin_sheet_flat(rows):
    # a sheet 4-6 particles thick: each face is flat, kappa = 0. Without "same-face" the
    # curvature sum of the second row reaches across to the other face, (n_i - n_j) ~ 2 n_i,
    # and kappa sits at the clip 1/(2 dx): on the break-up scene that pushed the two faces of a
    # ~6 dx neck together and it collapsed at ~6 dx at every N.
    dx = 1.0 / 40
    x, y, vol = sheet(dx, rows)
    mid = np.abs(x) < 0.5
    kap, _, _ = csf_fields(x, y, dx, vol)
    assert np.max(np.abs(kap[mid])) * dx < 1e-6
    kap_off, _, _ = csf_fields(x, y, dx, vol, csf_corrections=[c for c in DEFAULT_CSF if c != "same-face"])
    assert np.max(np.abs(kap_off[mid])) * dx == pytest.approx(0.5)


def lopsided_dumbbell(dx):
    x, y = dumbbell(dx)
    keep = ~((x > 0.1) & (x < 0.35) & (y > 0))  # half of the neck on one side removed: a stub
    return x[keep], y[keep]


def scale_of(acc, n, vol):
    return np.sum(np.abs(acc[:n])) * vol


def test_zero_net_force_on_each_piece():
    # sigma * oint kappa n ds = 0 on a closed surface: the CSF force summed over one connected
    # piece must vanish. Discretely it does not (clipped curvatures at a stub); with
    # "zero-net-force" it does, per piece, to round-off.
    dx = 1.0 / 40
    x, y = lopsided_dumbbell(dx)
    xd, yd, _ = cases.ring_disc(20, 0.5)
    X, Y = np.concatenate([x, xd + 3.0]), np.concatenate([y, yd])  # plus a separate drop
    vol = dx * dx
    # without "strand-tension": the stub's single-file tips get pulls of ~sigma each whose
    # reaction the correction spreads over the piece by design, so the "correction is small"
    # check below is about the curvature force only
    csf = [c for c in DEFAULT_CSF if c != "strand-tension"]
    _, _, acc = csf_fields(X, Y, dx, vol, csf_corrections=csf)
    _, _, acc_off = csf_fields(X, Y, dx, vol, csf_corrections=[c for c in csf if c != "zero-net-force"])
    _, _, acc_st = csf_fields(X, Y, dx, vol)  # the default, strand tips included: still zero net
    for piece in (slice(0, x.size), slice(x.size, None)):
        assert np.all(np.abs(np.sum(acc_st[piece], axis=0)) * vol < 1e-12 * scale_of(acc_st, x.size, vol))
    scale = np.sum(np.abs(acc_off[: x.size])) * vol  # sum of |F| over the dumbbell
    for piece in (slice(0, x.size), slice(x.size, None)):
        assert np.all(np.abs(np.sum(acc[piece], axis=0)) * vol < 1e-12 * scale)
    assert np.max(np.abs(np.sum(acc_off[: x.size], axis=0))) * vol > 1e-3 * scale
    # the correction is small where the force is large: it only removes the net part
    assert np.sum(np.abs(acc - acc_off)) * vol < 0.05 * scale


def test_zero_net_force_conserves_momentum_in_a_run():
    dx = 1.0 / 30
    x, y = lopsided_dumbbell(dx)
    zero = np.zeros_like(x)
    moms = {}
    for label, corr in (("on", DEFAULT_CSF), ("off", [c for c in DEFAULT_CSF if c != "zero-net-force"])):
        case = cases.from_particles(x, y, zero, zero, dx, We=1.0, Re=50.0, csf_corrections=corr)
        run = rhodsph.simulate(case, t_end=0.2, snapshots=1, progress=False)
        assert run.attrs["status"] == "complete", run.attrs["status_reason"]
        m = case.m
        moms[label] = math.hypot(np.sum(m * run.u[-1].values), np.sum(m * run.v[-1].values))
    # rhod's pressure, Riemann and viscous terms are pairwise antisymmetric and its shifting
    # does not touch u: with the CSF net force removed the momentum stays at round-off
    assert moms["on"] < 1e-12 and moms["off"] > 1e-5


def single_file(dx, n=60):
    """A straight single file of n particles: a jet longer than one kernel support holds (pieces
    under pi (R_W/dx)^2 = 50 particles get no strand pull: sub-kernel droplets)."""
    return np.arange(n) * dx, np.zeros(n), dx * dx


def test_strand_tension_pulls_the_tips_of_a_single_file_back():
    # a straight single file of particles (a jet below the kernel scale): lambda ~ 0, no normal,
    # so plain CSF gives it nothing and its tip flies off. "strand-tension" gives each tip the
    # line tension 2 sigma of a thread's two faces (capped at m a_max), along the strand, toward
    # it; the interior feels nothing, and the piece's net force is zero.
    dx = 1.0 / 20
    x, y, vol = single_file(dx)
    n = x.size
    _, _, acc = csf_fields(x, y, dx, vol)  # We = 1: sigma = 1; the default corrections
    f = acc * vol  # rho = rho0 = 1: m = vol
    sigma = 1.0
    full = st.strand_pull(sigma, vol, 2 * dx, 20.0, 0.0)  # h = 2 dx, c0 = 20
    assert 0.5 * sigma < full <= 2 * sigma
    tips = np.array([0, n - 1])
    inner = np.arange(3, n - 3)
    assert np.all(np.abs(f[inner]) < 1e-12)
    assert f[0, 0] == pytest.approx(full, rel=1e-9) and f[n - 1, 0] == pytest.approx(-full, rel=1e-9)
    assert np.abs(f[tips, 1]).max() < 1e-12
    assert np.abs(f.sum(axis=0)).max() < 1e-12
    _, _, acc_off = csf_fields(x, y, dx, vol, csf_corrections=[c for c in DEFAULT_CSF if c != "strand-tension"])
    assert np.all(acc_off == 0.0)
    # a coarse file (heavy particles) gets the full line tension 2 sigma: the cap only bites
    # where one particle is too light to carry it (a_max = 0.5 * 0.2 c0^2/h)
    assert st.strand_pull(sigma, 0.04, 0.4, 20.0, 0.0) == pytest.approx(2 * sigma)


@pytest.mark.parametrize("closing, share", [(-2.0, 1.0), (0.0, 1.0), (2.0, 0.5), (4.0, 0.0), (6.0, 0.0)])
def test_strand_tension_eases_off_as_the_tip_closes_in(closing, share):
    # the pull falls linearly to 0 at a closing speed of 0.2 c0 = 4 (Ma 0.2): unchecked, a tip
    # reaches the Taylor-Culick speed of a sheet dx thick (~12 U_ref at N = 40) and the
    # density guard trips when it hits the strand (the coalescence at N = 40, measured)
    dx = 1.0 / 20
    x, y, vol = single_file(dx)
    u = np.zeros_like(x)
    u[0] = closing  # the left tip moves toward the file (+x) at `closing`, the rest at rest
    _, _, acc = csf_fields(x, y, dx, vol, u=u)
    full = st.strand_pull(1.0, vol, 2 * dx, 20.0, 0.0)
    # the net force is removed over the piece ("zero-net-force") in proportion to the tips'
    # V delta_F: compare the tips' difference
    f = acc[:, 0] * vol
    assert f[0] - f[-1] == pytest.approx(full * (1.0 + share), rel=1e-9, abs=1e-12)


def drop_and_cluster():
    """A ring disc (N = 20) and a cluster of three particles flung off it."""
    xd, yd, dx = cases.ring_disc(20)
    xc = np.array([1.6, 1.6 + dx, 1.6 + 0.5 * dx])
    yc = np.array([0.0, 0.0, 0.8 * dx])
    return np.concatenate([xd, xc]), np.concatenate([yd, yc]), dx, xd.size


def test_strand_tension_tiny_cluster_is_all_tips_and_has_no_body():
    # two or three particles are all tips: pulling them together would only compress a
    # sub-kernel droplet (to p ~ 8 sigma/dx, past the density guard at We ~ 1). The body rule
    # alone (no piece gate involved: strand_body is asked directly) gives each a weight of 0.
    X, Y, dx, nd = drop_and_cluster()
    s = Solver(cases.from_particles(X, Y, 0 * X, 0 * X, dx, volume=math.pi / nd, We=1.0, Re=20.0))
    s.rhs(s.Y, 0)
    lam, sx, sy = s.field("lam"), s.field("sx"), s.field("sy")
    order = s._inverse()  # original index -> solver index
    for i in range(nd, X.size):
        assert st.strand_tip(lam[i], sx[i], sy[i], s.rw) == 1.0  # a full tip by lambda and |S|
        body, _, _ = st.strand_body(order[i], s.Y[0], s.Y[1], s.Y[2], s.Y[3], s.A, s.start, s.start[1:], s.nbr, s.h)
        assert body == 0.0
    # a drop particle next to a lone tip would have a body: the rule is not zero everywhere
    i = int(np.argmax(X[:nd]))
    body, _, _ = st.strand_body(order[i], s.Y[0], s.Y[1], s.Y[2], s.Y[3], s.A, s.start, s.start[1:], s.nbr, s.h)
    assert body == 1.0


def test_strand_tension_piece_gate_leaves_small_pieces_out():
    # the piece gate alone (st.strand_pieces on labels made by hand): a piece below one kernel
    # support, pi (R_W/dx)^2 = 50.3 particles at R_W = 4 dx, is left out; 51 particles are not
    dx, rw = 0.05, 0.2
    label = np.repeat(np.arange(4), [3, 50, 51, 200])
    gate = st.strand_pieces(label, 4, rw, dx)
    assert gate.tolist() == [0] * 3 + [0] * 50 + [1] * 51 + [1] * 200


def test_strand_tension_skips_pieces_below_one_kernel_support():
    # a file of 40 particles (< pi (R_W/dx)^2 = 50): a sub-kernel piece, no pull; the same file
    # grown to 60 particles is pulled at both tips
    dx = 1.0 / 20
    for n, pulled in ((40, False), (60, True)):
        x, y, vol = single_file(dx, n)
        _, _, acc = csf_fields(x, y, dx, vol)
        assert (np.abs(acc[0, 0]) > 0.0) == pulled


def test_budget_books_the_added_forces_apart_from_the_csf_work():
    # W_sigma is the work of the CSF force of Eq. 4 alone (what the paper compares with the level
    # set's E_sigma); the strand pull and the net-force removal are booked as P_corr / W_corr
    dx = 1.0 / 20
    x, y, vol = single_file(dx)
    u = np.zeros_like(x)
    u[0], u[-1] = 1.0, 0.5  # both tips moving: the pull has power
    s = Solver(cases.from_particles(x, y, u, 0 * x, dx, volume=vol, We=1.0, Re=20.0))
    _, pw = s.rhs(s.Y, 0)
    ax, ay = s.field("acc_sigma_x"), s.field("acc_sigma_y")
    total = float(np.sum(s.m[s._inverse()] * (ax * u)))
    assert pw.P_sigma == 0.0  # a single file carries no CSF force at all
    assert pw.P_corr == pytest.approx(total, rel=1e-12) and abs(pw.P_corr) > 0.1
    # a lopsided dumbbell: CSF work and the net-force removal's, each where it belongs
    xd, yd = lopsided_dumbbell(1.0 / 30)
    rng = np.random.default_rng(1)
    ud, vd = 0.1 * rng.standard_normal(xd.size), 0.1 * rng.standard_normal(xd.size)
    powers = {}
    for label, corr in (("bare", [c for c in DEFAULT_CSF if c not in ("zero-net-force", "strand-tension")]),
                        ("default", DEFAULT_CSF)):
        s = Solver(cases.from_particles(xd, yd, ud, vd, 1.0 / 30, We=1.0, Re=50.0, csf_corrections=corr))
        _, pw = s.rhs(s.Y, 0)
        inv = s._inverse()
        total = float(np.sum(s.m[inv] * (s.field("acc_sigma_x") * ud + s.field("acc_sigma_y") * vd)))
        assert pw.P_sigma + pw.P_corr == pytest.approx(total, rel=1e-9, abs=1e-13)
        powers[label] = pw
    assert powers["bare"].P_corr == 0.0
    assert powers["default"].P_corr != 0.0


def test_energy_closes_with_the_added_work_and_only_with_it():
    # a coarse coalescence (strand tips and net-force removal active): E_tot with W_corr closes;
    # without W_corr the books would not balance
    run = rhodsph.simulate(cases.coalescence(N=12), t_end=1.0, snapshots=1, progress=False)
    assert run.attrs["status"] == "complete", run.attrs["status_reason"]
    dE = run.attrs["dE"]
    e = run.E_tot.values
    closure = np.max(np.abs(e - e[0])) / dE
    without = run.E_K + run.E_C - run.Q_diss - run.W_sigma
    assert closure < 2e-3
    assert np.max(np.abs(run.W_corr.values)) / dE > 5 * closure
    assert np.max(np.abs(without.values - float(without[0]))) / dE > 5 * closure


def _spread_reference(s):
    """The spread CSF force of the last stage of Solver ``s`` (full domain), in numpy, from the
    solver's own pre-spread forces f_csf and its neighbour list: G_i = V_i sum_j W_ij F_j / D_j
    over i's support and i itself, D_j = sum_k W_jk V_k likewise."""
    from rhodsph.fields import C_F_CSF_X, C_F_CSF_Y, Y_RHO, Y_X, Y_Y
    from rhodsph.kernel import w_np
    n = s.n
    x, y, vol = s.Y[Y_X], s.Y[Y_Y], s.m / s.Y[Y_RHO]
    f = s.C[:n, [C_F_CSF_X, C_F_CSF_Y]]
    rows = np.repeat(np.arange(n), np.diff(s.start))
    cols = s.nbr.astype(np.int64)
    wij = w_np(np.hypot(x[rows] - x[cols], y[rows] - y[cols]), s.h)  # 0 beyond the support
    w0 = float(w_np(0.0, s.h))
    d = np.bincount(rows, weights=wij * vol[cols], minlength=n) + w0 * vol
    g = np.stack([np.bincount(rows, weights=wij * f[cols, c] / d[cols], minlength=n) + w0 * f[:, c] / d
                  for c in range(2)], axis=1) * vol[:, None]
    ubar = np.stack([(np.bincount(rows, weights=wij * vol[cols] * s.Y[2 + c][cols], minlength=n)
                      + w0 * vol * s.Y[2 + c]) / d for c in range(2)], axis=1)
    return f, g, ubar


def test_spread_force_moves_the_csf_force_onto_the_support_and_keeps_its_total():
    """"spread-force": each particle's CSF force is shared out over its support with the weights
    W_ij V_i / D_j. The solver's spread force equals the numpy reference to round-off, the total
    force is unchanged (a piece keeps its net force; zero-net-force is off here so that the sum
    is the CSF force's own), the force now reaches particles below the band, and the power is
    sum_j F_j . ubar_j, the force on the Shepard-smoothed velocity: it does no work on a velocity
    field whose smoothed part vanishes."""
    from rhodsph.fields import C_ACC_SIGMA_X, C_ACC_SIGMA_Y, C_P_SIGMA, Y_U, Y_V
    corr = [c for c in DEFAULT_CSF if c != "zero-net-force"] + ["spread-force"]
    case = cases.oscillating_drop(N=12, a=0.6, csf_corrections=corr)
    rng = np.random.default_rng(3)
    case.u = case.u + 0.1 * rng.standard_normal(case.n)  # kernel-scale velocity on top of the mode
    case.v = case.v + 0.1 * rng.standard_normal(case.n)
    s = Solver(case)
    s.dt()
    s.rhs(s.Y, 0)
    f, g, ubar = _spread_reference(s)
    acc = s.C[:s.n, [C_ACC_SIGMA_X, C_ACC_SIGMA_Y]] * s.m[:, None]
    scale = np.max(np.abs(f))
    assert np.max(np.abs(acc - g)) < 1e-12 * scale
    assert np.allclose(acc.sum(axis=0), f.sum(axis=0), rtol=0, atol=1e-12 * scale * s.n)
    assert np.count_nonzero(np.any(g != 0, axis=1)) > 1.5 * np.count_nonzero(np.any(f != 0, axis=1))
    p_sigma = float(np.sum(s.C[:s.n, C_P_SIGMA]))
    assert p_sigma == pytest.approx(float(np.sum(f * ubar)), rel=1e-10)
    assert p_sigma == pytest.approx(float(np.sum(g[:, 0] * s.Y[Y_U] + g[:, 1] * s.Y[Y_V])), rel=1e-10)
    assert abs(p_sigma - float(np.sum(f[:, 0] * s.Y[Y_U] + f[:, 1] * s.Y[Y_V]))) > 1e-3 * abs(p_sigma)


@pytest.mark.parametrize("scene", ["coalescence", "oscillating-drop"])
def test_spread_force_of_a_mirror_run_is_the_whole_scenes(scene):
    """The ghosts of a quarter run carry their sources' pre-spread forces and weight sums, so
    every surface-force field of the modelled particles is the whole-domain run's (first stage,
    to 1e-10), and so is P_sigma."""
    from rhodsph import fields
    part = cases.build(scene, N=12, symmetry="quarter", csf_corrections=list(DEFAULT_CSF) + ["spread-force"])
    whole = cases.unfold(part)
    runs = []
    for case in (part, whole):
        s = Solver(case)
        s.dt()
        runs.append((s, s.rhs(s.Y, 0)[1]))
    (sp, pp), (sw, pw) = runs
    for f in fields.PASS_C.fields:
        a, b = sp.field(f.name), sw.field(f.name)[:part.n]
        assert np.max(np.abs(a - b)) <= 1e-10 * (np.max(np.abs(b)) + 1e-300) + 1e-14, f.name
    assert np.any(sp.field("spread_weight") > 0)
    assert pp.P_sigma == pytest.approx(pw.P_sigma, rel=1e-9, abs=1e-12)


@pytest.mark.parametrize("beta,extra,bound", [("c0", (), 0.002), ("c0-approaching", (), 0.002),
                                              ("zhang-hu-adams", ("spread-force",), 0.006),
                                              ("zhang-hu-adams", (), None)])
def test_drop_at_rest_collects_no_csf_work_with_the_linear_riemann_beta(beta, extra, bound):
    """A drop at rest cannot change its surface energy, so all CSF work on it is spurious. At the
    coalescence's We = 2 - sqrt 2 and Re = 242 (energies in its dE = 2 pi), quarter domain,
    N = 20, t = 4: under the low-dissipation limiter the CSF force pumps particle-scale motion
    (measured 0.026 dE, the flutter of physics.md); beta = c0, on every pair or on approaching
    ones only, damps the shear modes it grows in (measured 3e-4 dE). (At N = 60 the flutter
    outgrows that damping again: physics.md.) Under the limiter, "spread-force" keeps the CSF
    force off the kernel-scale velocity the flutter lives in (measured 0.0033 dE)."""
    dE = 2.0 * math.pi
    case = cases.static_drop(N=20, We=2.0 - math.sqrt(2.0), Re=242.0, symmetry="quarter", riemann_beta=beta,
                             csf_corrections=list(DEFAULT_CSF) + list(extra))
    run = rhodsph.simulate(case, t_end=4.0, snapshots=1, progress=False)
    w = abs(float(run["W_sigma"].values[-1])) / dE
    if bound is None:
        assert w > 0.01  # the defect this test guards against is real under the old limiter
    else:
        assert w < bound


@pytest.mark.parametrize("balance, ek_bound", [(True, 1e-5), (False, None)])
def test_drop_at_rest_holds_under_the_limiter_with_n_and_kappa_from_the_outer_row_and_the_tangential_balance(
        balance, ek_bound):
    """The isolating diagnostic of the drop at rest's spurious CSF work (benchmarks/fitted_surface.py,
    docs/physics.md §9): with n and kappa from a parabola fitted to the outer row's positions alone
    and the pressure's lattice term balanced along the surface, the drop at rest (N = 30, quarter,
    We = 2 - sqrt 2, Re = 242, the default limiter) stays at rest to t = 4 (measured W_sigma 9e-5 dE,
    E_K 9e-8 dE; the default set: 0.044, 1.2e-3); with the fit alone the flutter grows (measured
    W_sigma 3.3e-3, E_K 1.5e-3)."""
    FittedSolver = benchmark("fitted_surface").FittedSolver

    from rhodsph.energy import Budget, kinetic_energy
    from rhodsph.fields import Y_U, Y_V

    dE = 2.0 * math.pi
    s = FittedSolver(cases.static_drop(N=30, We=2.0 - math.sqrt(2.0), Re=242.0, symmetry="quarter"))
    s.mode, s.balance = "fit", balance
    budget, t = Budget(), 0.0
    while t < 4.0 - 1e-12:
        dt = min(s.dt(), 4.0 - t)
        budget.advance(dt, s.rk.b, s.step(dt))
        t += dt
    Y, m = s.whole_state()
    ek = kinetic_energy(m, Y[Y_U], Y[Y_V]) / dE
    if ek_bound is None:
        assert ek > 1e-4  # either part alone does not hold the drop: the fit without the balance
    else:
        assert ek < ek_bound and abs(budget.W_sigma) / dE < 1e-3


def test_envelope_passes_drop_a_second_row_from_the_outer_row_fit_without_changing_a_clean_fit():
    """benchmarks/fitted_surface.py's envelope passes: points more than ENVELOPE_DEPTH dx inside
    the fitted curve lose their weight smoothly, so a second row that enters the outer-row
    candidates (its lambda below OUTER_LAMBDA on an opened surface) no longer spoils the fit. Two
    rings dx apart (radius 1 and 1 - dx, N = 30) as candidates: the plain fit fails its residual
    test (it lies between the rows), two envelope passes give the outer ring's own fit (to 1e-6 of
    kappa, within 1 % of -1/R), and on the outer ring alone the passes change nothing."""
    bm = benchmark("fitted_surface")
    FIT_OK, FIT_RESIDUAL, TRUST_RESIDUAL, fit_parabola = bm.FIT_OK, bm.FIT_RESIDUAL, bm.TRUST_RESIDUAL, bm.fit_parabola

    dx = 1.0 / 30

    def ring(r, shift):
        n = int(round(2 * math.pi * r / dx))
        th = (np.arange(n) + shift) * 2 * math.pi / n
        return r * np.cos(th), r * np.sin(th)

    (xo, yo), (xi, yi) = ring(1.0, 0.0), ring(1.0 - dx, 0.5)
    x, y = np.concatenate([xo, xi]), np.concatenate([yo, yi])
    nx, ny = x / np.hypot(x, y), y / np.hypot(x, y)
    both, outer = np.arange(x.size), np.arange(xo.size)

    def kappa(points, passes):
        why, _, b, c = fit_parabola(0, x, y, nx, ny, points, 8 * dx, dx, passes, TRUST_RESIDUAL)
        return why, 2 * c / (1 + b * b) ** 1.5

    assert kappa(both, 0)[0] == FIT_RESIDUAL
    why, k_outer = kappa(outer, 0)
    assert why == FIT_OK and abs(k_outer + 1.0) < 0.01
    for points in (both, outer):
        why, k = kappa(points, 2)
        assert why == FIT_OK and abs(k - k_outer) < 1e-6


def test_order_moves_a_displaced_outer_row_particle_back_onto_the_fitted_curve():
    """benchmarks/fitted_surface.py --order T: an outer-row particle moves onto the curve fitted to
    its row over T acoustic times h/c0, a velocity in dx/dt only. On a ring disc at rest (N = 20,
    whole) one outer particle pushed out by 0.3 dx gets an inward ordering velocity of 0.5-1 times
    0.3 dx c0/(T h) (the curve leans towards it by its own weight in its fit); the outer particles
    a support away get a hundredth of it or less, and the particles' accelerations are the same
    with and without the order."""
    FittedSolver = benchmark("fitted_surface").FittedSolver

    from rhodsph.eos import density
    from rhodsph.fields import Y_U, Y_V, Y_X, Y_Y

    x, y, dx = cases.ring_disc(20, 1.0)
    r = np.hypot(x, y)
    k = int(np.argmax(np.where(r > 1 - dx, x, -np.inf)))  # the outer particle on the +x axis
    x[k], y[k] = x[k] * (1 + 0.3 * dx / r[k]), y[k] * (1 + 0.3 * dx / r[k])  # now the outermost
    case = cases.from_particles(x, y, 0 * x, 0 * x, dx, volume=math.pi / x.size, We=1.0, Re=20.0)
    rho = np.full(x.size, density(1.0, case.options["rho0"], case.options["c0"]))  # p = sigma/R
    case.m, case.rho = case.m * rho / case.rho, rho
    s = FittedSolver(case)
    s.mode, s.balance, s.envelope, s.order_rough = "fit", True, 2, True
    s.dt()
    s.order_time = 0.0
    K0, _ = s.rhs(s.Y, 0)
    K0 = K0.copy()
    s.order_time = 10.0
    K1, _ = s.rhs(s.Y, 0)
    vx, vy = K1[Y_X] - K0[Y_X], K1[Y_Y] - K0[Y_Y]
    X, Y = s.Y[Y_X], s.Y[Y_Y]
    rr = np.hypot(X, Y)
    k = int(np.argmax(rr))  # the solver keeps its particles in its own order
    v_r = (X * vx + Y * vy) / rr
    scale = 0.3 * dx * s.c0 / (10.0 * s.h)
    assert -1.0 * scale < v_r[k] < -0.5 * scale
    far = (rr > 1 - dx) & (np.hypot(X - X[k], Y - Y[k]) > 2 * s.rw)
    assert np.max(np.hypot(vx[far], vy[far])) < 0.01 * scale
    assert np.array_equal(K1[Y_U], K0[Y_U]) and np.array_equal(K1[Y_V], K0[Y_V])


def _outer_row_forces(N, corrections, jitter):
    """RMS of the tangential and of the radial acceleration of the outer row of a ring disc of
    radius 1 at rest at the uniform Laplace pressure sigma/R (We = 1), its outer row moved along
    itself by ``jitter`` dx (normal, seeded)."""
    from rhodsph.eos import density
    from rhodsph.fields import Y_U, Y_V, Y_X, Y_Y
    x, y, dx = cases.ring_disc(N, 1.0)
    r = np.hypot(x, y)
    outer = r > 1 - dx
    th = np.arctan2(y, x) + outer * jitter * dx * np.random.default_rng(1).standard_normal(x.size)
    x, y = r * np.cos(th), r * np.sin(th)
    case = cases.from_particles(x, y, 0 * x, 0 * x, dx, volume=math.pi / x.size, We=1.0, Re=20.0,
                                csf_corrections=corrections)
    rho = np.full(x.size, density(1.0, case.options["rho0"], case.options["c0"]))  # p = sigma/R
    case.m, case.rho = case.m * rho / case.rho, rho
    s = Solver(case)
    s.dt()
    K, _ = s.rhs(s.Y, 0)
    X, Y = s.Y[Y_X], s.Y[Y_Y]
    rr = np.hypot(X, Y)
    a_t = (-Y * K[Y_U] + X * K[Y_V]) / rr
    a_r = (X * K[Y_U] + Y * K[Y_V]) / rr
    keep = rr > 1 - dx
    return np.sqrt(np.mean(a_t[keep] ** 2)), np.sqrt(np.mean(a_r[keep] ** 2))


def test_balanced_cancels_the_pressure_lattice_term_along_the_surface():
    """"balanced" (opt-in): on a drop at rest at its Laplace pressure the pair form of the
    pressure leaves -2 p V S on each surface particle, S = sum grad W V; Eq. 4 balances its part
    along n only, so an outer row moved along itself by 0.1 dx is pushed along the surface. The
    balanced tangential force cancels that part to the difference between p and sigma |kappa|:
    measured, RMS tangential acceleration 0.507 -> 0.023 at N = 20 (0.214 -> 0.0097 at N = 10),
    the radial one unchanged to 1e-3 (0.1 % of it)."""
    for N in (10, 20):
        t_eq4, r_eq4 = _outer_row_forces(N, list(DEFAULT_CSF), 0.1)
        t_bal, r_bal = _outer_row_forces(N, list(DEFAULT_CSF) + ["balanced"], 0.1)
        assert t_eq4 > 0.1  # the lattice term is there to cancel
        assert t_bal < 0.08 * t_eq4
        assert r_bal == pytest.approx(r_eq4, rel=0.005)


def test_eq4_balances_the_uniform_laplace_pressure_row_by_row_on_a_disc_at_rest():
    """Eq. 4's delta_F = 2|S| is the uniform pressure's lattice term: on the ring disc at rest at
    p = sigma/R the CSF force and the pressure force cancel row by row of particles, not only in
    total (benchmarks/laplace_rows.py; docs/physics.md §9). A force moved between rows (the spread)
    leaves an imbalance the uniform pressure cannot take, and the drop settles above sigma/R."""
    case = cases.static_drop(N=20, We=1.0, Re=100.0, symmetry="quarter")
    s = Solver(case)
    s.rhs(s.Y, 0)
    f_csf, f_p, _ = validation.row_forces(s, rows=6)  # per 2 pi sigma, the whole drop's pull
    assert 0.98 < f_csf.sum() < 1.05 and 0.95 < -f_p.sum() < 1.02  # the pull is 2 pi sigma
    assert f_csf[0] > 0.6  # most of it on the outer row
    assert np.max(np.abs(f_csf + f_p)) < 0.05, f_csf + f_p


def test_surface_force_and_pressure_give_the_continuum_capillary_stiffness_converging_with_n():
    """Displaced by a mode-m potential flow, a drop at rest must resist with the continuum's
    stiffness sigma pi (m^2 - 1)/R (the second variation of sigma L), which sets the capillary
    frequencies (benchmarks/capillary_stiffness.py; docs/physics.md §9). In this scheme Eq. 4
    gives only part of it: the pair form's surface term -2 p V S moves with the surface and gives
    the rest, in proportion to the drop's pressure, so the sum is the physical stiffness (measured
    1.001 for m = 2 at N = 20 and 40) and the kernel-smoothed modes converge to it with N
    (m = 4: 0.875 at N = 20, 0.949 at N = 40)."""
    k = {}
    for N in (20, 40):
        s = Solver(cases.static_drop(N=N, We=2.0 - math.sqrt(2.0), Re=242.0))
        k[N] = {m: validation.capillary_stiffness(s, m) for m in (2, 4)}
    for N in (20, 40):
        kc, kp = k[N][2]
        assert kc + kp == pytest.approx(1.0, abs=0.01), (N, kc, kp)
        assert 0.3 < kc < 0.5 and 0.5 < kp < 0.7  # Eq. 4 alone is well short of it
    t20, t40 = sum(k[20][4]), sum(k[40][4])
    assert 0.8 < t20 < t40 < 1.0 and (1.0 - t40) < 0.6 * (1.0 - t20), (t20, t40)


def test_piece_split_of_the_csf_work_sums_to_the_budget_stage_by_stage():
    """benchmarks/piece_work.py books each particle's CSF work from every Runge-Kutta stage's
    per-particle power with the stage weights: over a coalescence through contact (N = 16,
    quarter, to t = 0.6) the particles' work sums to the budget's W_sigma to round-off at every
    step, the whole cloud is one piece before contact, and the CSF's own surface length
    sigma sum V delta_F of the modelled particles with their images is the two drops' 4 pi R sigma
    to within 5 % (the lattice's discrete perimeter)."""
    bm = benchmark("piece_work")
    PieceSolver, csf_length, main_piece = bm.PieceSolver, bm.csf_length, bm.main_piece

    from rhodsph.energy import Budget

    case = cases.coalescence(N=16, symmetry="quarter")
    s = PieceSolver(case)
    budget, t, total, worst = Budget(), 0.0, 0.0, 0.0
    while t < 0.6 - 1e-12:
        dt = min(s.dt(), 0.6 - t)
        before = budget.W_sigma
        budget.advance(dt, s.rk.b, s.step(dt))
        if t == 0.0:
            assert main_piece(s).all()  # before contact the modelled half-drop is one piece
            length = csf_length(s, main_piece(s))
            assert abs(length / (4.0 * math.pi * case.sigma) - 1.0) < 0.05  # both drops: 4 pi R sigma
        step_work = float(np.sum(s.dw_sigma))
        worst = max(worst, abs(step_work - (budget.W_sigma - before)))
        total += step_work
        t += dt
    dE = case.attrs["dE"]
    assert budget.W_sigma / dE > 0.1  # the contact has done CSF work
    assert worst / dE < 1e-12 and abs(total - budget.W_sigma) / dE < 1e-10
