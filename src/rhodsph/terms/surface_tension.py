"""The surface-tension model, all of it: continuum surface force (CSF) [paper Eq. 4; physics.md §4]
with the C-CSF corrections of Vergnaud et al. 2022 and this project's own.

grad lambda_i = L_i sum_j (lambda_j - lambda_i) grad_i W_ij V_j,  n_i = -grad lambda_i/|grad lambda_i|
kappa_i = sum_j (n_i - n_j).(L_i grad_i W_ij) V_j   (~ -div n: -1/R on a circle)
delta_F,i = 2 |sum_j grad_i W_ij V_j|,   F_i = V_i sigma kappa_i n_i delta_F,i.

Where each piece is:
  which particles get a normal        valid_normal, particle_normal (rhs.normals loops over it)
  the curvature pair term, its subset curvature_pair, thread_normals, csf_particle
  clip, offset                        csf_particle (THREAD_KAPPA_MAX), surface_curvature
  the strand pull                     strand_tip, strand_body, strand_pull, csf_particle
  piece gating                        needs_pieces, strand_pieces (Solver._neighbours)
  net-force removal                   remove_net_force
  the balanced tangential force       balance_tangential, csf_particle
  the spread of the force             spread_weight, spread_force (rhs.spread_weights, rhs.spread)
grad lambda itself is summed in rhs.pass_b, which already loops over the pairs with their kernel.

The corrections, each a named switch (`csf_corrections`). From the literature, as reconstructed
in physics.md (Vergnaud et al. 2022; their text was not reachable):
  "band"       normals (and curvature, force) only in the surface band:
               lambda_i < BAND_LAMBDA and |grad lambda_i| R_W > BAND_GRAD (physics.md writes "or";
               with "or" the middle of a thread, where grad lambda ~ 0 by symmetry but
               lambda < 0.95, gets normalised-noise normals and the thread crumbles: seen on the
               break-up scene);
  "renormalise" kappa summed over neighbours with a valid normal only, renormalised on that
               subset: kappa = -tr(L_valid G), G = sum_valid (n_j - n_i) (x) grad W V,
               L_valid = [sum_valid (x_j - x_i) (x) grad W V]^-1 (the full matrix: the trace form
               d sum(...)/sum (x_j - x_i).grad W V of physics.md over-weights the normal direction
               on a one-sided subset and gave kappa 17-22 % too large on ring discs);
  "thin-thread" where both faces of a thread sit in one support (a valid neighbour with
               n_i.n_j < THREAD_COS), use the geometric normal -L_i sum grad W V, and clip
               |kappa| <= THREAD_KAPPA_MAX/dx; a surface particle (lambda <= THREAD_LAMBDA) with
               no lambda gradient (the middle of a thread 2-3 particles thick, where lambda is
               symmetric) takes the geometric normal too;
  "isolated"   no force on isolated particles or tiny clusters (lambda_i < ISOLATED_LAMBDA).
This project's own [derived]:
  "surface-offset" the free surface lies dx/2 outside the outermost particles (the same offset
               the level set uses, physics.md §7), so the force uses the curvature of the surface,
               not of the particle's own level line: kappa_s = kappa/(1 - kappa dx/2) (for a circle
               -1/r -> -1/(r + dx/2)); the denominator is kept >= OFFSET_MIN_DENOMINATOR on concave
               parts. On ring discs it takes the median outer-ring error from 8.0/3.8/1.8 % to
               5.2/2.5/1.2 % at R/dx = 20/40/80 (tests/test_surface_tension.py);
  "same-face"  the curvature sum of i skips neighbours whose normal faces away from n_i
               (n_i.n_j < 0): they lie on the other face of a thread or neck. Without it, once a
               neck is ~1.5 R_W thick the second-row particles of each face see the opposite
               face's normals, (n_i - n_j) ~ 2 n_i gives kappa at the clip (-1/(2 dx)), the two
               faces are pushed together and the neck collapses at ~6 dx whatever N is (measured
               on the break-up scene, N = 24-40);
  "zero-net-force" sigma oint kappa n ds = 0 on a closed surface: the net surface force on each
               connected piece of fluid is removed, spread over its forced particles in proportion
               to V_i delta_F,i (remove_net_force; the pieces from neighbours.clusters). Without it
               the isolated bulbs of the break-up scene felt ~0.35 sigma of net force from clipped
               curvatures at their stubs and were pushed apart;
  "surface-depth" (opt-in: surface_tension.OPT_IN, not in options.DEFAULT_CSF) the band is
               several rows deep, and "surface-offset" moves every row's curvature out by dx/2,
               which is right for the outer row only: a row at depth d keeps the curvature of its
               own level line, 1/(R - d + dx/2) on a circle. With this switch each particle on a
               convex part (kappa < 0) is moved out by its own depth, read from its lambda through
               the kernel's flat-surface profile (depth_profile, depth_from_lambda), at least
               dx/2; concave parts keep dx/2 (with the depth there too the coalescence's W_sigma
               reached 2.3 dE at N = 20). Drop at rest (We = 1, Re = 20, quarter): interior
               pressure 1.0089 / 1.0226 / 1.0192 sigma/R at N = 20 / 30 / 40 against the
               default's 1.0597 / 1.0444 / 1.0326 (docs/physics.md §9);
  "balanced"   (opt-in) the tangential part of the balanced-force CSF (Francois et al. 2006, a
               literature principle applied here by this project): the pair form of the pressure
               leaves -2 p V S on a surface particle for uniform p, and Eq. 4 balances only its part
               along n, so the surface rows are pushed along the surface by a lattice term that the
               continuum does not have. The switch adds 2 min(sigma |kappa|, p) V S_t (S_t the part
               of S along the surface, normal to n), booked in P_corr (balance_tangential). With riemann_beta c0 it holds
               the drop at rest (W_sigma 1e-4 dE at t = 6 to N = 60); under the limiter it does not,
               and the coalescence's drift stays (docs/reproduction.md, "balanced: a variant study");
  "spread-force" (opt-in) the CSF force of Eq. 4 on each particle j is spread over its support:
               particle i receives V_i W_ij F_j / D_j, D_j = W(0) V_j + sum_k W_jk V_k (j itself
               included), so every piece keeps its total force (a piece's particles have no
               neighbour in another piece) and the power is sum_j F_j . ubar_j, ubar_j the
               Shepard mean of u over j's support: the force no longer works on the kernel-scale
               part of the velocity, which moves no resolved surface and which most of the
               coalescence's excess CSF work goes into (benchmarks/csf_scale_split.py). The
               kernel-smoothed surface delta of level-set and VOF CSF, applied to the particle
               force (this project's). Its work stays W_sigma, the work of the CSF force, moved
               (spread_weight, spread_force; docs/physics.md, "What we changed"). It raises a
               drop at rest's Laplace pressure by 12-16 % (the rows below the outer one get pull
               that Eq. 4 gave the outer row, where the pressure's lattice term needs it);
  "strand-tension" a single file of particles (a jet or thread below the kernel scale) has
               lambda ~ 0 and no normal, so CSF gives it no force and its tip flies off: the
               spray of the coalescence. A strand tip (strand_tip) with a body of non-tip
               neighbours behind it (strand_body) is pulled along S/|S| (S = sum grad W V points
               at its neighbours) by the line tension of a thread's two faces, 2 sigma (the
               Taylor-Culick pull), capped and eased off as it closes on its body (strand_pull);
               with "zero-net-force" the reaction goes to the rest of its piece. Pieces below
               STRAND_PIECE_SUPPORTS kernel supports get no pull (strand_pieces).
               Coalescence at N = 15: 28 spray particles -> 0; at N = 40: 55 fragments -> 4.

Every constant below is written into the run dataset (rhodsph.constants), so a dataset says
exactly which model made it.
"""
import math

