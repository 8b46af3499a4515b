"""The CSF force with its normal and curvature taken from the outer row's positions alone: with the
tangential balance it removes the drop at rest's spurious work at every N under the default
limiter; on a moving surface it does not hold (issue: W_sigma consistency).

Eq. 4's n_i (from grad lambda) and kappa_i (from the neighbours' normals) depend on the
kernel-scale positions of every row of i's support, interior rows included, and those rows feel
no reaction: the circulatory stiffness that pumps the drop at rest (docs/physics.md §9). This
replaces, after the solver's own surface-tension pass, the n and kappa of each particle that
Eq. 4 forces by those of a parabola fitted to the outer row near it:

  the outer row       particles with a normal, lambda < OUTER_LAMBDA (0.50 on the ring disc's
                      outer row, 0.69 on the second) and n_j . n_i > 0 (the same face), within
                      the fit radius (--fit-radius, 2 R_W by default: a search of its own, not
                      the neighbour list), i itself included where it is one of them;
  the fit             eta = a + b s + c s^2 in i's frame (s along the tangent of i's SPH normal,
                      eta along it), least squares with the kernel's weight of |x_j - x_i|;
  n, kappa            the fitted curve's normal and curvature at s = 0, kappa = 2c/(1 + b^2)^3/2
                      (-1/r on a circle), moved out by dx/2 as "surface-offset" does (the outer
                      row lies dx/2 inside the free surface);
  the force           F_i = V_i sigma kappa n delta_F,i, delta_F,i = 2|S_i| as in Eq. 4.

A fit with fewer than MIN_POINTS points, a near-singular one, one whose points lie further than
TRUST_RESIDUAL dx (RMS) from it, or one curved more than 1/radius keeps Eq. 4's force, and so does
a particle with both faces of a thread in its support (surface_tension.thread_normals); the fitted
curvature is clipped as Eq. 4's is (THREAD_KAPPA_MAX). --balance adds "balanced"'s tangential
force along the fitted n (surface_tension.balance_tangential: the part of the uniform pressure's
lattice term -2pV S along the surface, which a force along n leaves unbalanced), booked in P_corr.
--outer-only fits the outer row's own particles and leaves the inner rows with Eq. 4. "exact" takes
n and kappa of the circle r = 1 about the origin (the drop at rest only). The net-force removal is
applied to the replaced forces. The printout counts the particles that keep Eq. 4, by reason.
--envelope P adds P envelope passes to each fit: every point is weighted again by its residual from
the previous fit, 1 on or outside the curve, falling smoothly to 0 at ENVELOPE_DEPTH dx inside it,
so a second row whose lambda has fallen below OUTER_LAMBDA leaves the fit without a jump; --trust
sets the residual test (TRUST_RESIDUAL dx by default).

    python benchmarks/fitted_surface.py rest --N 20 30 40 60 --balance
    python benchmarks/fitted_surface.py rest --N 20 30 --modes default exact fit
    python benchmarks/fitted_surface.py disc --N 20 --balance --t-end 3
    python benchmarks/fitted_surface.py disc --N 30 40 --modes default fit --balance --t-end 6.6 --every 1.1 [--envelope 2]
    python benchmarks/fitted_surface.py coalescence --N 20 --balance [--outer-only] --t-end 3
    python benchmarks/fitted_surface.py coalescence --N 20 30 --modes fit --balance --set riemann_beta=c0

Quarter domain. Prints W_sigma, W_corr, E_K and Q_diss (the drop at rest, in the coalescence's
dE), and W_sigma against the level set's E_sigma0 - E_sigma with the gap (E_sigma0 - E_sigma) -
W_sigma, the datasets' (the disc, the coalescence); asserts nothing.
"""
from __future__ import annotations

import argparse
import math
import time

import numpy as np
from numba import njit, prange

import csf_work_sources as cws
from rhodsph import eos
from rhodsph.energy import Budget, kinetic_energy
from rhodsph.eos import compressible_energy
from rhodsph.fields import (A_LAM, A_SX, A_SY, C_ACC_SIGMA_X, C_ACC_SIGMA_Y, C_F_CSF_X, C_F_CSF_Y,
                            C_P_CORR, C_P_SIGMA, N_HAS_NORMAL, N_N_X, N_N_Y, Y_RHO, Y_U, Y_V, Y_X, Y_Y)
from rhodsph.kernel import w
from rhodsph.solver import Solver
from rhodsph.terms import surface_tension as st

