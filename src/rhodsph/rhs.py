"""The fused neighbour passes that evaluate the right-hand side of one RK stage.

Which terms run is decided by :mod:`rhodsph.schemes`; the pair formulas live in
:mod:`rhodsph.terms` (one module per term) and in :mod:`rhodsph.renormalisation`. Here only the
loop structure: every pass is a gather loop (particle i writes its own entries only) inside
``prange``, so results do not depend on the thread count.

pass_a  positions + state only: M_i -> L_i, lambda_i; S_i = sum grad W V; renormalised grad rho
        and grad u; centred continuity; viscous force and its power; shifting sums.
pass_b  needs pass-a fields of neighbours: pressure force (centred, TIC or Riemann/MUSCL),
        density diffusion, numerical power P_N, shifting, grad lambda (surface tension).
normals the surface-tension normals (surface tension only), from grad lambda of pass b.
pass_c  needs the normals of neighbours (surface tension only): curvature and the surface force,
        all of it in :mod:`rhodsph.terms.surface_tension`.

The columns each pass writes are declared in :mod:`rhodsph.fields`; every pair loop starts with
:func:`rhodsph.kernel.pair` (pass_a) or reads what it gave from the stage's pair geometry
(pass_b). Pair notation: e = (x_i - x_j)/r, grad_i W_ij = dwij * e, s = -e
(from i to j).
"""
from __future__ import annotations

import math

from numba import njit, prange

from . import renormalisation as rn
from .fields import (A_CLUMP_X, A_CLUMP_Y, A_DRHO_CENTRED, A_ACC_VISC_X, A_ACC_VISC_Y,
                     A_GRAD_RHO_X, A_GRAD_RHO_Y, A_GRAD_U_X, A_GRAD_U_Y, A_GRAD_V_X, A_GRAD_V_Y,
                     A_L11, A_L12, A_L22, A_LAM, A_N_GEO_X, A_N_GEO_Y, A_P_VISC, A_SX, A_SY,
                     A_U_REL, B_ACC_X, B_ACC_Y, B_DRHO, B_GRAD_LAM_X, B_GRAD_LAM_Y,
                     B_NEAR_SURFACE, B_P_NUM, B_SHIFT_X, B_SHIFT_Y, N_HAS_NORMAL, N_N_X, N_N_Y)
from .kernel import pair
from .terms import continuity, momentum, riemann, shifting, viscosity
from .terms import surface_tension as st

# columns of the per-stage pair geometry (pass_a writes it, the later passes read it)
G_R, G_EX, G_EY, G_DW = 0, 1, 2, 3
PAIR_GEOMETRY = 4

# LLVM fast-math flags of the two full passes: a reciprocal where a divisor repeats (arcp), fused
# multiply-adds (contract), sums reassociated (reassoc), signed zeros ignored (nsz). Not "nnan" or
# "ninf": a NaN or an overflow must still reach the solver's guards. Each particle's sums keep one
# order fixed at compile time, so results still do not depend on the thread count.
FASTMATH = {"arcp", "contract", "reassoc", "nsz"}

# integer codes (numba kernels take ints, not strings)
DIFF_NONE, DIFF_DELTA, DIFF_RIEMANN = 0, 1, 2
SHIFT_NONE, SHIFT_SUN, SHIFT_MICHEL = 0, 1, 2


