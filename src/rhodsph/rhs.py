"""The fused neighbour passes that evaluate the right-hand side of one RK stage.

Which terms run is decided by :mod:`rhodsph.schemes`; the pair formulas live in
:mod:`rhodsph.terms` (one module per term) and in :mod:`rhodsph.renormalisation`. Here only the
loop structure: every pass is a gather loop (particle i writes its own entries only): a serial
kernel over a range of particles (``_*_rows``) run over contiguous chunks by a ``prange`` loop
(``_*_par``) for the two vector passes, a ``prange`` loop over particles for the others, so
results depend neither on the thread count nor on which process compiled the kernels (below).

pass_a  positions + state only: M_i -> L_i, lambda_i; S_i = sum grad W V; renormalised grad rho
        and grad u; centred continuity; viscous force and its power; shifting sums.
pass_b  needs pass-a fields of neighbours: pressure force (centred, TIC or Riemann/MUSCL),
        density diffusion, numerical power P_N, shifting, grad lambda (surface tension).
normals the surface-tension normals (surface tension only), from grad lambda of pass b.
pass_c  needs the normals of neighbours (surface tension only): curvature and the surface force,
        all of it in :mod:`rhodsph.terms.surface_tension`.
spread_weights, spread
        ("spread-force" only) the CSF force of pass_c spread over each particle's support: the
        weight sums D first, then each particle's share of its neighbours' forces.

The columns each pass writes are declared in :mod:`rhodsph.fields`; the pair loops over the
support start with :func:`rhodsph.kernel.pair_in_support`, and those of pass_a and pass_b are
written to compile to vector code (pass_a's docstring says how). Pair notation:
e = (x_i - x_j)/r, grad_i W_ij = dwij * e, s = -e (from i to j).
"""
from __future__ import annotations

import math

import numba
import numpy as np
from numba import njit, prange, types

from . import renormalisation as rn
from .fields import (A_CLUMP_X, A_CLUMP_Y, A_DRHO_CENTRED, A_ACC_VISC_X, A_ACC_VISC_Y,
                     A_GRAD_RHO_X, A_GRAD_RHO_Y, A_GRAD_U_X, A_GRAD_U_Y, A_GRAD_V_X, A_GRAD_V_Y,
                     A_L11, A_L12, A_L22, A_LAM, A_N_GEO_X, A_N_GEO_Y, A_P_VISC, A_SX, A_SY, A_THREAD,
                     A_U_REL, B_ACC_X, B_ACC_Y, B_DRHO, B_GRAD_LAM_X, B_GRAD_LAM_Y,
                     B_NEAR_SURFACE, B_P_NUM, B_SHIFT_X, B_SHIFT_Y, C_F_CSF_X, C_F_CSF_Y, C_SPREAD_WEIGHT,
                     N_HAS_NORMAL, N_N_X, N_N_Y)
from .kernel import pair_in_support
from .terms import continuity, momentum, riemann, shifting, viscosity
from .terms import surface_tension as st

# LLVM fast-math flags of the two full passes: a reciprocal where a divisor repeats (arcp), fused
# multiply-adds (contract), sums reassociated (reassoc), signed zeros ignored (nsz). Not "nnan" or
# "ninf": a NaN or an overflow must still reach the solver's guards. Each particle's sums keep one
# order fixed at compile time, so results still do not depend on the thread count.
FASTMATH = {"arcp", "contract", "reassoc", "nsz"}

# Threads of the passes. The pair loops of pass_a and pass_b need "reassoc" to vectorise, and a
# prange loop that contains such a loop, written in it or inlined into it from a serial kernel,
# rounds differently in the process that compiled it and in the processes that load it from
# numba's cache (measured: 1e-13 relative in the pass outputs; numba issue 10617 reports cached
# parallel code optimised differently; tests/test_determinism.py). So their prange drivers call
# the serial kernel through a function pointer (a first-class function argument of the kernel's
# signature, SIG_A / SIG_B): LLVM cannot inline it, and the kernel is the serial code it was
# compiled as, whichever process compiled it. The other passes have no fast-math and are plain
# prange loops over particles. CHUNKS_PER_THREAD balances the chunks' uneven cost (docs/performance.md).
CHUNKS_PER_THREAD = 4