import numpy as np
from numba import njit

from .. import eos
from .. import renormalisation as rn
from ..fields import (A_L11, A_L12, A_L22, A_LAM, A_N_GEO_X, A_N_GEO_Y, A_SX, A_SY, B_GRAD_LAM_X,
                      B_GRAD_LAM_Y, C_ACC_SIGMA_X, C_ACC_SIGMA_Y, C_DELTA_F, C_F_CSF_X, C_F_CSF_Y, C_FORCED,
                      C_KAPPA, C_P_CORR, C_P_SIGMA, C_SPREAD_WEIGHT, N_HAS_NORMAL, N_N_X, N_N_Y)
from ..kernel import dw, pair, w, w_dw

CORRECTIONS = ("band", "renormalise", "thin-thread", "isolated", "surface-offset", "same-face", "zero-net-force", "strand-tension",
               "surface-depth", "balanced", "spread-force")
BIT = {name: 1 << k for k, name in enumerate(CORRECTIONS)}
(BAND, RENORMALISE, THIN_THREAD, ISOLATED, SURFACE_OFFSET, SAME_FACE, ZERO_NET_FORCE, STRAND_TENSION, SURFACE_DEPTH, BALANCED,
 SPREAD_FORCE) = (BIT[c] for c in CORRECTIONS)  # ints for numba