@njit(cache=True, parallel=True, fastmath=FASTMATH)
def pass_a(x, y, u, v, rho, m, vol, start, nbr, h, wdx, mu, need_grad_rho, need_grad_u,
           shift_kind, n_active, out, nbr_in, stop_in, geo):
    """First pass: writes the fields of fields.PASS_A to ``out`` (particle, field) for the first
    ``n_active`` particles (the modelled ones; mirror ghosts follow them, Solver).

    It also sorts out the neighbours inside the support: those of i (|x_ij| < R_W, coincident
    ones included) go to nbr_in[start[i]:stop_in[i]], in list order (the skin's after them, up
    to start[i + 1], in reverse order), with their pair geometry
    (r, e, dW/dr of kernel.pair; r = 0 for a coincident pair) in the same rows of ``geo``
    (columns G_*). The later passes of the stage read both: they skip the skin's pairs (a
    quarter of the list) without a test per pair, and do not recompute the square root, the
    division and the kernel, the longest chain of a pair's arithmetic."""
    viscous = mu > 0.0
    need_w = shift_kind != SHIFT_NONE
    rw2 = 4.0 * h * h
    for i in prange(n_active):
        xi = x[i]
        yi = y[i]
        ui = u[i]
        vi_ = v[i]
        rhoi = rho[i]
        voli = vol[i]
        a11 = 0.0
        a12 = 0.0
        a22 = 0.0
        sx = 0.0
        sy = 0.0
        grx = 0.0
        gry = 0.0
        gux = 0.0
        guy = 0.0
        gvx = 0.0
        gvy = 0.0
        divc = 0.0
        fvx = 0.0
        fvy = 0.0
        cx = 0.0
        cy = 0.0
        urel = 0.0
        kin = start[i]
        kout = start[i + 1]
        for k in range(start[i], start[i + 1]):
            j = nbr[k]
            xij = xi - x[j]
            yij = yi - y[j]
            r, ex, ey, wij, dwij = pair(xij, yij, h, need_w, True)
            if xij * xij + yij * yij < rw2:
                nbr_in[kin] = j
                geo[kin, G_R] = r
                geo[kin, G_EX] = ex
                geo[kin, G_EY] = ey
                geo[kin, G_DW] = dwij
                kin += 1
            else:
                kout -= 1
                nbr_in[kout] = j
            if r == 0.0:
                continue
            volj = vol[j]
            c11, c12, c22 = rn.pair_moment(r, dwij, ex, ey, volj)
            a11 += c11
            a12 += c12
            a22 += c22
            gw = dwij * volj
            sx += gw * ex
            sy += gw * ey
            du = u[j] - ui
            dv = v[j] - vi_
            du_e = du * ex + dv * ey
            divc += continuity.centred(rhoi, du_e, dwij, volj)
            if viscous:
                c = viscosity.force_factor(mu, du_e, r, dwij, voli, volj)
                fvx += c * ex
                fvy += c * ey
            if need_grad_rho:
                drho = rho[j] - rhoi
                grx += drho * gw * ex
                gry += drho * gw * ey
            if need_grad_u:
                gux += du * gw * ex
                guy += du * gw * ey
                gvx += dv * gw * ex
                gvy += dv * gw * ey
            if shift_kind == SHIFT_SUN:
                f = shifting.anticlump(wij, wdx) * dwij * m[j] / (rhoi + rho[j])
                cx += f * ex
                cy += f * ey
            elif shift_kind == SHIFT_MICHEL:
                f = shifting.anticlump(wij, wdx) * gw
                cx += f * ex
                cy += f * ey
                a = abs(du_e)
                urel = max(urel, a)
        stop_in[i] = kin
        lam = rn.min_eig(a11, a12, a22)
        l11, l12, l22 = rn.invert(a11, a12, a22, lam)
        out[i, A_LAM] = lam
        out[i, A_L11] = l11
        out[i, A_L12] = l12
        out[i, A_L22] = l22
        out[i, A_SX] = sx
        out[i, A_SY] = sy
        out[i, A_GRAD_RHO_X], out[i, A_GRAD_RHO_Y] = rn.apply(l11, l12, l22, grx, gry)
        out[i, A_GRAD_U_X], out[i, A_GRAD_U_Y] = rn.apply(l11, l12, l22, gux, guy)
        out[i, A_GRAD_V_X], out[i, A_GRAD_V_Y] = rn.apply(l11, l12, l22, gvx, gvy)
        out[i, A_DRHO_CENTRED] = divc
        out[i, A_ACC_VISC_X] = fvx / m[i]
        out[i, A_ACC_VISC_Y] = fvy / m[i]
        out[i, A_P_VISC] = fvx * ui + fvy * vi_
        out[i, A_CLUMP_X] = cx
        out[i, A_CLUMP_Y] = cy
        out[i, A_U_REL] = urel
        # geometric outward normal -L S / |L S|
        nx, ny = rn.apply(l11, l12, l22, sx, sy)
        nx = -nx
        ny = -ny
        nn = math.sqrt(nx * nx + ny * ny)
        if nn > 0.0:
            nx /= nn
            ny /= nn
        out[i, A_N_GEO_X] = nx
        out[i, A_N_GEO_Y] = ny