OUTER_LAMBDA = 0.6  # between the ring disc's outer row (0.50) and second row (0.69)
MIN_POINTS = 4  # fewer outer-row points than this: Eq. 4's force stays
TRUST_RESIDUAL = 0.1  # weighted RMS distance of the points from the fitted parabola, in dx, above which Eq. 4 stays
DISC_AMPLITUDE = 0.2  # "disc": the mode-2 disc of the merged drop's size, amplitude 0.2 R (csf_work_sources)
SINGULAR = 1e-10  # det of the fit's normal matrix below this times its diagonal's product: Eq. 4 stays
ENVELOPE_DEPTH = 0.5  # --envelope: depth inside the fitted curve, in dx, where a point's weight reaches 0
# why a particle keeps Eq. 4 (fitted_forces' why; FIT_THREAD: both faces of a thread in its support)
FIT_OK, FIT_FEW, FIT_SINGULAR, FIT_RESIDUAL, FIT_CURVED, FIT_THREAD = 0, 1, 2, 3, 4, 5
FIT_REASONS = ("fitted", "few points", "singular", "residual", "curved", "thread")


@njit(cache=True, inline="always")
def fit_weight(xi, yi, xj, yj, nxi, nyi, nxj, nyj, rfit):
    """(weight, s, eta) of outer-row point j in i's fit: the kernel with support rfit at
    |x_j - x_i| (its normalisation cancels in the fit), 0 beyond rfit or on the other face
    (n_i . n_j <= 0); s, eta along i's tangent and normal."""
    ddx = xj - xi
    ddy = yj - yi
    d = math.sqrt(ddx * ddx + ddy * ddy)
    if d >= rfit or nxj * nxi + nyj * nyi <= 0.0:
        return 0.0, 0.0, 0.0
    return w(d, 0.5 * rfit), -ddx * nyi + ddy * nxi, ddx * nxi + ddy * nyi


@njit(cache=True, inline="always")
def envelope_weight(e, dx):
    """Weight of a point e (along the normal, outward > 0) from the fitted curve in an envelope
    pass: 1 on or outside it, falling smoothly (C1, Tukey's biweight on one side) to 0 at
    ENVELOPE_DEPTH dx inside it, so a row below the outer one drops out of the fit without a jump."""
    if e >= 0.0:
        return 1.0
    q = e / (ENVELOPE_DEPTH * dx)
    if q <= -1.0:
        return 0.0
    return (1.0 - q * q) ** 2


@njit(cache=True, inline="always")
def fit_parabola(i, x, y, nx, ny, outer, rfit, dx, passes, trust):
    """(why, a, b, c) of eta = a + b s + c s^2 fitted to the outer-row points ``outer`` within rfit of
    i (weighted least squares, normal equations by Cramer's rule). ``passes`` envelope passes
    follow the first fit, each weighting the points by envelope_weight of their residual from the
    one before. why is FIT_OK, or the reason Eq. 4 stays: FIT_FEW (fewer than MIN_POINTS points),
    FIT_SINGULAR, FIT_RESIDUAL (weighted RMS residual above trust dx) or FIT_CURVED (a
    curvature |2c| above 1/rfit: a surface not a graph over the fit's width)."""
    a = b = c = 0.0
    m00 = 0.0
    for it in range(passes + 1):
        pa, pb, pc = a, b, c
        m00 = m01 = m02 = m11 = m12 = m22 = r0 = r1 = r2 = 0.0
        cnt = 0
        for k in range(outer.size):
            j = outer[k]
            wj, s, eta = fit_weight(x[i], y[i], x[j], y[j], nx[i], ny[i], nx[j], ny[j], rfit)
            if it > 0:
                wj *= envelope_weight(eta - pa - pb * s - pc * s * s, dx)
            if wj == 0.0:
                continue
            s2 = s * s
            m00 += wj
            m01 += wj * s
            m02 += wj * s2
            m11 += wj * s2
            m12 += wj * s2 * s
            m22 += wj * s2 * s2
            r0 += wj * eta
            r1 += wj * s * eta
            r2 += wj * s2 * eta
            cnt += 1
        det = m00 * (m11 * m22 - m12 * m12) - m01 * (m01 * m22 - m12 * m02) + m02 * (m01 * m12 - m11 * m02)
        if cnt < MIN_POINTS:
            return FIT_FEW, 0.0, 0.0, 0.0
        if not det > SINGULAR * m00 * m11 * m22:
            return FIT_SINGULAR, 0.0, 0.0, 0.0
        a = (r0 * (m11 * m22 - m12 * m12) - m01 * (r1 * m22 - m12 * r2) + m02 * (r1 * m12 - m11 * r2)) / det
        b = (m00 * (r1 * m22 - m12 * r2) - r0 * (m01 * m22 - m12 * m02) + m02 * (m01 * r2 - r1 * m02)) / det
        c = (m00 * (m11 * r2 - r1 * m12) - m01 * (m01 * r2 - r1 * m02) + r0 * (m01 * m12 - m11 * m02)) / det
    res = 0.0
    for k in range(outer.size):
        j = outer[k]
        wj, s, eta = fit_weight(x[i], y[i], x[j], y[j], nx[i], ny[i], nx[j], ny[j], rfit)
        if passes > 0:
            wj *= envelope_weight(eta - pa - pb * s - pc * s * s, dx)  # the last solve's weights
        e = eta - a - b * s - c * s * s
        res += wj * e * e
    if res > m00 * (trust * dx) ** 2:
        return FIT_RESIDUAL, a, b, c  # the curve is returned for --order, which takes rough rows too
    if abs(2.0 * c) * rfit > 1.0:
        return FIT_CURVED, 0.0, 0.0, 0.0
    return FIT_OK, a, b, c