# the corrections a run gets only when asked for (options.DEFAULT_CSF is the rest): measured, not
# (yet) earning a place in the default set (docs/physics.md, "What we changed")
OPT_IN = ("surface-depth", "balanced", "spread-force")

# "band": the surface band where particles carry a normal
BAND_LAMBDA = 0.95  # lambda below which a particle can be in the band (1 in the bulk)
BAND_GRAD = 0.1  # |grad lambda| R_W above which it is (normalised noise below it in the bulk)
# "thin-thread"
THREAD_COS = -0.5  # a neighbour with n_i.n_j below this: the other face is in i's support
# lambda at or below which a particle is on a face: the outer two rows of a resolved surface (0.50 / 0.69
# on a disc at N = 20-40, the third 0.94), whose geometric normal is the face's. A particle there
# with no lambda gradient takes the geometric normal; riemann_beta c0-band-thread's thread test
# (rhs.thread_flags) pairs two such particles only (an inner-band row's normal is noise)
THREAD_LAMBDA = 0.75
THREAD_KAPPA_MAX = 0.5  # |kappa| clip, in 1/dx: a thread 2 dx thick has kappa 1/dx on each face, half at the clip
# "isolated"
ISOLATED_LAMBDA = 0.2  # lambda below which a particle (isolated, or in a tiny cluster) gets no CSF
# "surface-offset"
OFFSET_MIN_DENOMINATOR = 0.5  # 1 - kappa dx/2 kept at least this on concave parts (kappa dx <= 1)
# "surface-depth": no constant of its own; its table is the kernel's (depth_profile)
# "strand-tension"
STRAND_LAMBDA = 0.2  # lambda below which a particle can be a strand tip (a single file: lambda ~ 0)
STRAND_TIP = 0.25  # |sum grad W V| R_W above which it is (its neighbours on one side)
STRAND_RAMP_LAMBDA = 0.05  # lambda ramp of the tip weight: full at STRAND_LAMBDA - 0.05, none at STRAND_LAMBDA
STRAND_RAMP_TIP = 0.1  # |S| R_W ramp of the tip weight: none at STRAND_TIP, full 0.1 above
STRAND_SPEED = 0.2  # closing speed of a strand tip on its neighbours, in c0, where the pull stops
STRAND_STIFF = 0.5  # relaxation of that closing speed per acoustic time h/c0, at most
STRAND_PIECE_SUPPORTS = 1.0  # smallest piece that gets a pull, in kernel supports pi (R_W/dx)^2 particles

MODEL_CONSTANTS = ("BAND_LAMBDA", "BAND_GRAD", "THREAD_COS", "THREAD_LAMBDA", "THREAD_KAPPA_MAX",
                   "ISOLATED_LAMBDA", "OFFSET_MIN_DENOMINATOR", "STRAND_LAMBDA", "STRAND_TIP",
                   "STRAND_RAMP_LAMBDA", "STRAND_RAMP_TIP", "STRAND_SPEED", "STRAND_STIFF",
                   "STRAND_PIECE_SUPPORTS")


def mask(corrections):
    """Bit mask of a collection of correction names (validated by the caller)."""
    m = 0
    for name in corrections:
        m |= BIT[name]
    return m


@njit(cache=True, inline="always")
def has(mask_, bit):
    return (mask_ & bit) != 0


# --- which particles get a normal --------------------------------------------------------------
@njit(cache=True, inline="always")
def valid_normal(lam_i, grad_norm, rw, corr):
    """Does particle i carry a normal? Everywhere it can without the band correction."""
    if grad_norm == 0.0:
        return False
    if corr & BAND:
        return lam_i < BAND_LAMBDA and grad_norm * rw > BAND_GRAD
    return True


@njit(cache=True, inline="always")
def particle_normal(i, a, b, rw, corr):
    """(n_x, n_y, has_normal) of particle i: n = -grad lambda/|grad lambda| where valid (else 0).

    With "thin-thread", a surface particle (lambda <= THREAD_LAMBDA) whose lambda gradient
    vanishes sits where both faces are in one support (a thread two or three particles thick:
    lambda is symmetric across it); it takes the geometric normal -L S/|L S| instead.
    """
    gx = b[i, B_GRAD_LAM_X]
    gy = b[i, B_GRAD_LAM_Y]
    g = math.sqrt(gx * gx + gy * gy)
    if valid_normal(a[i, A_LAM], g, rw, corr):
        return -gx / g, -gy / g, 1.0
    if has(corr, THIN_THREAD) and a[i, A_LAM] <= THREAD_LAMBDA:
        sn = math.sqrt(a[i, A_SX] * a[i, A_SX] + a[i, A_SY] * a[i, A_SY])
        if sn * rw > BAND_GRAD:
            return a[i, A_N_GEO_X], a[i, A_N_GEO_Y], 1.0
    return 0.0, 0.0, 0.0


