"""Continuity equation terms [std, physics.md §2].

Centred:  drho_i/dt = -rho_i sum_j (u_j - u_i).grad_i W_ij V_j
δ-SPH diffusion:  D_i = delta h c0 sum_j psi_ij.grad_i W_ij V_j,
    psi_ij = 2 (rho_j - rho_i)(x_j - x_i)/r^2 - (<grad rho>_i + <grad rho>_j).
The Riemann (RHOD) flux lives in :mod:`rhodsph.terms.riemann`.
"""
from numba import njit


@njit(cache=True, inline="always")
def centred(rho_i, du_e, dwij, vj):
    """-rho_i (u_j - u_i).grad_i W V_j, with du_e = (u_j - u_i).e and grad_i W = dwij e."""
    return -rho_i * du_e * dwij * vj


@njit(cache=True, inline="always")
def psi_dot_s(drho, rij, gis, gjs):
    """psi_ij.s = 2 (rho_j - rho_i)/r - (<grad rho>_i + <grad rho>_j).s, s = -e = (x_j - x_i)/r.

    gis, gjs: the renormalised density gradients of i and j projected on s."""
    return 2.0 * drho / rij - (gis + gjs)


@njit(cache=True, inline="always")
def delta_diffusion(psi_s, dwij, vj):
    """psi_ij.grad_i W_ij V_j = -(psi.s) dwij V_j (multiply the sum by delta h c0)."""
    return -psi_s * dwij * vj