@njit(cache=True, parallel=True, fastmath=FASTMATH)
def pass_b(x, y, u, v, rho, m, vol, start, stop, nbr, geo, h, dx, rho0, c0, delta, diff_kind, tic, limiter,
           shift_kind, shift_coef, surface_tension, a, n_active, out):
    """Second pass: pressure, diffusion / Riemann fluxes, P_N, shifting, grad lambda; writes the
    fields of fields.PASS_B to ``out``.

    shift_coef: Sun: CFL Ma (2h)^2; Michel: beta = (R_W/dx)^3. The shift is a displacement for
    Sun, a velocity for Michel; grad lambda only with surface tension. The neighbours of i are
    nbr[start[i]:stop[i]] (those inside the support) with their geometry in ``geo``, and
    nbr[stop[i]:start[i + 1]] the skin's (pass_a).
    """
    rw = 2.0 * h
    for i in prange(n_active):
        xi = x[i]
        yi = y[i]
        ui = u[i]
        vi_ = v[i]
        rhoi = rho[i]
        voli = vol[i]
        pi_ = c0 * c0 * (rhoi - rho0)
        lami = a[i, A_LAM]
        # "near the free surface": i or a neighbour in the list with the skin has lambda <=
        # NEAR_SURFACE_LAMBDA (counted, not tested with an early exit: a counter adds without
        # a data-dependent branch). The skin's part here, the support's in the pair loop.
        n_free = 1 if lami <= shifting.NEAR_SURFACE_LAMBDA else 0
        for k in range(stop[i] if not tic else start[i], start[i + 1]):  # TIC needs it before the pair loop
            n_free += 1 if a[nbr[k], A_LAM] <= shifting.NEAR_SURFACE_LAMBDA else 0
        use_tic = tic and pi_ < 0.0 and n_free == 0
        grxi = a[i, A_GRAD_RHO_X]
        gryi = a[i, A_GRAD_RHO_Y]
        fpx = 0.0
        fpy = 0.0
        fcx = 0.0
        fcy = 0.0
        drho = 0.0
        glx = 0.0
        gly = 0.0
        for k in range(start[i], stop[i]):
            j = nbr[k]
            if not tic:
                n_free += 1 if a[j, A_LAM] <= shifting.NEAR_SURFACE_LAMBDA else 0
            r = geo[k, G_R]
            if r == 0.0:
                continue
            ex = geo[k, G_EX]
            ey = geo[k, G_EY]
            dwij = geo[k, G_DW]
            volj = vol[j]
            pj = c0 * c0 * (rho[j] - rho0)
            cc = momentum.force_factor(pi_ + pj, dwij, voli, volj)
            fcx -= cc * ex
            fcy -= cc * ey
            if diff_kind == DIFF_RIEMANN:
                # s = -e: from i to j; x_ji = r s
                sx = -ex
                sy = -ey
                gis = (grxi * sx + gryi * sy) * r
                gjs = (a[j, A_GRAD_RHO_X] * sx + a[j, A_GRAD_RHO_Y] * sy) * r
                rl, rr = riemann.reconstruct(rhoi, rho[j], gis, gjs, limiter)
                uis = ui * sx + vi_ * sy
                ujs = u[j] * sx + v[j] * sy
                gui = r * (sx * (a[i, A_GRAD_U_X] * sx + a[i, A_GRAD_U_Y] * sy)
                           + sy * (a[i, A_GRAD_V_X] * sx + a[i, A_GRAD_V_Y] * sy))
                guj = r * (sx * (a[j, A_GRAD_U_X] * sx + a[j, A_GRAD_U_Y] * sy)
                           + sy * (a[j, A_GRAD_V_X] * sx + a[j, A_GRAD_V_Y] * sy))
                ul, ur = riemann.reconstruct(uis, ujs, gui, guj, limiter)
                rbar = 0.5 * (rhoi + rho[j])
                ustar, pstar = riemann.solve(rl, rr, ul, ur, rho0, c0, rbar)
                c = momentum.force_factor(2.0 * pstar, dwij, voli, volj)
                fpx -= c * ex
                fpy -= c * ey
                drho += 2.0 * rhoi * (uis - ustar) * (-dwij) * volj
            else:
                if use_tic:
                    c = momentum.force_factor(momentum.pair_pressure(pi_, pj, True), dwij, voli, volj)
                    fpx -= c * ex
                    fpy -= c * ey
                else:
                    fpx -= cc * ex
                    fpy -= cc * ey
                if diff_kind == DIFF_DELTA:
                    gis = -(grxi * ex + gryi * ey)
                    gjs = -(a[j, A_GRAD_RHO_X] * ex + a[j, A_GRAD_RHO_Y] * ey)
                    psi_s = continuity.psi_dot_s(rho[j] - rhoi, r, gis, gjs)
                    drho += continuity.delta_diffusion(psi_s, dwij, volj)
            if surface_tension:
                g = (a[j, A_LAM] - lami) * dwij * volj
                glx += g * ex
                gly += g * ey
        near = n_free > 0
        if diff_kind == DIFF_RIEMANN:
            drho_tot = drho
        elif diff_kind == DIFF_DELTA:
            drho = delta * h * c0 * drho
            drho_tot = a[i, A_DRHO_CENTRED] + drho
        else:
            drho_tot = a[i, A_DRHO_CENTRED]
        # numerical power: what the scheme adds to the centred (exactly conservative) pair
        pn = ui * (fpx - fcx) + vi_ * (fpy - fcy)
        pn += m[i] * pi_ / (rhoi * rhoi) * (drho_tot - a[i, A_DRHO_CENTRED])
        out[i, B_ACC_X] = fpx / m[i] + a[i, A_ACC_VISC_X]
        out[i, B_ACC_Y] = fpy / m[i] + a[i, A_ACC_VISC_Y]
        out[i, B_DRHO] = drho_tot
        out[i, B_P_NUM] = pn
        shx = 0.0
        shy = 0.0
        if shift_kind == SHIFT_SUN:
            shx = -shift_coef * a[i, A_CLUMP_X]
            shy = -shift_coef * a[i, A_CLUMP_Y]
        elif shift_kind == SHIFT_MICHEL:
            shx, shy = shifting.michel_velocity(a[i, A_U_REL], a[i, A_CLUMP_X], a[i, A_CLUMP_Y],
                                                shift_coef, rw, dx)
        if shift_kind != SHIFT_NONE:
            shx, shy = shifting.surface_filter(shx, shy, lami, near, a[i, A_N_GEO_X], a[i, A_N_GEO_Y])
        out[i, B_SHIFT_X] = shx
        out[i, B_SHIFT_Y] = shy
        if surface_tension:
            out[i, B_GRAD_LAM_X], out[i, B_GRAD_LAM_Y] = rn.apply(a[i, A_L11], a[i, A_L12], a[i, A_L22], glx, gly)
        out[i, B_NEAR_SURFACE] = 1.0 if near else 0.0


