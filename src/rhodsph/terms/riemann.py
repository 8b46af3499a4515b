"""Acoustic Riemann fluxes with MUSCL reconstruction (RHOD-SPH as reconstructed, physics.md §2).

Along the pair direction s (i left, j right), states are reconstructed linearly at the midpoint
with renormalised gradients and a slope limiter:
    q_L = q_i + 1/2 lim(grad q_i.x_ji, q_j - q_i),   q_R = q_j - 1/2 lim(grad q_j.x_ji, q_j - q_i)
Unlimited (lim(a, b) = a) the jump q_R - q_L = psi_ij.x_ji / 2, the δ-SPH term.
Intermediate states (Zhang-Hu-Adams 2017 low-dissipation form):
    U* = (U_L + U_R)/2 + (p_L - p_R)/(2 rho_bar c0)
    p* = (p_L + p_R)/2 + rho_bar beta (U_L - U_R)/2,
with beta (option ``riemann_beta``) either
    "zhang-hu-adams"  beta = min(3 max(U_L - U_R, 0), c0), their low-dissipation limiter: no
                      dissipation on separating pairs, and on approaching ones a dissipation
                      quadratic in the jump, so none at all to first order about rest;
    "c0"              beta = c0, the linearised acoustic solver itself (Zhang-Hu-Adams before
                      their limiter; the classical Riemann-SPH choice since Vila 1999): a
                      dissipation linear in the reconstructed jump, which MUSCL keeps
                      high order on a smooth flow (zero on a linear velocity field) while it damps
                      particle-scale noise at a rate ~c0/dx. It slows the drop at rest's
                      surface-tension flutter 13-28 times at N = 20-40 (physics.md, "The Riemann
                      dissipation's limiter"), and it also resists particles parting, a thread's
                      pinch-off among them;
    "c0-approaching"  beta = c0 on approaching pairs (U_L > U_R), 0 on separating ones: the
                      limiter's one-sidedness without its quadratic onset;
    "c0-band"         beta = c0 on the pairs of the surface-tension band (either particle at
                      lambda < surface_tension.BAND_LAMBDA: the rows that can carry the CSF
                      force, three on a resolved surface), the limiter's beta on the others:
                      the linear dissipation where the CSF force's particle-scale flutter is
                      made, and the limiter's low dissipation in the bulk (physics.md, "The
                      coalescence's drift is on the merged drop"). The band test is on the pair,
                      so p* stays antisymmetric and momentum exact. A thread 2-3 particles
                      thick is all band, and the linear dissipation holds its pinch-off back
                      (~2 R/U_ref at N = 60, also with beta = c0 on approaching pairs only:
                      docs/reproduction.md, "What holds the thread back");
    "c0-band-thread"  c0-band with a thread's pairs left to the limiter: a pair of which either
                      particle is a thread particle (rhs.thread_flags: a face particle, lambda
                      <= surface_tension.THREAD_LAMBDA, with a face neighbour whose geometric
                      normal faces away, n_i.n_j < surface_tension.THREAD_COS, and which lies
                      behind i's face as i lies behind j's: both faces of one thread back to
                      back in its support; two faces looking at each other across a gap are
                      not a thread, nor a face and an inner band row whose normal points
                      inward by noise) gets the
                      limiter's beta, so that the thread thins and parts as under the limiter
                      while a resolved surface's rows keep the linear dissipation. The test is
                      on the pair, as the band test is. A particle moving faster than
                      THREAD_MACH c0 relative to its piece of fluid (the mass-weighted mean
                      velocity of its connected piece) is no thread particle: the thin sheet
                      that the coalescence contact's cusp ejects (5-14 U_ref at N = 60) is back
                      to back with its mirror image like a thread, and under the limiter it flew
                      off into spray, while a break-up thread moves at <= 0.66 U_ref relative to
                      its drop (docs/reproduction.md, "riemann_beta: c0-band-thread").
Fluxes: drho_i/dt = 2 rho_i sum_j (u_i.s - U*) (-W') V_j,  m_i du_i/dt = -V_i sum_j 2 p* grad_i W V_j.
"""
import math
import sys

from numba import njit

LIMITERS = ("van-leer", "minmod", "superbee", "none")
BETA_FACTOR = 3.0  # beta = min(BETA_FACTOR max(U_L - U_R, 0), c0) [Zhang, Hu, Adams 2017]
BETAS = ("zhang-hu-adams", "c0", "c0-approaching", "c0-band", "c0-band-thread")  # option riemann_beta; the kernels take the index
BETA_ZHA, BETA_C0, BETA_C0_APPROACHING, BETA_C0_BAND, BETA_C0_BAND_THREAD = 0, 1, 2, 3, 4