# --- the curvature ---------------------------------------------------------------------------
@njit(cache=True, inline="always")
def thread_normals(i, x, y, start, stop, nbr, rw, nrm):
    """"thin-thread": does a neighbour within R_W face the other way (n_i.n_j < THREAD_COS)?
    Then both faces of a thread are in i's support and i and its neighbours use their geometric
    normals in the curvature sum."""
    nxi = nrm[i, N_N_X]
    nyi = nrm[i, N_N_Y]
    for k in range(start[i], stop[i]):
        j = nbr[k]
        if nrm[j, N_HAS_NORMAL] != 0.0 and nxi * nrm[j, N_N_X] + nyi * nrm[j, N_N_Y] < THREAD_COS:
            ddx = x[i] - x[j]
            ddy = y[i] - y[j]
            if ddx * ddx + ddy * ddy < rw * rw:
                return True
    return False


@njit(cache=True, inline="always")
def surface_curvature(kappa, depth):
    """Curvature of the surface a distance ``depth`` outside the particle, from the curvature of
    the particle's own level line (parallel curves: 1/r -> 1/(r + depth) on a circle);
    "surface-offset" uses depth = dx/2, "surface-depth" the particle's own depth."""
    return kappa / max(1.0 - kappa * depth, OFFSET_MIN_DENOMINATOR)


def depth_profile(n=81):
    """(d/h, lambda): lambda (the smallest eigenvalue of the moment matrix) of a particle a depth d
    below a flat free surface, for the continuum with this kernel, d/h from 0 to 2 (the support).
    lambda(d) = -int_{eta < d} eta^2 W'(r)/r dA (the normal-normal moment; the tangential one is
    larger): 0.5 at d = 0, 1 at d = 2h. On the ring lattice at N = 20 the measured lambda of the
    rows at depths 0.5 / 1.5 / 2.5 dx (h = 2 dx) is 0.498 / 0.692 / 0.939, this profile gives
    0.513 / 0.703 / 0.935."""
    from ..kernel import dw_np

    m = 1601
    g = np.linspace(-2.0, 2.0, m)  # in units of h (h = 1): the profile is the same for every h
    c = g[1] - g[0]
    xi, eta = np.meshgrid(g, g, indexing="ij")
    r = np.hypot(xi, eta)
    f = np.where(r > 0.0, -dw_np(np.where(r > 0.0, r, 1.0), 1.0) / np.where(r > 0.0, r, 1.0), 0.0)
    row = (f * eta * eta).sum(axis=0) * c * c  # the moment of each row eta = const
    cum = np.cumsum(row)
    d = np.linspace(0.0, 2.0, n)
    lam = np.interp(d, g + 0.5 * c, cum)  # rows up to eta < d
    return d, lam / lam[-1]


DEPTH_D, DEPTH_LAMBDA = depth_profile()


@njit(cache=True, inline="always")
def depth_from_lambda(lam, h, dx):
    """"surface-depth": the particle's depth below the free surface, from its lambda through the
    flat-surface profile (depth_profile), at least dx/2 (the outer row's)."""
    d = np.interp(lam, DEPTH_LAMBDA, DEPTH_D) * h
    return max(d, 0.5 * dx)


@njit(cache=True, inline="always")
def curvature_pair(nxi, nyi, nxj, nyj, ex, ey, gw, same_face):
    """The pair term of G_cb = sum_j (n_j - n_i)_c (grad_i W_ij V_j)_b, with gw = W'(r) V_j:
    whether j counts ("same-face" drops a neighbour whose normal faces away from n_i: it lies on
    the other face of a thread or neck) and (G11, G12, G21, G22) of neighbour j, computed either
    way (the caller weighs them by the first, without a branch)."""
    counts = not (same_face & (nxi * nxj + nyi * nyj < 0.0))
    dnx = nxj - nxi
    dny = nyj - nyi
    return counts, dnx * gw * ex, dnx * gw * ey, dny * gw * ex, dny * gw * ey


