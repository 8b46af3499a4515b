"""Kernel, neighbour search, renormalisation: the building blocks of every term."""
import numpy as np
import pytest

from rhodsph import kernel
from rhodsph.cases import ring_disc
from rhodsph.neighbours import neighbour_list
from rhodsph.renormalisation import geometry

from conftest import lattice, pairs


def test_wendland_normalised_in_2d():
    # int W dA = 1 (radial quadrature), W' is the derivative of W
    h = 0.7
    r = np.linspace(0, 2 * h, 200001)
    integral = np.trapezoid(kernel.w_np(r, h) * 2 * np.pi * r, r)
    assert integral == pytest.approx(1.0, abs=1e-8)
    fd = np.gradient(kernel.w_np(r, h), r)
    assert np.max(np.abs(fd[1:-1] - kernel.dw_np(r, h)[1:-1])) < 1e-6 * kernel.w_np(0, h) / h


def test_shepard_sum_on_lattice():
    # Wendland C2 at h = 2 dx gives sum_j V_j W_ij = 1.0012 in the bulk of a Cartesian lattice
    dx = 0.1
    x, y = lattice(30, dx)
    h = 2 * dx
    i, j, _ = pairs(x, y, 2 * h)
    r = np.hypot(x[i] - x[j], y[i] - y[j])
    s = np.bincount(i, kernel.w_np(r, h) * dx * dx, minlength=x.size) + kernel.w_np(0.0, h) * dx * dx
    bulk = (np.abs(x) < 10 * dx) & (np.abs(y) < 10 * dx)
    assert np.all(np.abs(s[bulk] - 1.0) < 2e-3)
    assert np.mean(s[bulk]) == pytest.approx(1.0012, abs=2e-4)


def test_neighbour_list_is_exact_and_symmetric():
    rng = np.random.default_rng(1)
    x, y = rng.uniform(0, 1, 800), rng.uniform(0, 2, 800)
    start, nbr = neighbour_list(x, y, 0.11)
    d = np.hypot(x[:, None] - x[None, :], y[:, None] - y[None, :])
    truth = (d < 0.11) & ~np.eye(x.size, dtype=bool)
    got = np.zeros_like(truth)
    i = np.repeat(np.arange(x.size), np.diff(start))
    got[i, nbr] = True
    assert np.array_equal(got, truth)


def test_renormalised_gradient_of_linear_field_is_exact():
    dx = 0.05
    x, y = lattice(24, dx, jitter=0.2)
    h = 2 * dx
    vol = np.full(x.size, dx * dx)
    start, nbr = neighbour_list(x, y, 2 * h)
    lam, l11, l12, l22, sx, sy = geometry(x, y, vol, start, nbr, h)
    f = 3.0 * x - 2.0 * y + 0.5
    i = np.repeat(np.arange(x.size), np.diff(start))
    j = nbr.astype(np.int64)
    r = np.hypot(x[i] - x[j], y[i] - y[j])
    dwr = kernel.dw_np(r, h) / r
    gx = np.bincount(i, (f[j] - f[i]) * dwr * (x[i] - x[j]) * dx * dx, minlength=x.size)
    gy = np.bincount(i, (f[j] - f[i]) * dwr * (y[i] - y[j]) * dx * dx, minlength=x.size)
    Gx, Gy = l11 * gx + l12 * gy, l12 * gx + l22 * gy
    # exact wherever L is inverted (everywhere here, even on the edges)
    assert np.max(np.abs(Gx - 3.0)) < 1e-10
    assert np.max(np.abs(Gy + 2.0)) < 1e-10
    # the plain (unrenormalised) estimate is not exact near the edges: the test can fail
    assert np.max(np.abs(gx - 3.0)) > 0.1


def test_lambda_bulk_and_free_surface():
    x, y, dx = ring_disc(30)
    h = 2 * dx
    vol = np.full(x.size, np.pi / x.size)
    start, nbr = neighbour_list(x, y, 2 * h)
    lam = geometry(x, y, vol, start, nbr, h)[0]
    r = np.hypot(x, y)
    assert np.all(np.abs(lam[r < 1 - 5 * dx] - 1.0) < 0.03)  # ring lattice: 0.976-1.001
    # straight edge: half-plane lattice
    dx = 0.05
    x, y = lattice(40, dx)
    keep = y <= dx  # a flat top row
    x, y = x[keep], y[keep]
    vol = np.full(x.size, dx * dx)
    start, nbr = neighbour_list(x, y, 4 * dx)
    lam = geometry(x, y, vol, start, nbr, 2 * dx)[0]
    top = (y == y.max()) & (np.abs(x) < 0.5)
    assert np.all(np.abs(lam[top] - 0.5) < 0.05)