@njit(cache=True, parallel=True)
def fitted_forces(x, y, lam, nrm, forced, start, stop, nbr, h, dx, rfit, passes, trust, sigma, exact, balance,
                  sx, sy, p, vol, m, u, v, out, ok, why, order_rate, order_rough, order):
    """out[i] = (a_x, a_y, P_sigma, P_corr) of the force with the fitted n and kappa on each forced
    particle i < forced.size; ok[i] False where Eq. 4's force stays, why[i] the reason (FIT_*).
    order[i]: a velocity order_rate * a * n_i that moves an outer-row particle towards its fitted
    curve (a its offset along i's SPH normal), where the fit holds (``order_rough``: or fails only
    its residual test)."""
    nx = nrm[:, N_N_X]
    ny = nrm[:, N_N_Y]
    outer = np.nonzero((nrm[:, N_HAS_NORMAL] != 0.0) & (lam < OUTER_LAMBDA))[0]
    kmax = st.THREAD_KAPPA_MAX / dx
    for i in prange(forced.size):
        ok[i] = False
        why[i] = FIT_OK
        if not forced[i]:
            continue
        if st.thread_normals(i, x, y, start, stop, nbr, 2.0 * h, nrm):
            why[i] = FIT_THREAD
            continue  # where both faces of a thread are in the support, Eq. 4 with its thread rules stays
        if exact:
            r = math.sqrt(x[i] * x[i] + y[i] * y[i])
            fnx, fny, kap = x[i] / r, y[i] / r, -1.0
        else:
            why[i], a, b, c = fit_parabola(i, x, y, nx, ny, outer, rfit, dx, passes, trust)
            rough = order_rough and why[i] == FIT_RESIDUAL
            if order_rate > 0.0 and lam[i] < OUTER_LAMBDA and (why[i] == FIT_OK or rough):
                order[i, 0] = order_rate * a * nx[i]
                order[i, 1] = order_rate * a * ny[i]
            if why[i] != FIT_OK:
                continue
            g = math.sqrt(1.0 + b * b)
            fnx = (nx[i] + b * ny[i]) / g  # (-b t + n)/g with the tangent t = (-n_y, n_x)
            fny = (ny[i] - b * nx[i]) / g
            kap = st.surface_curvature(2.0 * c / (g * g * g), 0.5 * dx)
            kap = min(max(kap, -kmax), kmax)  # Eq. 4's clip ("thin-thread")
        ok[i] = True
        f = vol[i] * sigma * kap * 2.0 * math.sqrt(sx[i] * sx[i] + sy[i] * sy[i])
        ax = f * fnx / m[i]
        ay = f * fny / m[i]
        out[i, 2] = m[i] * (ax * u[i] + ay * v[i])
        out[i, 3] = 0.0
        if balance:
            bx, by = st.balance_tangential(sx[i], sy[i], fnx, fny, kap, p[i], sigma, vol[i])
            ax += bx / m[i]
            ay += by / m[i]
            out[i, 3] = bx * u[i] + by * v[i]
        out[i, 0] = ax
        out[i, 1] = ay


