"""Pressure force [std, physics.md §2]:  m_i du_i/dt = -V_i sum_j (p_i + p_j) grad_i W_ij V_j.

With tensile-instability control (delta-plus, Sun et al. 2017) (p_j - p_i) replaces (p_i + p_j)
when p_i < 0 and i is not near the free surface. The centred force's power cancels the rate of
E_C exactly (pair antisymmetry); whatever a scheme adds on top is numerical power P_N.
"""
from numba import njit


@njit(cache=True, inline="always")
def pair_pressure(p_i, p_j, tic):
    """The pressure combination of one pair: p_i + p_j, or p_j - p_i under TIC."""
    if tic:
        return p_j - p_i
    return p_i + p_j


@njit(cache=True, inline="always")
def force_factor(psum, dwij, vi, vj):
    """c with -V_i psum grad_i W_ij V_j = -c e: c = psum dwij V_i V_j (subtract c e)."""
    return psum * dwij * vi * vj