@njit(cache=True, inline="always")
def curvature(i, x, y, vol, start, stop, nbr, h, dx, corr, a, nrm, use_geo, nxi, nyi):
    """kappa_i = -tr(L G) (~ -div n), with the corrections that change how it is summed:
    the valid subset and its own renormalisation ("renormalise"), the same-face cut, the
    geometric normals of a thin thread, the surface offset and the clip."""
    renorm = has(corr, RENORMALISE)
    same_face = has(corr, SAME_FACE)
    g11 = 0.0
    g12 = 0.0
    g21 = 0.0
    g22 = 0.0
    b11 = 0.0
    b12 = 0.0
    b22 = 0.0
    # Every neighbour of the support is computed and weighed by wgt, 1 where it counts and 0
    # where it does not (coincident, no normal under "renormalise", the other face under
    # "same-face"): the tests are unpredictable from pair to pair, and a branch on them cost more
    # than the arithmetic. Adding 0 * (a finite term) leaves each sum exactly as skipping it did.
    # The pair geometry is kernel.pair's (two divisions for e), with r = 1 for a coincident pair
    # so that it stays finite.
    xi = x[i]
    yi = y[i]
    for k in range(start[i], stop[i]):
        j = nbr[k]
        xij = xi - x[j]
        yij = yi - y[j]
        r2 = xij * xij + yij * yij
        live = r2 != 0.0
        r = math.sqrt(r2) if live else 1.0
        ex = xij / r
        ey = yij / r
        dwij = dw(r, h)
        volj = vol[j]
        gw = dwij * volj
        if use_geo:
            nxj = a[j, A_N_GEO_X]
            nyj = a[j, A_N_GEO_Y]
        else:
            nxj = nrm[j, N_N_X]
            nyj = nrm[j, N_N_Y]
        counts, c11, c12, c21, c22 = curvature_pair(nxi, nyi, nxj, nyj, ex, ey, gw, same_face)
        counts = counts & live & ((not renorm) | (nrm[j, N_HAS_NORMAL] != 0.0))
        wgt = 1.0 if counts else 0.0
        g11 += wgt * c11
        g12 += wgt * c12
        g21 += wgt * c21
        g22 += wgt * c22
        if renorm:
            m11, m12, m22 = rn.pair_moment(r, dwij, ex, ey, volj)
            b11 += wgt * m11
            b12 += wgt * m12
            b22 += wgt * m22
    l11 = a[i, A_L11]
    l12 = a[i, A_L12]
    l22 = a[i, A_L22]
    if renorm:
        # renormalise on the valid subset; fall back to the full L_i where it is near-singular
        lv = rn.min_eig(b11, b12, b22)
        if lv >= rn.LAMBDA_GUARD:
            l11, l12, l22 = rn.invert(b11, b12, b22, lv)
    kap = -(l11 * g11 + l12 * g12 + l12 * g21 + l22 * g22)
    if has(corr, SURFACE_OFFSET):
        depth = 0.5 * dx
        # "surface-depth" on convex parts only (kappa < 0, where 1/(1 - kappa d) <= 1 cannot
        # amplify): at a concave neck the rows below are not parallel to the surface at the kernel
        # scale, and with the depth there too the coalescence's W_sigma rose to 2.3 dE (N = 20)
        if has(corr, SURFACE_DEPTH) and kap < 0.0 and not use_geo:
            depth = depth_from_lambda(a[i, A_LAM], h, dx)
        kap = surface_curvature(kap, depth)
    if has(corr, THIN_THREAD):
        kmax = THREAD_KAPPA_MAX / dx
        kap = min(max(kap, -kmax), kmax)
    return kap


# --- the strand pull -------------------------------------------------------------------------
@njit(cache=True, inline="always")
def strand_tip(lam, sx, sy, rw):
    """How much of a strand tip a particle is, in [0, 1]: 1 where lambda <= STRAND_LAMBDA - 0.05
    and |S| R_W >= STRAND_TIP + 0.1, 0 where lambda >= STRAND_LAMBDA or |S| R_W <= STRAND_TIP,
    linear between. The ramps keep the pull continuous as particles join or leave a strand: an
    on/off flag made the force jump inside RK steps and cost the break-up scene ~1e-3 E_K(0) of
    energy closure."""
    s_lam = min(1.0, max(0.0, (STRAND_LAMBDA - lam) / STRAND_RAMP_LAMBDA))
    s_tip = min(1.0, max(0.0, (math.sqrt(sx * sx + sy * sy) * rw - STRAND_TIP) / STRAND_RAMP_TIP))
    return s_lam * s_tip