@njit(cache=True, parallel=True)
def pass_ale(u, v, rho, m, vol, start, stop, nbr, geo, dux, duy, rho0, c0, n_active, acc_x, acc_y, drho, power):
    """The quasi-Lagrangian (ALE) terms of the shifting velocity (dux, duy) for the first
    n_active particles (shifting.ale_pair): acc_x, acc_y and drho the additions to du/dt and
    drho/dt, power their power on E_K + E_C, m_i u_i.acc_i + m_i p_i/rho_i^2 drho_i (part of P_N).
    The neighbours are those of pass_b (the support) with their pair geometry."""
    for i in prange(n_active):
        ui = u[i]
        vi_ = v[i]
        rhoi = rho[i]
        dxi = dux[i]
        dyi = duy[i]
        d = 0.0
        ax = 0.0
        ay = 0.0
        for k in range(start[i], stop[i]):
            r = geo[k, G_R]
            if r == 0.0:
                continue
            j = nbr[k]
            gx = geo[k, G_DW] * geo[k, G_EX]
            gy = geo[k, G_DW] * geo[k, G_EY]
            dr, c = shifting.ale_pair(rhoi, rho[j], dxi * gx + dyi * gy, dux[j] * gx + duy[j] * gy, vol[j])
            d += dr
            ax += c * (u[j] - ui)
            ay += c * (v[j] - vi_)
        ax /= rhoi
        ay /= rhoi
        acc_x[i] = ax
        acc_y[i] = ay
        drho[i] = d
        pi_ = c0 * c0 * (rhoi - rho0)
        power[i] = m[i] * (ui * ax + vi_ * ay) + m[i] * pi_ / (rhoi * rhoi) * d


@njit(cache=True, parallel=True)
def normals(b, a, rw, corr, n_active, out):
    """The surface-tension normals (fields.NORMALS) of the first n_active particles: st.particle_normal."""
    for i in prange(n_active):
        out[i, N_N_X], out[i, N_N_Y], out[i, N_HAS_NORMAL] = st.particle_normal(i, a, b, rw, corr)


@njit(cache=True, parallel=True)
def pass_c(x, y, u, v, rho, m, vol, start, stop, nbr, h, dx, sigma, c0, corr, strand_piece, a, nrm, n_active, out):
    """Third pass (surface tension): the surface force of the first n_active particles,
    st.csf_particle, written to ``out`` (fields.PASS_C). ``strand_piece`` flags the particles of
    pieces large enough for "strand-tension" (st.strand_pieces); the neighbours are those of
    pass_b."""
    for i in prange(n_active):
        st.csf_particle(i, x, y, u, v, m, vol, start, stop, nbr, h, dx, sigma, c0, corr, strand_piece, a, nrm, out)