class FittedSolver(Solver):
    """Solver whose Eq. 4 force takes n and kappa from fitted_forces (``mode`` "fit" or "exact";
    "default" leaves the solver as it is)."""

    mode, balance, outer_only, fit_radius = "default", False, False, 2.0
    envelope, trust, order_time, order_rough = 0, TRUST_RESIDUAL, 0.0, False

    def rhs(self, Y, stage):
        if self.mode == "default" or self.sigma == 0.0:
            return super().rhs(Y, stage)
        znf = self.corr & st.ZERO_NET_FORCE
        self.corr &= ~st.ZERO_NET_FORCE  # removed below, from the replaced forces
        try:
            K, pw = super().rhs(Y, stage)
        finally:
            self.corr |= znf
        n = self.n
        Ye = self._extend(Y)
        ne = Ye.shape[1]
        C = self.C[:n]
        old = C[:, [C_ACC_SIGMA_X, C_ACC_SIGMA_Y]].copy()
        forced = (C[:, C_F_CSF_X] != 0.0) | (C[:, C_F_CSF_Y] != 0.0)
        if self.outer_only:
            forced &= self.A[:n, A_LAM] < OUTER_LAMBDA
        out = np.zeros((n, 4))
        ok = np.zeros(n, dtype=np.bool_)
        why = np.zeros(n, dtype=np.int64)
        order = np.zeros((n, 2))
        rate = self.c0 / (self.order_time * self.h) if self.order_time > 0.0 else 0.0
        vol = self.m_ext[:n] / Y[Y_RHO]
        fitted_forces(Ye[Y_X], Ye[Y_Y], self.A[:ne, A_LAM], self.NRM[:ne], forced, self.start, self.stop_in,
                      self.nbr_in, self.h, self.dx, self.fit_radius * self.rw, self.envelope, self.trust, self.sigma, self.mode == "exact",
                      self.balance, self.A[:n, A_SX], self.A[:n, A_SY], eos.pressure(Y[Y_RHO], self.rho0, self.c0),
                      vol, self.m_ext[:n], Y[Y_U], Y[Y_V], out, ok, why, rate, self.order_rough, order)
        self.n_kept = int(np.count_nonzero(forced & ~ok))
        self.kept_why = np.bincount(why[forced & ~ok], minlength=len(FIT_REASONS))
        for col, k in ((C_ACC_SIGMA_X, 0), (C_ACC_SIGMA_Y, 1), (C_P_SIGMA, 2), (C_P_CORR, 3)):
            C[ok, col] = out[ok, k]
        if znf:
            st.remove_net_force(Y[Y_U], Y[Y_V], self.m_ext[:n], vol, self.label, self.n_pieces, self.piece_keep, C)
        if rate > 0.0:  # a displacement of the outer row onto its fitted curve: it does no work
            K[Y_X] += order[:, 0]
            K[Y_Y] += order[:, 1]
        K[Y_U] += C[:, C_ACC_SIGMA_X] - old[:, 0]
        K[Y_V] += C[:, C_ACC_SIGMA_Y] - old[:, 1]
        pw.P_sigma = self.multiplicity * float(np.sum(C[:, C_P_SIGMA]))
        pw.P_corr = self.multiplicity * float(np.sum(C[:, C_P_CORR]))
        return K, pw