@njit(cache=True, inline="always")
def strand_body(i, x, y, u, v, a, start, stop, nbr, h):
    """The body behind strand tip i: its weight in [0, 1] and mean velocity. Neighbours count by
    W_ij times how little of a tip they are (1 - strand_tip), the weight is that sum over W(h)
    (one non-tip neighbour at R_W/2), capped at 1, so it too changes continuously. A cluster of
    two or three particles is all tips (weight 0): pulling them together would only compress a
    sub-kernel droplet (to p ~ 8 sigma/dx, past the density guard at We ~ 1)."""
    rw = 2.0 * h
    ws = 0.0
    ub = 0.0
    vb = 0.0
    for k in range(start[i], stop[i]):
        j = nbr[k]
        r, _, _, wij, _ = pair(x[i] - x[j], y[i] - y[j], h, True, False)
        if r == 0.0:
            continue
        wij *= 1.0 - strand_tip(a[j, A_LAM], a[j, A_SX], a[j, A_SY], rw)
        ws += wij
        ub += wij * u[j]
        vb += wij * v[j]
    if ws > 0.0:
        ub /= ws
        vb /= ws
    wref, _ = w_dw(h, h)
    return min(1.0, ws / wref), ub, vb


@njit(cache=True, inline="always")
def strand_pull(sigma, m, h, c0, closing):
    """Magnitude of the pull on a strand tip of mass m closing on its neighbours at ``closing``.

    The line tension 2 sigma on one particle of mass rho0 dx^2 would accelerate it at
    2 sigma/(rho0 dx^2) up to the Taylor-Culick speed of a sheet dx thick, sqrt(2 sigma/(rho0 dx))
    (~12 U_ref at N = 40, We = 2 - sqrt 2): Ma ~ 0.6 at c0 = 20, and the density guard trips when
    the tip hits its neighbours (measured). So the closing speed is capped at STRAND_SPEED c0
    (Ma 0.2: physics.md's c0 >= 10 max speed with a factor 2 of slack): the pull falls
    linearly from its full value at rest to 0 at the cap. The full value is the smaller of 2 sigma
    and m a_max, a_max = STRAND_STIFF STRAND_SPEED c0^2/h: the easing is a relaxation of the
    closing speed at the rate a_max/(STRAND_SPEED c0), and a_max keeps it below STRAND_STIFF per
    acoustic time h/c0 (>= dt), so RK4 integrates it accurately and E_tot still closes (uncapped,
    at rate x dt ~ 2, E_tot drifted 5 % of dE on the coalescence at N = 40)."""
    wmax = STRAND_SPEED * c0
    full = min(2.0 * sigma, m * STRAND_STIFF * wmax * c0 / h)
    return full * min(1.0, max(0.0, 1.0 - closing / wmax))


# --- piece gating ----------------------------------------------------------------------------
def needs_pieces(corr):
    """Do these corrections need the connected pieces of fluid (neighbours.clusters)?"""
    return bool(corr & (ZERO_NET_FORCE | STRAND_TENSION))


def strand_pieces(label, n_pieces, rw, dx, images=None):
    """1 for the particles of pieces large enough for "strand-tension": at least
    STRAND_PIECE_SUPPORTS kernel supports, pi (R_W/dx)^2 particles. A sub-kernel droplet is all
    tips, and pulling them at each other only rattles it (measured: 10-20 particles, E_tot
    drifting ~2e-3 E_K(0) over t = 10-20 at N = 20). ``images``: per piece, how many mirror
    copies of it make up the whole piece (symmetric runs; 1 by default)."""
    size = np.bincount(label, minlength=n_pieces)
    if images is not None:
        size = size * images
    return (size[label] >= STRAND_PIECE_SUPPORTS * math.pi * (rw / dx) ** 2).astype(np.uint8)


@njit(cache=True, inline="always")
def balance_tangential(sx, sy, nx, ny, kap, p, sigma, vol):
    """"balanced": the tangential force 2 q V_i S_t,i (S_t the part of S_i = sum_j grad W_ij V_j
    along the surface, normal to n_i) with q = min(sigma |kappa_i|, p_i) on a convex part (kappa < 0, p > 0), none
    elsewhere. The pair form of the pressure gradient leaves -2 p V_i S_i on a surface particle
    for a uniform p (zero in the continuum, not on a particle lattice); Eq. 4 balances its part
    along n at the Laplace pressure p = sigma |kappa|, and this its part along the surface, as the
    balanced-force CSF of Francois et al. (2006, J. Comput. Phys. 213, 141) does by writing the
    surface force with the pressure's own gradient operator. q is capped at p so that the force
    never exceeds the repulsion it balances: the surface rows are never made attractive along
    the surface (where p < sigma |kappa|, in a decelerating bulge; measured on the N = 40
    break-up, the gap before break-up is 0.16 E_K(0) without the cap and 0.0069 with it).
    Returns the force (x, y)."""
    q = min(max(-sigma * kap, 0.0), max(p, 0.0))
    sn = sx * nx + sy * ny
    return 2.0 * q * vol * (sx - sn * nx), 2.0 * q * vol * (sy - sn * ny)


