"""Continuum surface force, CSF [paper Eq. 4; physics.md §4] with the C-CSF corrections.

grad lambda_i = L_i sum_j (lambda_j - lambda_i) grad_i W_ij V_j,  n_i = -grad lambda_i/|grad lambda_i|
kappa_i = sum_j (n_i - n_j).(L_i grad_i W_ij) V_j   (~ -div n: -1/R on a circle)
delta_F,i = 2 |sum_j grad_i W_ij V_j|,   F_i = V_i sigma kappa_i n_i delta_F,i.

The four corrections of Vergnaud et al. 2022, as reconstructed in physics.md (their text was not
reachable), each a named switch:
  "band"       normals (and curvature, force) only in the surface band:
               lambda_i < 0.95 and |grad lambda_i| R_W > 0.1 (physics.md writes "or"; with "or"
               the middle of a thread, where grad lambda ~ 0 by symmetry but lambda < 0.95, gets
               normalised-noise normals and the thread crumbles: seen on the break-up scene);
  "renormalise" kappa summed over neighbours with a valid normal only, renormalised on that
               subset: kappa = -tr(L_valid G), G = sum_valid (n_j - n_i) (x) grad W V,
               L_valid = [sum_valid (x_j - x_i) (x) grad W V]^-1 (the full matrix: the trace form
               d sum(...)/sum (x_j - x_i).grad W V of physics.md over-weights the normal direction
               on a one-sided subset and gave kappa 17-22 % too large on ring discs);
  "thin-thread" where both faces of a thread sit in one support (a valid neighbour with
               n_i.n_j < -0.5), use the geometric normal -L_i sum grad W V and clip |kappa| <= 1/(2 dx);
  "isolated"   no force on isolated particles or tiny clusters (lambda_i < 0.2).
Two more switches, ours [derived]:
  "same-face"  the curvature sum of i skips neighbours whose normal faces away from n_i
               (n_i.n_j < 0): they lie on the other face of a thread or neck. Without it, once a
               neck is ~1.5 R_W thick the second-row particles of each face see the opposite
               face's normals, (n_i - n_j) ~ 2 n_i gives kappa at the clip (-1/(2 dx)), the two
               faces are pushed together and the neck collapses at ~6 dx whatever N is (measured
               on the break-up scene, N = 24-40); a face cannot turn by 90 degrees inside one
               support at any curvature the particles resolve, so no same-face neighbour is lost;
  "zero-net-force" sigma oint kappa n ds = 0 on a closed surface: the net CSF force on each
               connected piece of fluid is removed, spread over its forced particles in proportion
               to V_i delta_F,i (rhs.remove_net_force; the pieces from neighbours.clusters).
               Without it the isolated bulbs of the break-up scene felt ~0.35 sigma of net force
               from clipped curvatures at their stubs and were pushed apart;
  "strand-tension" a single file of particles (a jet or thread below the kernel scale) has
               lambda ~ 0 and no normal, so CSF gives it no force and its tip flies off: the
               spray of the coalescence. A strand tip (lambda < 0.2 and |S| R_W > 0.25, with
               S = sum grad W V pointing at its neighbours; a weight ramped over 0.15-0.2 and
               0.25-0.35, strand_tip) with a body of non-tip neighbours behind it is pulled along
               S/|S| by the line tension of a thread's two faces, 2 sigma (the Taylor-Culick
               pull; its work is the surface energy 2 sigma per length the strand loses),
               capped at m a_max and eased off as the tip closes on its body at up to 0.2 c0
               (strand_pull); with "zero-net-force" the reaction goes to the rest of its piece.
               Pieces below one kernel support (pi (R_W/dx)^2 particles) get no pull.
               Coalescence at N = 15: 28 spray particles -> 0; at N = 40: 55 fragments -> 4.
  "surface-offset" the free surface lies dx/2 outside the outermost particles (the same offset
               the level set uses, physics.md §7), so the force uses the curvature of the surface,
               not of the particle's own level line: kappa_s = kappa/(1 - kappa dx/2) (for a circle
               -1/r -> -1/(r + dx/2)); the denominator is kept >= 1/2 on concave parts. On ring
               discs it takes the median outer-ring error from 8.0/3.8/1.8 % to 5.2/2.5/1.2 % at
               R/dx = 20/40/80 (tests/test_surface_tension.py).
"""
import math

from numba import njit