def test_capped_neighbour_build_gives_the_same_list_for_any_cap():
    rng = np.random.default_rng(5)
    x, y = rng.uniform(0, 1, 3000), rng.uniform(0, 1, 3000)
    s2, n2 = neighbour_list(x, y, 0.05)
    assert np.diff(s2).max() > 3
    for cap in (3, int(np.diff(s2).max()), 200):  # too small (rescan), exact, generous
        s1, n1 = neighbour_list(x, y, 0.05, cap=cap)
        assert np.array_equal(s1, s2) and np.array_equal(n1, n2)


def test_first_pass_sorts_out_the_support():
    """After a stage, each particle's segment of Solver.nbr_in holds its listed neighbours within
    R_W first (list order) and the skin's after them: together exactly its neighbour list."""
    from rhodsph import cases
    from rhodsph.fields import Y_X, Y_Y
    from rhodsph.solver import Solver

    s = Solver(cases.coalescence(N=12))
    for _ in range(3):  # particles off the initial lattice
        s.step(s.dt())
    s.rhs(s.Y, 0)
    x, y = s.Y[Y_X], s.Y[Y_Y]
    rw = 2.0 * s.h
    for i in range(0, s.n, 7):
        lo, stop, hi = s.start[i], s.stop_in[i], s.start[i + 1]
        listed = s.nbr[lo:hi]
        d2 = (x[i] - x[listed]) ** 2 + (y[i] - y[listed]) ** 2
        assert np.array_equal(s.nbr_in[lo:stop], listed[d2 < rw * rw])
        assert sorted(s.nbr_in[stop:hi]) == sorted(listed[d2 >= rw * rw])


def test_branch_free_pair_geometry_is_that_of_pair_inside_the_support():
    """kernel.pair_in_support (the vectorised pair loops' geometry) gives kernel.pair's (r, e, W,
    dW/dr) for every pair inside the support, the coincident pair (all zeros) and pairs at the
    support's edge (W, dW/dr -> 0) included."""
    h = 0.05
    rng = np.random.default_rng(11)
    r = np.concatenate([[0.0, 1e-9 * h, 2.0 * h * (1 - 1e-15), 2.0 * h * (1 - 1e-9)], rng.uniform(0.0, 2.0 * h, 500)])
    t = rng.uniform(0.0, 2.0 * np.pi, r.size)
    w_scale = float(kernel.w_np(0.0, h))
    dw_scale = float(np.max(np.abs(kernel.dw_np(np.linspace(0.0, 2.0 * h, 201), h))))
    for rr, tt in zip(r, t):
        xij, yij = rr * np.cos(tt), rr * np.sin(tt)
        if xij * xij + yij * yij >= 4.0 * h * h:
            continue
        want = np.array(kernel.pair(xij, yij, h, True, True))
        got = np.array(kernel.pair_in_support(xij, yij, h))
        scale = np.array([2.0 * h, 1.0, 1.0, w_scale, dw_scale])
        assert np.all(np.abs(got - want) <= 1e-14 * scale), (rr, got, want)
    assert kernel.pair_in_support(0.0, 0.0, h) == (0.0, 0.0, 0.0, 0.0, 0.0)