# --- the force of one particle ---------------------------------------------------------------
@njit(cache=True, inline="always")
def store_force(i, fx, fy, kap, share, added, m, u, v, out):
    """Write particle i's surface force: acceleration, curvature, its 'forced' weight (its share,
    times V delta_F, of a piece's net force in remove_net_force) and its power F.u, booked as
    P_sigma for the CSF force of Eq. 4 or, where ``added`` (the strand pull), as P_corr: W_sigma
    is the work of the CSF force alone, the one the level set's E_sigma is compared with."""
    out[i, C_ACC_SIGMA_X] = fx / m[i]
    out[i, C_ACC_SIGMA_Y] = fy / m[i]
    if added:
        out[i, C_P_CORR] = fx * u[i] + fy * v[i]
    else:
        out[i, C_P_SIGMA] = fx * u[i] + fy * v[i]
        out[i, C_F_CSF_X] = fx
        out[i, C_F_CSF_Y] = fy
    out[i, C_KAPPA] = kap
    out[i, C_FORCED] = share


@njit(cache=True, inline="always")
def csf_particle(i, x, y, u, v, rho, m, vol, start, stop, nbr, h, dx, sigma, rho0, c0, corr, strand_piece, a, nrm, out):
    """The surface force on particle i, written to its row of ``out`` (fields.PASS_C): the
    strand pull on a strand tip, else F_i = V_i sigma kappa_i n_i delta_F,i where i carries a
    normal (and is not isolated), plus with "balanced" the tangential force of
    balance_tangential (its power in P_corr), else nothing."""
    rw = 2.0 * h
    out[i, C_ACC_SIGMA_X] = 0.0
    out[i, C_ACC_SIGMA_Y] = 0.0
    out[i, C_P_SIGMA] = 0.0
    out[i, C_P_CORR] = 0.0
    out[i, C_KAPPA] = 0.0
    out[i, C_FORCED] = 0.0
    out[i, C_F_CSF_X] = 0.0
    out[i, C_F_CSF_Y] = 0.0
    out[i, C_SPREAD_WEIGHT] = 0.0
    sxi = a[i, A_SX]
    syi = a[i, A_SY]
    dfi = 2.0 * math.sqrt(sxi * sxi + syi * syi)
    out[i, C_DELTA_F] = dfi
    tip = strand_tip(a[i, A_LAM], sxi, syi, rw) if has(corr, STRAND_TENSION) and strand_piece[i] else 0.0
    if tip > 0.0:
        body, ub, vb = strand_body(i, x, y, u, v, a, start, stop, nbr, h)
        if body > 0.0:
            # the tip of a single-file strand: the line tension 2 sigma of a thread's two
            # faces, pulling it back toward its neighbours (S = sum grad W V points at them),
            # capped and eased off as the tip closes on them (strand_pull)
            sn = 0.5 * dfi
            close = ((u[i] - ub) * sxi + (v[i] - vb) * syi) / sn
            f = tip * body * strand_pull(sigma, m[i], h, c0, close) / sn
            store_force(i, f * sxi, f * syi, 0.0, tip * body, True, m, u, v, out)
            return
    if nrm[i, N_HAS_NORMAL] == 0.0:
        return
    if has(corr, ISOLATED) and a[i, A_LAM] < ISOLATED_LAMBDA:
        return
    nxi = nrm[i, N_N_X]
    nyi = nrm[i, N_N_Y]
    use_geo = has(corr, THIN_THREAD) and thread_normals(i, x, y, start, stop, nbr, rw, nrm)
    if use_geo:
        nxi = a[i, A_N_GEO_X]
        nyi = a[i, A_N_GEO_Y]
    kap = curvature(i, x, y, vol, start, stop, nbr, h, dx, corr, a, nrm, use_geo, nxi, nyi)
    f = vol[i] * sigma * kap * dfi
    store_force(i, f * nxi, f * nyi, kap, 1.0, False, m, u, v, out)
    if has(corr, BALANCED):
        tx, ty = balance_tangential(sxi, syi, nxi, nyi, kap, eos.pressure(rho[i], rho0, c0), sigma, vol[i])
        out[i, C_ACC_SIGMA_X] += tx / m[i]
        out[i, C_ACC_SIGMA_Y] += ty / m[i]
        out[i, C_P_CORR] += tx * u[i] + ty * v[i]