CORRECTIONS = ("band", "renormalise", "thin-thread", "isolated", "surface-offset", "same-face", "zero-net-force", "strand-tension")
BIT = {name: 1 << k for k, name in enumerate(CORRECTIONS)}
BAND, RENORMALISE, THIN_THREAD, ISOLATED, SURFACE_OFFSET, SAME_FACE, ZERO_NET_FORCE, STRAND_TENSION = (BIT[c] for c in CORRECTIONS)  # ints for numba
BAND_LAMBDA = 0.95
BAND_GRAD = 0.1
THREAD_COS = -0.5
ISOLATED_LAMBDA = 0.2
STRAND_TIP = 0.25  # |sum grad W V| R_W above which a lambda < 0.2 particle is a strand tip
STRAND_RAMP_LAMBDA = 0.05  # lambda ramp of the tip weight: full at 0.15, none at 0.2
STRAND_RAMP_TIP = 0.1  # |S| R_W ramp of the tip weight: none at STRAND_TIP, full 0.1 above
STRAND_SPEED = 0.2  # closing speed of a strand tip on its neighbours, in c0, where the pull stops
STRAND_STIFF = 0.5  # relaxation of that closing speed per acoustic time h/c0, at most


def mask(corrections):
    """Bit mask of a collection of correction names (validated by the caller)."""
    m = 0
    for name in corrections:
        m |= BIT[name]
    return m


@njit(cache=True, inline="always")
def has(mask_, bit):
    return (mask_ & bit) != 0


@njit(cache=True, inline="always")
def valid_normal(lam_i, grad_norm, rw, corr):
    """Does particle i carry a normal? Everywhere it can without the band correction."""
    if grad_norm == 0.0:
        return False
    if corr & BAND:
        return lam_i < BAND_LAMBDA and grad_norm * rw > BAND_GRAD
    return True


@njit(cache=True, inline="always")
def surface_curvature(kappa, dx):
    """Curvature of the surface dx/2 outside the particle ("surface-offset")."""
    return kappa / max(1.0 - 0.5 * kappa * dx, 0.5)


@njit(cache=True, inline="always")
def strand_tip(lam, sx, sy, rw):
    """How much of a strand tip a particle is, in [0, 1]: 1 where lambda <= 0.15 and
    |S| R_W >= STRAND_TIP + 0.1, 0 where lambda >= 0.2 or |S| R_W <= STRAND_TIP, linear between.
    The ramps keep the pull continuous as particles join or leave a strand: an on/off flag made
    the force jump inside RK steps and cost the break-up scene ~1e-3 E_K(0) of energy closure."""
    s_lam = min(1.0, max(0.0, (ISOLATED_LAMBDA - lam) / STRAND_RAMP_LAMBDA))
    s_tip = min(1.0, max(0.0, (math.sqrt(sx * sx + sy * sy) * rw - STRAND_TIP) / STRAND_RAMP_TIP))
    return s_lam * s_tip


@njit(cache=True, inline="always")
def strand_pull(sigma, m, h, c0, closing):
    """Magnitude of the pull on a strand tip of mass m closing on its neighbours at ``closing``.

    The line tension 2 sigma on one particle of mass rho0 dx^2 would accelerate it at
    2 sigma/(rho0 dx^2) up to the Taylor-Culick speed of a sheet dx thick, sqrt(2 sigma/(rho0 dx))
    (~12 U_ref at N = 40, We = 2 - sqrt 2): Ma ~ 0.6 at c0 = 20, and the density guard trips when
    the tip hits its neighbours (measured). So the closing speed is capped at STRAND_SPEED c0
    (Ma 0.2: physics.md's c0 >= 10 max speed with a factor 2 of slack): the pull falls
    linearly from its full value at rest to 0 at the cap. The full value is the smaller of 2 sigma and m a_max,
    a_max = STRAND_STIFF STRAND_SPEED c0^2/h: the easing is a relaxation of the closing speed at
    the rate a_max/(STRAND_SPEED c0), and a_max keeps it below STRAND_STIFF per acoustic time h/c0
    (>= dt), so RK4 integrates it accurately and E_tot still closes (uncapped, at rate x dt ~ 2,
    E_tot drifted 5 % of dE on the coalescence at N = 40)."""
    wmax = STRAND_SPEED * c0
    full = min(2.0 * sigma, m * STRAND_STIFF * wmax * c0 / h)
    return full * min(1.0, max(0.0, 1.0 - closing / wmax))