def run(scene, N, mode, balance, outer_only, fit_radius, t_end, every, opts, envelope=0, trust=TRUST_RESIDUAL,
        order_time=0.0, order_rough=False, amplitude=DISC_AMPLITUDE):
    case = cws.build(scene, N, {"symmetry": "quarter", **opts}, amplitude, cws.RE, cws.WE)
    s = FittedSolver(case)
    s.mode, s.balance, s.outer_only, s.fit_radius = mode, balance, outer_only, fit_radius
    s.envelope, s.trust, s.order_time, s.order_rough = envelope, trust, order_time, order_rough
    b = Budget()
    de = cws.DE

    def e_tot():
        Yw, mw = s.whole_state()
        return (kinetic_energy(mw, Yw[Y_U], Yw[Y_V]) + compressible_energy(mw, Yw[Y_RHO], s.rho0, s.c0)
                - b.Q_diss - b.W_sigma - b.W_corr)

    label = (mode + (f" (radius {fit_radius:g} R_W{f', {envelope} envelope passes' if envelope else ''}"
                     f"{f', trust {trust:g} dx' if trust != TRUST_RESIDUAL else ''}"
                     f"{f', ordered over {order_time:g} h/c0' if order_time else ''}"
                     f"{', rough rows too' if order_rough and order_time else ''})"
                     if mode == "fit" else "") + (" + balance" if balance else "")
             + (", outer row only" if outer_only else ""))
    amp = f", amplitude {amplitude:g} R" if scene == "disc" and amplitude != DISC_AMPLITUDE else ""
    print(f"\n{scene} N = {N}, {label}{amp}{', ' + str(opts) if opts else ''} (values / dE)", flush=True)
    es0, e0 = cws.surface_energy(s, case), e_tot()
    t, mark, max_w, max_dev, wall, status = 0.0, every, 0.0, 0.0, time.perf_counter(), "complete"
    while t < t_end - 1e-12:
        dt, failed = cws.advance(s, b, t, t_end)
        if failed:
            status = failed
            break
        t += dt
        max_w, max_dev = max(max_w, b.W_sigma), max(max_dev, abs(e_tot() - e0))
        if t >= mark - 1e-9:
            mark += every
            Yw, mw = s.whole_state()
            line = (f"  t = {t:5.2f}: W_sigma {b.W_sigma / de:+.5f}, W_corr {b.W_corr / de:+.6f}, "
                    f"Q_diss {b.Q_diss / de:+.5f}, E_K {kinetic_energy(mw, Yw[Y_U], Yw[Y_V]) / de:.2e}")
            if scene != "rest":
                ls = es0 - cws.surface_energy(s, case)
                line += f", level set {ls / de:+.4f}, gap {(ls - b.W_sigma) / de:+.4f}"
            kept = getattr(s, "n_kept", 0)
            why = ", ".join(f"{name} {k}" for name, k in zip(FIT_REASONS, getattr(s, "kept_why", ())) if k)
            print(line + f", Eq. 4 kept on {kept}" + (f" ({why})" if kept else ""), flush=True)
    print(f"  {status}; max W_sigma {max_w / de:.4f}, max |E_tot - E_tot(0)| {max_dev / de:.1e} dE, "
          f"{time.perf_counter() - wall:.0f} s", flush=True)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("scene", choices=("rest", "disc", "coalescence"))
    p.add_argument("--N", type=int, nargs="+", default=[20])
    p.add_argument("--modes", nargs="+", default=["default", "fit"], choices=("default", "exact", "fit"))
    p.add_argument("--balance", action="store_true", help="add the tangential balance along the fitted n")
    p.add_argument("--outer-only", action="store_true", help="fit the outer row only; inner rows keep Eq. 4")
    p.add_argument("--fit-radius", type=float, nargs="+", default=[2.0], help="the fit's radius, in R_W")
    p.add_argument("--envelope", type=int, default=0, metavar="PASSES",
                   help="envelope passes of the fit: points inside the fitted curve lose their weight smoothly")
    p.add_argument("--trust", type=float, default=TRUST_RESIDUAL, metavar="DX",
                   help="the fit's largest RMS residual, in dx, above which Eq. 4 stays")
    p.add_argument("--order", type=float, default=0.0, metavar="T",
                   help="move the outer row onto its fitted curve over T acoustic times h/c0 (0: off)")
    p.add_argument("--order-rough", action="store_true", help="--order also where the fit fails only its residual test")
    p.add_argument("--amplitude", type=float, default=DISC_AMPLITUDE, help="the disc's mode-2 amplitude, in R")
    p.add_argument("--t-end", type=float, default=None, help="6 (rest) or 6.1 (coalescence)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="a run option (riemann_beta=c0, ...)")
    p.add_argument("--every", type=float, default=None, help="print interval (2 rest, 0.5 coalescence)")
    args = p.parse_args(argv)
    t_end = args.t_end or (6.0 if args.scene == "rest" else 6.1)
    every = args.every or (2.0 if args.scene == "rest" else 0.5)
    for N in args.N:
        for mode in args.modes:
            fit = mode != "default"
            for radius in args.fit_radius if mode == "fit" else [0.0]:
                run(args.scene, N, mode, args.balance and fit, args.outer_only and fit, radius, t_end, every,
                    cws.parse_options(args.set), args.envelope if mode == "fit" else 0, args.trust,
                    args.order if mode == "fit" else 0.0, args.order_rough, args.amplitude)


if __name__ == "__main__":
    main()
