"""The fused neighbour passes that evaluate the right-hand side of one RK stage.

Which terms run is decided by :mod:`rhodsph.schemes`; the pair formulas live in
:mod:`rhodsph.terms` (one module per term) and in :mod:`rhodsph.renormalisation`. Here only the
loop structure: every pass is a gather loop (particle i writes its own entries only) inside
``prange``, so results do not depend on the thread count.

pass_a  positions + state only: M_i -> L_i, lambda_i; S_i = sum grad W V; renormalised grad rho
        and grad u; centred continuity; viscous force and its power; shifting sums.
pass_b  needs pass-a fields of neighbours: pressure force (centred, TIC or Riemann/MUSCL),
        density diffusion, numerical power P_N, shifting, grad lambda (surface tension).
pass_c  needs the normals of neighbours (surface tension only): curvature and the CSF force.

Pair notation: e = (x_i - x_j)/r, grad_i W_ij = dwij * e, s = -e (from i to j).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from . import renormalisation as rn
from .kernel import dw, w_dw
from .terms import continuity, momentum, riemann, shifting, viscosity
from .terms import surface_tension as st

# integer codes (numba kernels take ints, not strings)
DIFF_NONE, DIFF_DELTA, DIFF_RIEMANN = 0, 1, 2
SHIFT_NONE, SHIFT_SUN, SHIFT_MICHEL = 0, 1, 2


@njit(cache=True, parallel=True)
def pass_a(x, y, u, v, rho, m, vol, start, nbr, h, wdx, mu, need_grad_rho, need_grad_u,
           shift_kind, out):
    """First pass. ``out`` is a 2-D array (n, n_fields) of the fields listed in A_FIELDS
    (particle-major, so that the fields of a neighbour are one cache line)."""
    n = x.size
    rw = 2.0 * h
    viscous = mu > 0.0
    for i in prange(n):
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
        for k in range(start[i], start[i + 1]):
            j = nbr[k]
            ex = xi - x[j]
            ey = yi - y[j]
            r2 = ex * ex + ey * ey
            if r2 >= rw * rw or r2 == 0.0:  # coincident particles (spray collisions) carry no pair term
                continue
            r = math.sqrt(r2)
            ir = 1.0 / r
            ex *= ir
            ey *= ir
            if shift_kind == SHIFT_NONE:
                wij = 0.0
                dwij = dw(r, h)
            else:
                wij, dwij = w_dw(r, h)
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
                if a > urel:
                    urel = a
        lam = rn.min_eig(a11, a12, a22)
        l11, l12, l22 = rn.invert(a11, a12, a22, lam)
        out[i, 0] = lam
        out[i, 1] = l11
        out[i, 2] = l12
        out[i, 3] = l22
        out[i, 4] = sx
        out[i, 5] = sy
        out[i, 6] = l11 * grx + l12 * gry
        out[i, 7] = l12 * grx + l22 * gry
        out[i, 8] = l11 * gux + l12 * guy
        out[i, 9] = l12 * gux + l22 * guy
        out[i, 10] = l11 * gvx + l12 * gvy
        out[i, 11] = l12 * gvx + l22 * gvy
        out[i, 12] = divc
        out[i, 13] = fvx / m[i]
        out[i, 14] = fvy / m[i]
        out[i, 15] = fvx * ui + fvy * vi_
        out[i, 16] = cx
        out[i, 17] = cy
        out[i, 18] = urel
        # geometric outward normal -L S / |L S|
        nx = -(l11 * sx + l12 * sy)
        ny = -(l12 * sx + l22 * sy)
        nn = math.sqrt(nx * nx + ny * ny)
        if nn > 0.0:
            nx /= nn
            ny /= nn
        out[i, 19] = nx
        out[i, 20] = ny


A_FIELDS = ("lam", "l11", "l12", "l22", "sx", "sy", "grx", "gry", "gux", "guy", "gvx", "gvy",
            "drho_c", "avx", "avy", "pv", "cx", "cy", "urel", "ngx", "ngy")


@njit(cache=True, parallel=True)
def pass_b(x, y, u, v, rho, m, vol, start, nbr, h, dx, rho0, c0, delta, diff_kind, tic, limiter,
           shift_kind, shift_coef, surface_tension, a, out):
    """Second pass: pressure, diffusion / Riemann fluxes, P_N, shifting, grad lambda.

    shift_coef: Sun: CFL Ma (2h)^2; Michel: beta = (R_W/dx)^3.
    Writes out[0..1] acceleration (pressure + viscous), out[2] drho/dt, out[3] P_N,i,
    out[4..5] the shift (a displacement for Sun, a velocity for Michel), out[6..7] grad lambda,
    out[8] 1.0 where i is a free-surface particle or neighbours one.
    """
    n = x.size
    rw = 2.0 * h
    for i in prange(n):
        xi = x[i]
        yi = y[i]
        ui = u[i]
        vi_ = v[i]
        rhoi = rho[i]
        voli = vol[i]
        pi_ = c0 * c0 * (rhoi - rho0)
        lami = a[i, 0]
        near = lami <= shifting.LAMBDA_SURFACE
        if not near:
            for k in range(start[i], start[i + 1]):
                if a[nbr[k], 0] <= shifting.LAMBDA_SURFACE:
                    near = True
                    break
        use_tic = tic and pi_ < 0.0 and not near
        grxi = a[i, 6]
        gryi = a[i, 7]
        fpx = 0.0
        fpy = 0.0
        fcx = 0.0
        fcy = 0.0
        drho = 0.0
        glx = 0.0
        gly = 0.0
        for k in range(start[i], start[i + 1]):
            j = nbr[k]
            ex = xi - x[j]
            ey = yi - y[j]
            r2 = ex * ex + ey * ey
            if r2 >= rw * rw or r2 == 0.0:  # coincident particles (spray collisions) carry no pair term
                continue
            r = math.sqrt(r2)
            ex /= r
            ey /= r
            dwij = dw(r, h)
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
                gjs = (a[j, 6] * sx + a[j, 7] * sy) * r
                rl, rr = riemann.reconstruct(rhoi, rho[j], gis, gjs, limiter)
                uis = ui * sx + vi_ * sy
                ujs = u[j] * sx + v[j] * sy
                gui = r * (sx * (a[i, 8] * sx + a[i, 9] * sy) + sy * (a[i, 10] * sx + a[i, 11] * sy))
                guj = r * (sx * (a[j, 8] * sx + a[j, 9] * sy) + sy * (a[j, 10] * sx + a[j, 11] * sy))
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
                    gjs = -(a[j, 6] * ex + a[j, 7] * ey)
                    psi_s = continuity.psi_dot_s(rho[j] - rhoi, r, gis, gjs)
                    drho += continuity.delta_diffusion(psi_s, dwij, volj)
            if surface_tension:
                g = (a[j, 0] - lami) * dwij * volj
                glx += g * ex
                gly += g * ey
        if diff_kind == DIFF_RIEMANN:
            drho_tot = drho
        elif diff_kind == DIFF_DELTA:
            drho = delta * h * c0 * drho
            drho_tot = a[i, 12] + drho
        else:
            drho_tot = a[i, 12]
        # numerical power: what the scheme adds to the centred (exactly conservative) pair
        pn = ui * (fpx - fcx) + vi_ * (fpy - fcy)
        pn += m[i] * pi_ / (rhoi * rhoi) * (drho_tot - a[i, 12])
        out[i, 0] = fpx / m[i] + a[i, 13]
        out[i, 1] = fpy / m[i] + a[i, 14]
        out[i, 2] = drho_tot
        out[i, 3] = pn
        shx = 0.0
        shy = 0.0
        if shift_kind == SHIFT_SUN:
            shx = -shift_coef * a[i, 16]
            shy = -shift_coef * a[i, 17]
        elif shift_kind == SHIFT_MICHEL:
            shx, shy = shifting.michel_velocity(a[i, 18], a[i, 16], a[i, 17], shift_coef, rw, dx)
        if shift_kind != SHIFT_NONE:
            shx, shy = shifting.surface_filter(shx, shy, lami, near, a[i, 19], a[i, 20])
        out[i, 4] = shx
        out[i, 5] = shy
        if surface_tension:
            out[i, 6] = a[i, 1] * glx + a[i, 2] * gly
            out[i, 7] = a[i, 2] * glx + a[i, 3] * gly
        out[i, 8] = 1.0 if near else 0.0


B_FIELDS = ("ax", "ay", "drho", "pn", "shx", "shy", "glx", "gly", "near")


@njit(cache=True, parallel=True)
def normals(b, a, rw, corr, out):
    """Surface-tension normals n = -grad lambda/|grad lambda| where valid (else 0).

    With the thin-thread correction, a surface particle (lambda <= 0.75) whose lambda gradient
    vanishes sits where both faces are in one support (a thread two or three particles thick:
    lambda is symmetric across it); it takes the geometric normal -L S/|L S| instead.
    """
    n = out.shape[0]
    thread = st.has(corr, st.THIN_THREAD)
    for i in prange(n):
        gx = b[i, 6]
        gy = b[i, 7]
        g = math.sqrt(gx * gx + gy * gy)
        out[i, 0] = 0.0
        out[i, 1] = 0.0
        out[i, 2] = 0.0
        if st.valid_normal(a[i, 0], g, rw, corr):
            out[i, 0] = -gx / g
            out[i, 1] = -gy / g
            out[i, 2] = 1.0
        elif thread and a[i, 0] <= shifting.LAMBDA_SURFACE:
            sn = math.sqrt(a[i, 4] * a[i, 4] + a[i, 5] * a[i, 5])
            if sn * rw > st.BAND_GRAD:
                out[i, 0] = a[i, 19]
                out[i, 1] = a[i, 20]
                out[i, 2] = 1.0


@njit(cache=True, inline="always")
def _store_force(i, fx, fy, kap, share, m, u, v, out):
    """Write particle i's surface force: acceleration, power F.u, curvature, and its 'forced'
    weight (its share, times V delta_F, of a piece's net force in remove_net_force)."""
    out[i, 0] = fx / m[i]
    out[i, 1] = fy / m[i]
    out[i, 2] = fx * u[i] + fy * v[i]
    out[i, 3] = kap
    out[i, 5] = share


@njit(cache=True, inline="always")
def _strand_body(i, x, y, u, v, a, start, nbr, h):
    """The body behind strand tip i: its weight in [0, 1] and mean velocity. Neighbours count by
    W_ij times how little of a tip they are (1 - strand_tip), the weight is that sum over W(h)
    (one non-tip neighbour at R_W/2), capped at 1, so it too changes continuously. A cluster of
    two or three particles is all tips (weight 0): pulling them together would only compress a
    sub-kernel droplet (to p ~ 8 sigma/dx, past the density guard at We ~ 1)."""
    rw = 2.0 * h
    ws = 0.0
    ub = 0.0
    vb = 0.0
    for k in range(start[i], start[i + 1]):
        j = nbr[k]
        ddx = x[i] - x[j]
        ddy = y[i] - y[j]
        r2 = ddx * ddx + ddy * ddy
        if r2 < rw * rw and j != i:
            wij, _ = w_dw(math.sqrt(r2), h)
            wij *= 1.0 - st.strand_tip(a[j, 0], a[j, 4], a[j, 5], rw)
            ws += wij
            ub += wij * u[j]
            vb += wij * v[j]
    if ws > 0.0:
        ub /= ws
        vb /= ws
    wref, _ = w_dw(h, h)
    return min(1.0, ws / wref), ub, vb


@njit(cache=True, parallel=True)
def pass_c(x, y, u, v, rho, m, vol, start, nbr, h, dx, sigma, c0, corr, strand_piece, a, nrm, out):
    """Third pass (surface tension): curvature and the CSF force F_i = V_i sigma kappa n delta_F.

    Writes out[0..1] the acceleration F/m, out[2] the power F.u, out[3] kappa, out[4] delta_F,
    out[5] the particle's 'forced' weight (0: no force; 1: CSF; strand tips: their tip weight).
    ``strand_piece`` flags the particles of pieces large enough for "strand-tension" (Solver._neighbours).
    """
    n = x.size
    rw = 2.0 * h
    renorm = st.has(corr, st.RENORMALISE)
    thread = st.has(corr, st.THIN_THREAD)
    isolated = st.has(corr, st.ISOLATED)
    offset = st.has(corr, st.SURFACE_OFFSET)
    same_face = st.has(corr, st.SAME_FACE)
    strand = st.has(corr, st.STRAND_TENSION)
    kmax = 0.5 / dx
    for i in prange(n):
        out[i, 0] = 0.0
        out[i, 1] = 0.0
        out[i, 2] = 0.0
        out[i, 3] = 0.0
        out[i, 5] = 0.0
        dfi = 2.0 * math.sqrt(a[i, 4] * a[i, 4] + a[i, 5] * a[i, 5])
        out[i, 4] = dfi
        tip = st.strand_tip(a[i, 0], a[i, 4], a[i, 5], rw) if strand and strand_piece[i] else 0.0
        if tip > 0.0:
            body, ub, vb = _strand_body(i, x, y, u, v, a, start, nbr, h)
            if body > 0.0:
                # the tip of a single-file strand: the line tension 2 sigma of a thread's two
                # faces, pulling it back toward its neighbours (S = sum grad W V points at them),
                # capped and eased off as the tip closes on them (st.strand_pull)
                sn = 0.5 * dfi
                close = ((u[i] - ub) * a[i, 4] + (v[i] - vb) * a[i, 5]) / sn
                f = tip * body * st.strand_pull(sigma, m[i], h, c0, close) / sn
                _store_force(i, f * a[i, 4], f * a[i, 5], 0.0, tip * body, m, u, v, out)
                continue
        if nrm[i, 2] == 0.0:
            continue
        if isolated and a[i, 0] < st.ISOLATED_LAMBDA:
            continue
        nxi = nrm[i, 0]
        nyi = nrm[i, 1]
        use_geo = False
        if thread:
            for k in range(start[i], start[i + 1]):
                j = nbr[k]
                if nrm[j, 2] != 0.0 and nxi * nrm[j, 0] + nyi * nrm[j, 1] < st.THREAD_COS:
                    ddx = x[i] - x[j]
                    ddy = y[i] - y[j]
                    if ddx * ddx + ddy * ddy < rw * rw:
                        use_geo = True
                        break
            if use_geo:
                nxi = a[i, 19]
                nyi = a[i, 20]
        # G_cb = sum_j (n_j - n_i)_c (grad_i W_ij)_b V_j;  div n = sum L_cb G_cb
        g11 = 0.0
        g12 = 0.0
        g21 = 0.0
        g22 = 0.0
        b11 = 0.0
        b12 = 0.0
        b22 = 0.0
        for k in range(start[i], start[i + 1]):
            j = nbr[k]
            ex = x[i] - x[j]
            ey = y[i] - y[j]
            r2 = ex * ex + ey * ey
            if r2 >= rw * rw or r2 == 0.0:  # coincident particles (spray collisions) carry no pair term
                continue
            if renorm and nrm[j, 2] == 0.0:
                continue
            r = math.sqrt(r2)
            ex /= r
            ey /= r
            dwij = dw(r, h)
            volj = vol[j]
            gw = dwij * volj
            if use_geo:
                nxj = a[j, 19]
                nyj = a[j, 20]
            else:
                nxj = nrm[j, 0]
                nyj = nrm[j, 1]
            if same_face and nxi * nxj + nyi * nyj < 0.0:  # the other face of a thread or neck
                continue
            dnx = nxj - nxi
            dny = nyj - nyi
            g11 += dnx * gw * ex
            g12 += dnx * gw * ey
            g21 += dny * gw * ex
            g22 += dny * gw * ey
            if renorm:
                c11, c12, c22 = rn.pair_moment(r, dwij, ex, ey, volj)
                b11 += c11
                b12 += c12
                b22 += c22
        l11 = a[i, 1]
        l12 = a[i, 2]
        l22 = a[i, 3]
        if renorm:
            # renormalise on the valid subset (correction 2); fall back to the full L_i
            lv = rn.min_eig(b11, b12, b22)
            if lv >= rn.LAMBDA_GUARD:
                l11, l12, l22 = rn.invert(b11, b12, b22, lv)
        kap = -(l11 * g11 + l12 * g12 + l12 * g21 + l22 * g22)
        if offset:
            kap = st.surface_curvature(kap, dx)
        if thread:
            kap = min(max(kap, -kmax), kmax)
        voli = vol[i]
        f = voli * sigma * kap * dfi
        _store_force(i, f * nxi, f * nyi, kap, 1.0, m, u, v, out)


C_FIELDS = ("ax", "ay", "psig", "kappa", "delta_f", "forced")


@njit(cache=True)
def remove_net_force(u, v, m, vol, label, n_pieces, out):
    """"zero-net-force" [derived]: on a closed surface sigma * oint kappa n ds = 0, so the CSF
    force summed over one connected piece of fluid must vanish. Discretely it does not (a clipped
    kappa at a stub or strand tip is worth ~sigma by itself, and it pushed the separated bulbs of
    the break-up scene apart); subtract each piece's net force from its forced particles in
    proportion to V_i delta_F,i, their share of the surface, times their 'forced' weight (1 for a
    CSF particle, the tip weight for a strand tip, so that a tip fading out of a strand also
    fades out of the removal), and recompute the power F.u.

    Serial, with sums in particle order: independent of the thread count.
    """
    n = u.size
    fx = np.zeros(n_pieces)
    fy = np.zeros(n_pieces)
    wsum = np.zeros(n_pieces)
    for i in range(n):
        if out[i, 5] == 0.0:
            continue  # carries no force (no normal, or isolated)
        c = label[i]
        fx[c] += out[i, 0] * m[i]
        fy[c] += out[i, 1] * m[i]
        wsum[c] += vol[i] * out[i, 4] * out[i, 5]
    for i in range(n):
        if out[i, 5] == 0.0:
            continue
        c = label[i]
        if wsum[c] <= 0.0:
            continue
        share = vol[i] * out[i, 4] * out[i, 5] / wsum[c]
        out[i, 0] -= fx[c] * share / m[i]
        out[i, 1] -= fy[c] * share / m[i]
        out[i, 2] = m[i] * (out[i, 0] * u[i] + out[i, 1] * v[i])