def chunks():
    """How many contiguous chunks a pass is cut into: CHUNKS_PER_THREAD per thread of the
    solver (numba.get_num_threads(): simulate's ``threads``)."""
    return CHUNKS_PER_THREAD * numba.get_num_threads()


# the signatures of the two vector kernels (the types the solver passes: contiguous float64
# fields, int64 list offsets, int32 neighbour indices, the (particle, field) workspaces)
F1, I1, J1, F2 = types.float64[::1], types.int64[::1], types.int32[::1], types.float64[:, ::1]
f8, i8, b1 = types.float64, types.int64, types.boolean
SIG_A = types.void(F1, F1, F1, F1, F1, F1, F1, I1, J1, f8, f8, f8, b1, b1, i8, F2, J1, I1, i8, i8)
SIG_B = types.void(F1, F1, F1, F1, F1, F1, F1, I1, I1, J1, f8, f8, f8, f8, f8, i8, b1, i8, i8, i8, f8, b1, F2,
                   F2, i8, i8)

# integer codes (numba kernels take ints, not strings)
DIFF_NONE, DIFF_DELTA, DIFF_RIEMANN = 0, 1, 2
SHIFT_NONE, SHIFT_SUN, SHIFT_MICHEL = 0, 1, 2


def pass_a(x, y, u, v, rho, m, vol, start, nbr, h, wdx, mu, need_grad_rho, need_grad_u,
           shift_kind, n_active, out, nbr_in, stop_in):
    """First pass (:func:`_pass_a_rows` over the first ``n_active`` particles, in chunks on the
    solver's threads: :func:`_pass_a_par`)."""
    _pass_a_par(_pass_a_rows, x, y, u, v, rho, m, vol, start, nbr, h, wdx, mu, need_grad_rho, need_grad_u, shift_kind,
                out, nbr_in, stop_in, n_active, chunks())


@njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def _pass_a_rows(x, y, u, v, rho, m, vol, start, nbr, h, wdx, mu, need_grad_rho, need_grad_u,
                 shift_kind, out, nbr_in, stop_in, i0, i1):
    """First pass, particles i0 <= i < i1: writes the fields of fields.PASS_A to ``out`` (particle, field) for the first
    ``n_active`` particles (the modelled ones; mirror ghosts follow them, Solver).

    It also sorts out the neighbours inside the support: those of i (|x_ij| < R_W, coincident
    ones included) go to nbr_in[start[i]:stop_in[i]], in list order (the skin's after them, up
    to start[i + 1], in reverse order). The later passes of the stage loop over that part only:
    they skip the skin's pairs (a quarter of the list) without a test per pair.

    The sorting loop (scalar: its stores depend on the pair) also copies what the pair loop reads
    of each support neighbour — x_ij, y_ij, u_j - u_i, v_j - v_i, rho_j, V_j, m_j, each computed
    as the pair loop would from the fields — into contiguous buffers of the chunk, so that the pair
    loop reads contiguous memory: LLVM compiles it to vector code (AVX2, four pairs at a time)
    on every CPU, where reading the neighbours' fields directly needs gather instructions, which
    LLVM's cost model for AMD Zen 3 (and Haswell) prices too high to vectorise at all
    (docs/performance.md). Its body is straight-line (:func:`kernel.pair_in_support`, selects
    instead of branches), without stores or a max reduction. The later passes recompute the pair
    geometry rather than read it from memory: in vector code the square root, the reciprocal and
    the kernel cost less than loading them."""
    rw2 = 4.0 * h * h
    sun = shift_kind == SHIFT_SUN
    michel = shift_kind == SHIFT_MICHEL
    shift_on = 1.0 if shift_kind != SHIFT_NONE else 0.0
    longest = 0
    for i in range(i0, i1):
        longest = max(longest, start[i + 1] - start[i])
    bx = np.empty(longest)  # the support neighbours' pair data, contiguous (the docstring)
    by = np.empty(longest)
    bdu = np.empty(longest)
    bdv = np.empty(longest)
    brho = np.empty(longest)
    bvol = np.empty(longest)
    bm = np.empty(longest)
    for i in range(i0, i1):
        xi = x[i]
        yi = y[i]
        ui = u[i]
        vi_ = v[i]
        # The support's neighbours first (list order), the skin's after them (reverse order),
        # without a branch: j goes to both ends of the free part of the segment and only the end
        # it belongs to advances (the other write lands in the free part, which later pairs
        # fill); its pair data go to the buffers at the support's next slot the same way.
        # Michel's U_i = max_j |(u_j - u_i).e_ij| over the support is taken here too, as
        # the largest (du.x_ij)^2 / r^2 compared by cross-multiplication (no division per pair):
        # a max reduction keeps a loop scalar, and this loop is scalar anyway (its stores).
        s0 = start[i]
        kin = s0
        kout = start[i + 1]
        num = 0.0
        den = 1.0
        for k in range(s0, start[i + 1]):
            j = nbr[k]
            xij = xi - x[j]
            yij = yi - y[j]
            du = u[j] - ui
            dv = v[j] - vi_
            r2 = xij * xij + yij * yij
            inside = r2 < rw2
            nbr_in[kin] = j
            nbr_in[kout - 1] = j
            b = kin - s0
            bx[b] = xij
            by[b] = yij
            bdu[b] = du
            bdv[b] = dv
            brho[b] = rho[j]
            bvol[b] = vol[j]
            bm[b] = m[j]
            kin += 1 if inside else 0
            kout -= 0 if inside else 1
            dux = du * xij + dv * yij
            s2 = dux * dux if inside else 0.0
            more = s2 * den > num * r2
            num = s2 if more else num
            den = r2 if more else den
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
        # the pair loop over the support: every term is computed for every scheme (a coincident
        # pair and mu = 0 give zeros) and the shifting law is a select, not a branch
        for b in range(kin - s0):
            r, ex, ey, wij, dwij = pair_in_support(bx[b], by[b], h)
            r_safe = r if r > 0.0 else 1.0
            volj = bvol[b]
            c11, c12, c22 = rn.pair_moment(r, dwij, ex, ey, volj)
            a11 += c11
            a12 += c12
            a22 += c22
            gw = dwij * volj
            sx += gw * ex
            sy += gw * ey
            du = bdu[b]
            dv = bdv[b]
            du_e = du * ex + dv * ey
            divc += continuity.centred(rhoi, du_e, dwij, volj)
            c = viscosity.force_factor(mu, du_e, r_safe, dwij, voli, volj)
            fvx += c * ex
            fvy += c * ey
            rhoj = brho[b]
            drho = rhoj - rhoi
            grx += drho * gw * ex
            gry += drho * gw * ey
            gux += du * gw * ex
            guy += du * gw * ey
            gvx += dv * gw * ex
            gvy += dv * gw * ey
            # Sun: anticlump dW m_j/(rho_i + rho_j); Michel: anticlump dW V_j
            f = shift_on * shifting.anticlump(wij, wdx) * dwij * (bm[b] / (rhoi + rhoj) if sun else volj)
            cx += f * ex
            cy += f * ey
        stop_in[i] = kin
        urel = math.sqrt(num / den) if michel else 0.0
        if not need_grad_rho:  # the scheme does not use them: recorded as 0, as they always were
            grx = 0.0
            gry = 0.0
        if not need_grad_u:
            gux = 0.0
            guy = 0.0
            gvx = 0.0
            gvy = 0.0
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