# --- the spread of the force ("spread-force") -------------------------------------------------
@njit(cache=True, inline="always")
def spread_weight(i, x, y, vol, start, stop, nbr, h):
    """"spread-force": D_i = W(0) V_i + sum_j W_ij V_j over i's support, the sum of the weights
    with which i's CSF force is spread over the particles of its support (i itself included)."""
    d = w(0.0, h) * vol[i]
    for k in range(start[i], stop[i]):
        j = nbr[k]
        xij = x[i] - x[j]
        yij = y[i] - y[j]
        d += w(math.sqrt(xij * xij + yij * yij), h) * vol[j]
    return d


@njit(cache=True, inline="always")
def spread_force(i, x, y, u, v, m, vol, start, stop, nbr, h, out):
    """"spread-force": replace i's CSF force F_i by G_i = V_i sum_j W_ij F_j / D_j over i's
    support, i itself included (W(0) F_i / D_i), the CSF force its neighbours spread onto it
    (spread_weight gives D). Its acceleration and P_sigma change by (G_i - F_i); the strand pull,
    the balanced tangential force and P_corr are left where they are. Reads F and D of the
    neighbours (ghosts included, mirrored) and writes i's own row: a gather, so the order of
    particles does not matter."""
    gx = 0.0
    gy = 0.0
    if out[i, C_SPREAD_WEIGHT] > 0.0:
        c = w(0.0, h) / out[i, C_SPREAD_WEIGHT]
        gx = c * out[i, C_F_CSF_X]
        gy = c * out[i, C_F_CSF_Y]
    for k in range(start[i], stop[i]):
        j = nbr[k]
        dj = out[j, C_SPREAD_WEIGHT]
        if dj > 0.0:
            xij = x[i] - x[j]
            yij = y[i] - y[j]
            c = w(math.sqrt(xij * xij + yij * yij), h) / dj
            gx += c * out[j, C_F_CSF_X]
            gy += c * out[j, C_F_CSF_Y]
    gx *= vol[i]
    gy *= vol[i]
    dfx = gx - out[i, C_F_CSF_X]
    dfy = gy - out[i, C_F_CSF_Y]
    out[i, C_ACC_SIGMA_X] += dfx / m[i]
    out[i, C_ACC_SIGMA_Y] += dfy / m[i]
    out[i, C_P_SIGMA] += dfx * u[i] + dfy * v[i]


# --- net-force removal -----------------------------------------------------------------------
@njit(cache=True)
def remove_net_force(u, v, m, vol, label, n_pieces, keep, out):
    """"zero-net-force": on a closed surface sigma * oint kappa n ds = 0, so the surface force
    summed over one connected piece of fluid must vanish. Discretely it does not (a clipped
    kappa at a stub or strand tip is worth ~sigma by itself, and it pushed the separated bulbs of
    the break-up scene apart); subtract each piece's net force from its forced particles in
    proportion to V_i delta_F,i, their share of the surface, times their 'forced' weight (1 for a
    CSF particle, the tip weight for a strand tip, so that a tip fading out of a strand also
    fades out of the removal). The power of the removed part is an added force's: P_corr.
    ``keep`` (piece, 2): 1 for a component of a piece's net force to remove, 0 for one that its
    mirror images cancel (a piece joined to its image across x = 0 has no net x force as a whole).

    Serial, with sums in particle order: independent of the thread count.
    """
    n = u.size
    fx = np.zeros(n_pieces)
    fy = np.zeros(n_pieces)
    wsum = np.zeros(n_pieces)
    for i in range(n):
        if out[i, C_FORCED] == 0.0:
            continue  # carries no force (no normal, or isolated)
        c = label[i]
        fx[c] += out[i, C_ACC_SIGMA_X] * m[i]
        fy[c] += out[i, C_ACC_SIGMA_Y] * m[i]
        wsum[c] += vol[i] * out[i, C_DELTA_F] * out[i, C_FORCED]
    for c in range(n_pieces):
        fx[c] *= keep[c, 0]
        fy[c] *= keep[c, 1]
    for i in range(n):
        if out[i, C_FORCED] == 0.0:
            continue
        c = label[i]
        if wsum[c] <= 0.0:
            continue
        share = vol[i] * out[i, C_DELTA_F] * out[i, C_FORCED] / wsum[c]
        dax = fx[c] * share / m[i]
        day = fy[c] * share / m[i]
        out[i, C_ACC_SIGMA_X] -= dax
        out[i, C_ACC_SIGMA_Y] -= day
        out[i, C_P_CORR] -= m[i] * (dax * u[i] + day * v[i])
