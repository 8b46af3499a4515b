"""Monaghan-Cleary viscous force [std, physics.md §2], K = 2(d + 2) = 8 in 2D.

F_i = K mu V_i sum_j [(u_j - u_i).(x_j - x_i)/r^2] grad_i W_ij V_j.
[derived] P_v = sum_i F_i.u_i = (K mu / 2) sum_ij V_i V_j pi_ij^2 r W' <= 0 exactly.
"""
from numba import njit

K_VISC = 8.0  # 2 (d + 2), d = 2 [Monaghan-Cleary]

MODEL_CONSTANTS = ("K_VISC",)


@njit(cache=True, inline="always")
def force_factor(mu, du_e, rij, dwij, vi, vj):
    """Coefficient c of e in the pair force c e, du_e = (u_j - u_i).e:
    K mu V_i V_j pi_ij dwij with pi_ij = (u_j - u_i).(x_j - x_i)/r^2 = -du_e/r."""
    return -K_VISC * mu * vi * vj * du_e / rij * dwij