@njit(types.void(types.FunctionType(SIG_A), *SIG_A.args[:-2], i8, i8), cache=True, parallel=True)
def _pass_a_par(f, x, y, u, v, rho, m, vol, start, nbr, h, wdx, mu, need_grad_rho, need_grad_u, shift_kind, out, nbr_in,
                stop_in, n, n_chunks):
    """f = _pass_a_rows over 0 <= i < n in n_chunks chunks, called through a pointer."""
    for c in prange(n_chunks):
        f(x, y, u, v, rho, m, vol, start, nbr, h, wdx, mu, need_grad_rho, need_grad_u, shift_kind, out, nbr_in, stop_in,
          n * c // n_chunks, n * (c + 1) // n_chunks)


@njit(cache=True, inline="always", fastmath=FASTMATH, error_model="numpy")
def _pressure_pairs(i, x, y, u, v, rho, vol, start, stop, nbr, h, rho0, c0, riemann_flux, limiter, beta_kind,
                    delta_on, use_tic, a, count, n_free):
    """pass_b's pair loop: the sums (fpx, fpy) of the scheme's pressure force, (fcx, fcy) of the
    centred one, the density flux (Riemann's, or the delta-SPH diffusion sum where ``delta_on``),
    grad lambda's sum, and the near-surface count (``count`` = 1 adds the support's part to
    ``n_free``). pass_b calls it with ``riemann_flux`` a constant, so that after inlining each
    instance is a loop of one kind of flux only, straight-line so that it vectorises (pass_a's
    docstring): a coincident pair (r = 0, dW = 0) gives zeros without a test."""
    xi = x[i]
    yi = y[i]
    ui = u[i]
    vi_ = v[i]
    rhoi = rho[i]
    voli = vol[i]
    pi_ = c0 * c0 * (rhoi - rho0)
    lami = a[i, A_LAM]
    thri = a[i, A_THREAD]
    grxi = a[i, A_GRAD_RHO_X]
    gryi = a[i, A_GRAD_RHO_Y]
    gui_x = a[i, A_GRAD_U_X]
    gui_y = a[i, A_GRAD_U_Y]
    gvi_x = a[i, A_GRAD_V_X]
    gvi_y = a[i, A_GRAD_V_Y]
    fpx = 0.0
    fpy = 0.0
    fcx = 0.0
    fcy = 0.0
    drho = 0.0
    glx = 0.0
    gly = 0.0
    for k in range(start[i], stop[i]):
        j = nbr[k]
        lamj = a[j, A_LAM]
        n_free += count if lamj <= shifting.NEAR_SURFACE_LAMBDA else 0
        r, ex, ey, wij, dwij = pair_in_support(xi - x[j], yi - y[j], h)
        volj = vol[j]
        rhoj = rho[j]
        pj = c0 * c0 * (rhoj - rho0)
        cc = momentum.force_factor(pi_ + pj, dwij, voli, volj)
        fcx -= cc * ex
        fcy -= cc * ey
        if riemann_flux:
            # s = -e: from i to j; x_ji = r s
            sx = -ex
            sy = -ey
            gis = (grxi * sx + gryi * sy) * r
            gjs = (a[j, A_GRAD_RHO_X] * sx + a[j, A_GRAD_RHO_Y] * sy) * r
            rl, rr = riemann.reconstruct(rhoi, rhoj, gis, gjs, limiter)
            uis = ui * sx + vi_ * sy
            ujs = u[j] * sx + v[j] * sy
            gui = r * (sx * (gui_x * sx + gui_y * sy) + sy * (gvi_x * sx + gvi_y * sy))
            guj = r * (sx * (a[j, A_GRAD_U_X] * sx + a[j, A_GRAD_U_Y] * sy)
                       + sy * (a[j, A_GRAD_V_X] * sx + a[j, A_GRAD_V_Y] * sy))
            ul, ur = riemann.reconstruct(uis, ujs, gui, guj, limiter)
            rbar = 0.5 * (rhoi + rhoj)
            in_band = min(lami, lamj) < st.BAND_LAMBDA
            if beta_kind == riemann.BETA_C0_BAND_THREAD:  # a thread's pair: the limiter
                in_band = in_band & (thri + a[j, A_THREAD] == 0.0)  # "&", not "and": no branch in the vector loop
            ustar, pstar = riemann.solve(rl, rr, ul, ur, rho0, c0, rbar, beta_kind, in_band)
            c = momentum.force_factor(2.0 * pstar, dwij, voli, volj)
            drho += 2.0 * rhoi * (uis - ustar) * (-dwij) * volj
        else:
            c = momentum.force_factor(momentum.pair_pressure(pi_, pj, use_tic), dwij, voli, volj)
            gis = -(grxi * ex + gryi * ey)
            gjs = -(a[j, A_GRAD_RHO_X] * ex + a[j, A_GRAD_RHO_Y] * ey)
            psi_s = continuity.psi_dot_s(rhoj - rhoi, r if r > 0.0 else 1.0, gis, gjs)
            drho += continuity.delta_diffusion(psi_s, dwij, volj) if delta_on else 0.0
        fpx -= c * ex
        fpy -= c * ey
        g = (lamj - lami) * dwij * volj
        glx += g * ex
        gly += g * ey
    return fpx, fpy, fcx, fcy, drho, glx, gly, n_free


def pass_b(x, y, u, v, rho, m, vol, start, stop, nbr, h, dx, rho0, c0, delta, diff_kind, tic, limiter, beta_kind,
           shift_kind, shift_coef, surface_tension, a, n_active, out):
    """Second pass (:func:`_pass_b_rows` over the first ``n_active`` particles, as pass_a)."""
    _pass_b_par(_pass_b_rows, x, y, u, v, rho, m, vol, start, stop, nbr, h, dx, rho0, c0, delta, diff_kind, tic,
                limiter, beta_kind, shift_kind, shift_coef, surface_tension, a, out, n_active, chunks())


@njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def _pass_b_rows(x, y, u, v, rho, m, vol, start, stop, nbr, h, dx, rho0, c0, delta, diff_kind, tic, limiter,
                 beta_kind, shift_kind, shift_coef, surface_tension, a, out, i0, i1):
    """Second pass, particles i0 <= i < i1: pressure, diffusion / Riemann fluxes, P_N, shifting, grad lambda; writes the
    fields of fields.PASS_B to ``out``.

    shift_coef: Sun: CFL Ma (2h)^2; Michel: beta = (R_W/dx)^3. The shift is a displacement for
    Sun, a velocity for Michel; grad lambda only with surface tension. The neighbours of i are
    nbr[start[i]:stop[i]] (those inside the support), and nbr[stop[i]:start[i + 1]] the skin's
    (pass_a); like pass_a's, its pair loops compile to vector code.
    """
    rw = 2.0 * h
    for i in range(i0, i1):
        ui = u[i]
        vi_ = v[i]
        rhoi = rho[i]
        pi_ = c0 * c0 * (rhoi - rho0)
        lami = a[i, A_LAM]
        # "near the free surface": i or a neighbour in the list with the skin has lambda <=
        # NEAR_SURFACE_LAMBDA (counted, not tested with an early exit: a counter adds without
        # a data-dependent branch). The skin's part here, the support's in the pair loop.
        n_free = 1 if lami <= shifting.NEAR_SURFACE_LAMBDA else 0
        for k in range(stop[i] if not tic else start[i], start[i + 1]):  # TIC needs it before the pair loop
            n_free += 1 if a[nbr[k], A_LAM] <= shifting.NEAR_SURFACE_LAMBDA else 0
        use_tic = tic and pi_ < 0.0 and n_free == 0
        # One pair loop per kind of flux, chosen per particle (the branch stays outside the loop);
        # van Leer, the default limiter, gets instances of its own with the limiter and the Riemann
        # beta constants (the limiter's beta, c0, c0 on the band, c0 on the band but its threads),
        # so that the vector loop carries no code of the other limiters; every other combination
        # takes the general instance.
        count = 0 if tic else 1  # TIC counted the whole list above
        if diff_kind == DIFF_RIEMANN:
            if limiter == 0 and beta_kind == riemann.BETA_ZHA:
                fpx, fpy, fcx, fcy, drho, glx, gly, n_free = _pressure_pairs(
                    i, x, y, u, v, rho, vol, start, stop, nbr, h, rho0, c0, True, 0, riemann.BETA_ZHA, False, False,
                    a, count, n_free)
            elif limiter == 0 and beta_kind == riemann.BETA_C0:
                fpx, fpy, fcx, fcy, drho, glx, gly, n_free = _pressure_pairs(
                    i, x, y, u, v, rho, vol, start, stop, nbr, h, rho0, c0, True, 0, riemann.BETA_C0, False, False,
                    a, count, n_free)
            elif limiter == 0 and beta_kind == riemann.BETA_C0_BAND:
                fpx, fpy, fcx, fcy, drho, glx, gly, n_free = _pressure_pairs(
                    i, x, y, u, v, rho, vol, start, stop, nbr, h, rho0, c0, True, 0, riemann.BETA_C0_BAND, False,
                    False, a, count, n_free)
            elif limiter == 0 and beta_kind == riemann.BETA_C0_BAND_THREAD:
                fpx, fpy, fcx, fcy, drho, glx, gly, n_free = _pressure_pairs(
                    i, x, y, u, v, rho, vol, start, stop, nbr, h, rho0, c0, True, 0, riemann.BETA_C0_BAND_THREAD,
                    False, False, a, count, n_free)
            else:
                fpx, fpy, fcx, fcy, drho, glx, gly, n_free = _pressure_pairs(
                    i, x, y, u, v, rho, vol, start, stop, nbr, h, rho0, c0, True, limiter, beta_kind, False, False,
                    a, count, n_free)
        else:
            fpx, fpy, fcx, fcy, drho, glx, gly, n_free = _pressure_pairs(
                i, x, y, u, v, rho, vol, start, stop, nbr, h, rho0, c0, False, limiter, beta_kind,
                diff_kind == DIFF_DELTA, use_tic, a, count, n_free)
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


@njit(types.void(types.FunctionType(SIG_B), *SIG_B.args[:-2], i8, i8), cache=True, parallel=True)
def _pass_b_par(f, x, y, u, v, rho, m, vol, start, stop, nbr, h, dx, rho0, c0, delta, diff_kind, tic, limiter,
                beta_kind, shift_kind, shift_coef, surface_tension, a, out, n, n_chunks):
    """f = _pass_b_rows over 0 <= i < n in n_chunks chunks, called through a pointer."""
    for c in prange(n_chunks):
        f(x, y, u, v, rho, m, vol, start, stop, nbr, h, dx, rho0, c0, delta, diff_kind, tic, limiter, beta_kind,
          shift_kind, shift_coef, surface_tension, a, out, n * c // n_chunks, n * (c + 1) // n_chunks)


@njit(cache=True, parallel=True)
def pass_ale(x, y, u, v, rho, m, vol, start, stop, nbr, h, dux, duy, rho0, c0, n_active, acc_x, acc_y, drho, power):
    """The quasi-Lagrangian (ALE) terms of the shifting velocity (dux, duy) for the first
    n_active particles (shifting.ale_pair): acc_x, acc_y and drho the additions to du/dt and
    drho/dt, power their power on E_K + E_C, m_i u_i.acc_i + m_i p_i/rho_i^2 drho_i (part of P_N).
    The neighbours are those of pass_b (the support); a coincident pair gives zeros."""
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
            j = nbr[k]
            r, ex, ey, wij, dwij = pair_in_support(x[i] - x[j], y[i] - y[j], h)
            gx = dwij * ex
            gy = dwij * ey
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
def thread_flags(x, y, a, start, stop, nbr, rel2, rel2_max, n_active):
    """riemann_beta c0-band-thread: a[i, A_THREAD] = 1 on a face particle (lambda <=
    surface_tension.THREAD_LAMBDA, the outer two rows of a surface) with a face neighbour j whose
    geometric normal (pass_a's -L S/|L S|) faces away, n_i.n_j < surface_tension.THREAD_COS, and
    which lies behind i's face as i lies behind j's, n_i.(x_j - x_i) < 0 < n_j.(x_j - x_i): the
    two faces of one thread (or of a neck thinner than the support) back to back, with fluid
    between them. Both must be face particles: the inner band rows (lambda up to
    surface_tension.BAND_LAMBDA) have a normal of no strength whose direction is noise, and one
    pointing inward under a resolved surface's face made a false thread (measured on the N = 60
    coalescence's merged drop: its flags' partners had lambda 0.81-0.95). Two faces across a
    gap (drops about to meet) look at each other, n_i.(x_j - x_i) > 0, and are not a thread. Nor
    is a particle whose squared speed relative to its piece of fluid, rel2[i]
    (piece_relative_speed2), exceeds rel2_max (riemann.THREAD_MACH c0, squared): the sheet a
    contact's cusp ejects. 0 elsewhere. From pass_a's fields of this stage, so no state is lagged;
    a prange loop over particles, each writing its own row."""
    for i in prange(n_active):
        f = 0.0
        if a[i, A_LAM] <= st.THREAD_LAMBDA and rel2[i] <= rel2_max:
            nxi = a[i, A_N_GEO_X]
            nyi = a[i, A_N_GEO_Y]
            for k in range(start[i], stop[i]):
                j = nbr[k]
                nxj = a[j, A_N_GEO_X]
                nyj = a[j, A_N_GEO_Y]
                if a[j, A_LAM] <= st.THREAD_LAMBDA and nxi * nxj + nyi * nyj < st.THREAD_COS:
                    dxj = x[j] - x[i]
                    dyj = y[j] - y[i]
                    if nxi * dxj + nyi * dyj < 0.0 < nxj * dxj + nyj * dyj:
                        f = 1.0
        a[i, A_THREAD] = f


def piece_relative_speed2(u, v, m, label, n_pieces, keep):
    """|u_i - U_c|^2 of each particle, U_c the mass-weighted mean velocity of its connected piece
    c (neighbours.clusters' label) over the particles given. ``keep`` (piece, 2): 0 for a
    component that the piece's mirror images cancel (a piece joined to its image across x = 0
    has no mean x velocity as a whole), as for "zero-net-force". np.bincount sums in particle
    order: independent of the thread count."""
    mass = np.bincount(label, weights=m, minlength=n_pieces)
    mass = np.where(mass > 0.0, mass, 1.0)
    uc = np.bincount(label, weights=m * u, minlength=n_pieces) / mass * keep[:, 0]
    vc = np.bincount(label, weights=m * v, minlength=n_pieces) / mass * keep[:, 1]
    return (u - uc[label]) ** 2 + (v - vc[label]) ** 2


@njit(cache=True, parallel=True)
def normals(b, a, rw, corr, n_active, out):
    """The surface-tension normals (fields.NORMALS) of the first n_active particles: st.particle_normal."""
    for i in prange(n_active):
        out[i, N_N_X], out[i, N_N_Y], out[i, N_HAS_NORMAL] = st.particle_normal(i, a, b, rw, corr)


@njit(cache=True, parallel=True)
def pass_c(x, y, u, v, rho, m, vol, start, stop, nbr, h, dx, sigma, rho0, c0, corr, strand_piece, a, nrm, n_active, out):
    """Third pass (surface tension): the surface force of the first n_active particles,
    st.csf_particle, written to ``out`` (fields.PASS_C). ``strand_piece`` flags the particles of
    pieces large enough for "strand-tension" (st.strand_pieces); the neighbours are those of
    pass_b."""
    for i in prange(n_active):
        st.csf_particle(i, x, y, u, v, rho, m, vol, start, stop, nbr, h, dx, sigma, rho0, c0, corr, strand_piece, a, nrm, out)


@njit(cache=True, parallel=True)
def spread_weights(x, y, vol, start, stop, nbr, h, n_active, out):
    """"spread-force", first half: D_i (st.spread_weight) of the first n_active particles that
    carry a CSF force (fields.PASS_C f_csf), written to ``out``; 0 for the others."""
    for i in prange(n_active):
        if out[i, C_F_CSF_X] != 0.0 or out[i, C_F_CSF_Y] != 0.0:
            out[i, C_SPREAD_WEIGHT] = st.spread_weight(i, x, y, vol, start, stop, nbr, h)


@njit(cache=True, parallel=True)
def spread(x, y, u, v, m, vol, start, stop, nbr, h, n_active, out):
    """"spread-force", second half: each of the first n_active particles takes its share of its
    neighbours' CSF forces (st.spread_force); the ghost rows of ``out`` must hold their sources'
    f_csf and D, mirrored."""
    for i in prange(n_active):
        st.spread_force(i, x, y, u, v, m, vol, start, stop, nbr, h, out)