# c0-band-thread: a particle faster than this, in units of c0, relative to the mean velocity of its
# piece of fluid keeps c0-band's dissipation. 0.1 is the weakly compressible bound on the Mach
# number (c0 >= 10 U_max), so only a particle the scheme itself resolves badly is excluded; it lies
# between a thread's speed (<= 0.66 U_ref at N = 60, c0 = 20) and the contact cusp's sheet (5-14)
THREAD_MACH = 0.1

MODEL_CONSTANTS = ("BETA_FACTOR", "THREAD_MACH")
# the largest double: reconstruct's shared van Leer division above it has overflowed to inf
_MAX_DOUBLE = sys.float_info.max


@njit(cache=True, inline="always")
def limit(a, b, kind):
    """Limited slope from the gradient estimate a and the pair difference b.

    kind: 0 van Leer, 1 minmod, 2 superbee, 3 none (returns a, the unlimited reconstruction).
    """
    if kind == 3:
        return a
    ab = a * b
    if ab <= 0.0:
        return 0.0
    if kind == 0:
        return 2.0 * ab / (a + b)
    sgn = 1.0 if a > 0.0 else -1.0
    aa = abs(a)
    bb = abs(b)
    if kind == 1:
        return sgn * min(aa, bb)
    # superbee
    return sgn * max(min(2.0 * aa, bb), min(aa, 2.0 * bb))


@njit(cache=True, inline="always")
def reconstruct(q_i, q_j, gi_x, gj_x, kind):
    """(q_L, q_R) from the values and the gradient projections on x_ji.

    van Leer (the default) in the branch-free form lim(a, b) = (a|b| + |a|b)/(|a| + |b|), equal
    to 2ab/(a + b) where ab > 0 and 0 elsewhere, with the two slopes of the pair sharing one
    division: the sign tests of the branched form are unpredictable from pair to pair and cost
    more than the arithmetic (docs/performance.md). Where the shared division overflows (slopes below
    ~1e-154, ahead of an acoustic front) it takes the two divisions instead."""
    dq = q_j - q_i
    if kind == 0:
        adq = abs(dq)
        ni = gi_x * adq + abs(gi_x) * dq
        nj = gj_x * adq + abs(gj_x) * dq
        di = abs(gi_x) + adq
        dj = abs(gj_x) + adq
        di = di if di > 0.0 else 1.0  # a = b = 0: the numerator is 0 too
        dj = dj if dj > 0.0 else 1.0
        prod = di * dj
        inv = 1.0 / prod if prod > 0.0 else math.inf
        if inv > _MAX_DOUBLE:
            # ahead of an acoustic front into fluid exactly at rest the slopes fall to ~1e-170
            # (each RK stage reaches one support further, with a kernel tail); there the shared
            # denominator underflows, inv is inf and the shared form would give 0 * inf = NaN,
            # so the two slopes take their own divisions
            return q_i + 0.5 * ni / di, q_j - 0.5 * nj / dj
        return q_i + 0.5 * ni * dj * inv, q_j - 0.5 * nj * di * inv
    return q_i + 0.5 * limit(gi_x, dq, kind), q_j - 0.5 * limit(gj_x, dq, kind)


@njit(cache=True, inline="always")
def solve(rho_l, rho_r, ul, ur, rho0, c0, rho_bar, beta_kind, in_band):
    """Acoustic solver: (U*, p*) from left/right density and normal velocity; ``beta_kind`` one of
    BETA_ZHA, BETA_C0, BETA_C0_APPROACHING, BETA_C0_BAND, BETA_C0_BAND_THREAD (``in_band``: the
    pair is in the surface-tension band, and for BETA_C0_BAND_THREAD not a thread's; read by those
    two only)."""
    pl = c0 * c0 * (rho_l - rho0)
    pr = c0 * c0 * (rho_r - rho0)
    du = ul - ur
    if beta_kind == BETA_C0 or ((beta_kind == BETA_C0_BAND or beta_kind == BETA_C0_BAND_THREAD) and in_band):
        beta = c0
    elif beta_kind == BETA_C0_APPROACHING:
        beta = c0 if du > 0.0 else 0.0
    else:
        beta = min(BETA_FACTOR * max(du, 0.0), c0)
    ustar = 0.5 * (ul + ur) + (pl - pr) / (2.0 * rho_bar * c0)
    pstar = 0.5 * (pl + pr) + 0.5 * rho_bar * beta * du
    return ustar, pstar

