"""Linear (von Neumann) stability of each scheme's acoustic operator on a square lattice, and its
RK4 time-step limit (physics.md §6, "Linear stability").

A fluid at rest (rho = rho0, u = 0) filling a square lattice of spacing dx, periodic: a Fourier
mode (rho', u') exp(i k.x) evolves as d/dt (rho', u'_x, u'_y) = M(k) (rho', u'_x, u'_y), with M
from linearising the scheme's pair sums (the same formulas as rhodsph.rhs, summed over the
lattice neighbours within R_W). With theta_j = k.x_ji, phi_j = exp(i theta_j), s_j = x_ji/r
(from i to j), W'_j = dW/dr and V = dx^2:

- renormalised gradient of a mode: <grad q> = L g q', g = i sum_j sin(theta_j) W'_j e_j V
  (e = -s), L = M^-1 of renormalisation.py; on the lattice L is close to, not exactly, I.
- centred pair (plain; the base of delta-plus):
      d rho/dt = rho0 sum (phi - 1)(s.u') W' V,     du/dt = (c0^2/rho0) sum (1 + phi) W' s V rho'
- delta-SPH diffusion (delta-plus): d rho/dt += delta h c0 sum (-W') V psi_s,
      psi_s = 2(phi - 1)/r - (1 + phi)(L g).s    (continuity.psi_dot_s; TIC is linear-neutral:
      sum (p_j - p_i) grad W = sum p_j grad W on a symmetric lattice)
- Riemann/MUSCL (rhod), unlimited reconstruction (a smooth small mode is not limited): with
  a = (L g).x_ji,
      A = [(1 + a/2) + phi (1 - a/2)]/2 (mean of the reconstructed states),
      B = (1 + a/2) - phi (1 - a/2) (their jump),
      U* = (s.u') A + c0 B rho'/(2 rho0),  p* = c0^2 A rho' + rho0 beta B (s.u')/2,
      d rho/dt = 2 rho0 sum (s.u' - U*)(-W') V,   du/dt = (2/rho0) sum p* W' s V.
  With riemann_beta "zhang-hu-adams" beta is itself proportional to the jump, so its term is
  quadratic and drops out; with "c0" it adds du/dt = c0 sum B W' V s (s.u'); "c0-approaching"
  (c0 on approaching pairs only) is not differentiable at rest and is analysed as the limiter
  (its term left out: the limit is then the limiter's); "c0-band" (c0 on the surface-tension
  band's pairs) is the limiter on a lattice with no surface, and its band rows have c0's limit,
  the larger of the two (1.13 against 1.12 for R_W = 4 dx), so it is analysed as the limiter.

The eigenvalues scale with c0/h, so each scheme has one number: the largest c0 dt/h for which
|R(lambda dt)| <= 1 for every mode of the Brillouin zone, R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24 (classical RK4).
Viscosity (a separate limit, integrate.VISCOUS_DT) and the flow speed are left out.
"""
from __future__ import annotations

import math

import numpy as np

from .kernel import dw_np
from .terms.riemann import BETA_C0, BETA_ZHA, BETAS

RK4_IMAGINARY_LIMIT = 2.0 * math.sqrt(2.0)  # |z| on the imaginary axis where |R(z)| = 1 [std]
BRILLOUIN_SAMPLES = 48  # k-points per axis on [0, pi/dx] (the symbols are even in k)
LIMIT_TOLERANCE = 1e-4  # relative accuracy of the bisection for the c0 dt/h limit

MODEL_CONSTANTS = ("RK4_IMAGINARY_LIMIT", "BRILLOUIN_SAMPLES", "LIMIT_TOLERANCE")


def lattice(kernel_ratio):
    """Offsets x_ji (dx = 1) of the neighbours within R_W = kernel_ratio dx, and h."""
    n = int(math.ceil(kernel_ratio))
    g = np.arange(-n, n + 1, dtype=float)
    X, Y = np.meshgrid(g, g)
    d = np.stack([X.ravel(), Y.ravel()], axis=1)
    r = np.hypot(d[:, 0], d[:, 1])
    keep = (r > 0) & (r < kernel_ratio)
    return d[keep], 0.5 * kernel_ratio