@pytest.mark.parametrize("scheme", ["rhod", "delta-plus"])
def test_first_pass_fields_are_the_pair_sums_of_their_terms(scheme):
    """Every field of the solver's first pass (rhs._pass_a_rows, whose pair loop reads its
    neighbours' data from the buffers the sorting loop fills) equals the same sums over the
    neighbour list formed here with numpy: moments and L, S, the renormalised gradients of rho, u
    and v, the centred divergence, the viscous force and its power, the shifting sums (Michel's
    V_j, Sun's m_j/(rho_i + rho_j)) and Michel's U_i, on a coalescence a few steps in."""
    from rhodsph import cases, fields as F, rhs
    from rhodsph.renormalisation import LAMBDA_GUARD
    from rhodsph.solver import Solver
    from rhodsph.terms.shifting import TENSILE_EPS
    from rhodsph.terms.viscosity import K_VISC

    s = Solver(cases.coalescence(N=12, Re=50.0, scheme=scheme))
    for _ in range(3):
        s.step(s.dt())
    s.rhs(s.Y, 0)
    n, h, A = s.n, s.h, s.A
    x, y, u, v, rho = (s.Y[k] for k in (F.Y_X, F.Y_Y, F.Y_U, F.Y_V, F.Y_RHO))
    m = s.m_ext[:n]
    vol = m / rho
    i = np.repeat(np.arange(n), np.diff(s.start)[:n])
    j = s.nbr[: s.start[n]].astype(np.int64)
    xij, yij = x[i] - x[j], y[i] - y[j]
    r = np.hypot(xij, yij)
    inside = r < 2.0 * h
    assert np.all(r[inside] > 0) and not np.all(inside)  # the skin's pairs are left out
    i, j, xij, yij, r = i[inside], j[inside], xij[inside], yij[inside], r[inside]
    ex, ey, w, dw, vj = xij / r, yij / r, kernel.w_np(r, h), kernel.dw_np(r, h), vol[j]

    def total(a):
        return np.bincount(i, a, minlength=n)

    f = -r * dw * vj
    a11, a12, a22 = total(f * ex * ex), total(f * ex * ey), total(f * ey * ey)
    lam = 0.5 * (a11 + a22) - np.sqrt(0.25 * (a11 - a22) ** 2 + a12 ** 2)
    det = a11 * a22 - a12 ** 2
    ok = (lam >= LAMBDA_GUARD) & (det > 0)
    l11 = np.where(ok, a22 / det, 1.0)
    l12 = np.where(ok, -a12 / det, 0.0)
    l22 = np.where(ok, a11 / det, 1.0)
    gw = dw * vj

    def renormalised(q):
        gx, gy = total(q * gw * ex), total(q * gw * ey)
        return l11 * gx + l12 * gy, l12 * gx + l22 * gy

    du, dv = u[j] - u[i], v[j] - v[i]
    du_e = du * ex + dv * ey
    fv = -K_VISC * s.mu * vol[i] * vj * du_e / r * dw
    fvx, fvy = total(fv * ex), total(fv * ey)
    clump = (1.0 + TENSILE_EPS * (w / s.wdx) ** 4) * dw
    clump = clump * (m[j] / (rho[i] + rho[j]) if s.scheme.shift == rhs.SHIFT_SUN else vj)
    expect = {
        F.A_LAM: lam, F.A_L11: l11, F.A_L12: l12, F.A_L22: l22,
        F.A_SX: total(gw * ex), F.A_SY: total(gw * ey),
        F.A_DRHO_CENTRED: total(-rho[i] * du_e * dw * vj),
        F.A_ACC_VISC_X: fvx / m, F.A_ACC_VISC_Y: fvy / m, F.A_P_VISC: fvx * u + fvy * v,
        F.A_CLUMP_X: total(clump * ex), F.A_CLUMP_Y: total(clump * ey),
    }
    expect[F.A_GRAD_RHO_X], expect[F.A_GRAD_RHO_Y] = renormalised(rho[j] - rho[i])
    expect[F.A_GRAD_U_X], expect[F.A_GRAD_U_Y] = renormalised(du)
    expect[F.A_GRAD_V_X], expect[F.A_GRAD_V_Y] = renormalised(dv)
    if not s.scheme.need_grad_rho:
        expect[F.A_GRAD_RHO_X] = expect[F.A_GRAD_RHO_Y] = 0.0 * lam
    if not s.scheme.need_grad_u:
        for k in (F.A_GRAD_U_X, F.A_GRAD_U_Y, F.A_GRAD_V_X, F.A_GRAD_V_Y):
            expect[k] = 0.0 * lam
    if s.scheme.shift == rhs.SHIFT_MICHEL:
        urel = np.zeros(n)
        np.maximum.at(urel, i, np.abs(du_e))  # U_i = max_j |(u_j - u_i).e_ij| over the support
        expect[F.A_U_REL] = urel
    for k, want in expect.items():
        scale = np.max(np.abs(want)) + 1e-300
        assert np.max(np.abs(A[:n, k] - want)) <= 1e-9 * scale, k