def symbol(k, scheme, kernel_ratio=4.0, c0=1.0, rho0=1.0, delta=0.1, beta=BETAS[BETA_ZHA]):
    """M(k): the 3x3 linear operator on (rho', u'_x, u'_y) of one Fourier mode (dx = 1);
    ``beta``: rhod's riemann_beta (rhodsph.terms.riemann.BETAS)."""
    xji, h = lattice(kernel_ratio)
    r = np.hypot(xji[:, 0], xji[:, 1])
    s = xji / r[:, None]
    e = -s
    wp = dw_np(r, h)  # W'(r) <= 0
    V = 1.0
    theta = xji @ np.asarray(k, dtype=float)
    phi = np.exp(1j * theta)
    # renormalisation on the lattice: M = -sum r W' e (x) e V, L = M^-1
    Mr = -np.einsum("j,ja,jb->ab", r * wp * V, e, e)
    L = np.linalg.inv(Mr)
    g = 1j * np.einsum("j,ja->a", np.sin(theta) * wp * V, e)
    Lg = L @ g
    M = np.zeros((3, 3), dtype=complex)
    if scheme in ("plain", "delta-plus"):
        M[0, 1:] = rho0 * np.einsum("j,ja->a", (phi - 1.0) * wp * V, s)
        M[1:, 0] = (c0 * c0 / rho0) * np.einsum("j,ja->a", (1.0 + phi) * wp * V, s)
        if scheme == "delta-plus":
            psi = 2.0 * (phi - 1.0) / r - (1.0 + phi) * (s @ Lg)
            M[0, 0] = delta * h * c0 * np.sum(-wp * V * psi)
    elif scheme == "rhod":
        a = xji @ Lg
        A = 0.5 * ((1.0 + 0.5 * a) + phi * (1.0 - 0.5 * a))
        B = (1.0 + 0.5 * a) - phi * (1.0 - 0.5 * a)
        M[0, 1:] = 2.0 * rho0 * np.einsum("j,ja->a", (1.0 - A) * (-wp) * V, s)
        M[0, 0] = -c0 * np.sum(B * (-wp) * V)
        M[1:, 0] = (2.0 * c0 * c0 / rho0) * np.einsum("j,ja->a", A * wp * V, s)
        if beta == BETAS[BETA_C0]:
            M[1:, 1:] = c0 * np.einsum("j,ja,jb->ab", B * wp * V, s, s)
        elif beta not in BETAS:
            raise ValueError(f"beta {beta!r}: one of {', '.join(BETAS)}")
    else:
        raise ValueError(f"scheme {scheme!r}: one of plain, delta-plus, rhod")
    return M


def eigenvalues(scheme, kernel_ratio=4.0, samples=BRILLOUIN_SAMPLES, **kw):
    """(k, lambda): the wavevectors of a grid on [0, pi]^2 (dx = 1) and the 3 eigenvalues of each
    (c0 = rho0 = 1 unless given), for h = kernel_ratio/2."""
    ks = np.linspace(0.0, math.pi, samples)
    K = np.array([(kx, ky) for kx in ks for ky in ks])
    lam = np.array([np.linalg.eigvals(symbol(k, scheme, kernel_ratio, **kw)) for k in K])
    return K, lam


def rk4_amplification(z):
    return 1.0 + z + z * z / 2.0 + z ** 3 / 6.0 + z ** 4 / 24.0


def rk4_limit(lam, tol=LIMIT_TOLERANCE):
    """The largest dt with |R(lambda dt)| <= 1 for every lambda in ``lam`` (bisection; the
    stable set of RK4 is star-shaped along rays through 0 within the range searched)."""
    lam = np.asarray(lam).ravel()
    lam = lam[np.abs(lam) > 0]
    if lam.size == 0:
        return math.inf
    hi = 4.0 / float(np.max(np.abs(lam)))  # RK4's stable set lies within |z| < 2.8
    lo = 0.0
    while hi - lo > tol * hi:
        mid = 0.5 * (lo + hi)
        if np.max(np.abs(rk4_amplification(lam * mid))) <= 1.0 + 1e-12:
            lo = mid
        else:
            hi = mid
    return lo


def c0_dt_over_h_limit(scheme, kernel_ratio=4.0, samples=BRILLOUIN_SAMPLES, delta=0.1, beta=BETAS[BETA_ZHA]):
    """The scheme's linear RK4 limit on c0 dt/h (h = R_W/2)."""
    _, lam = eigenvalues(scheme, kernel_ratio, samples, delta=delta, beta=beta)
    h = 0.5 * kernel_ratio
    return rk4_limit(lam) / h  # c0 = 1, dx = 1: dt limit in units of h/c0
