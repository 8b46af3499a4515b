"""Renormalisation matrix L_i and its minimum eigenvalue lambda_i [std, physics.md §2].

M_i = sum_j (x_j - x_i) (x) grad_i W_ij V_j,   L_i = M_i^{-1},   lambda_i = min eig(M_i).
With grad_i W_ij = W'(r) e_ij, e_ij = x_ij/r, M_i = -sum_j r W' e(x)e V_j is symmetric positive.
lambda ~ 1 in the bulk, ~ 0.5 on a flat free surface, -> 0 for an isolated particle.
A near-singular M (lambda_i < LAMBDA_GUARD: isolated particles, single-file threads) is not
inverted: L_i = I there, so gradients fall back to the plain SPH estimate.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from .kernel import pair

LAMBDA_GUARD = 0.1  # M_i with lambda_i below this is not inverted (L_i = I)

MODEL_CONSTANTS = ("LAMBDA_GUARD",)


@njit(cache=True, inline="always")
def pair_moment(rij, dwij, ex, ey, vj):
    """Contribution of one neighbour to (M11, M12, M22): -r W' e(x)e V_j."""
    f = -rij * dwij * vj
    return f * ex * ex, f * ex * ey, f * ey * ey


@njit(cache=True, inline="always")
def min_eig(m11, m12, m22):
    """Smallest eigenvalue of the symmetric 2x2 matrix [[m11, m12], [m12, m22]]."""
    half_tr = 0.5 * (m11 + m22)
    d = 0.5 * (m11 - m22)
    return half_tr - math.sqrt(d * d + m12 * m12)


@njit(cache=True, inline="always")
def invert(m11, m12, m22, lam):
    """(L11, L12, L22) = M^{-1}, or the identity where lambda < LAMBDA_GUARD."""
    det = m11 * m22 - m12 * m12
    if lam < LAMBDA_GUARD or det <= 0.0:
        return 1.0, 0.0, 1.0
    return m22 / det, -m12 / det, m11 / det


@njit(cache=True, inline="always")
def apply(l11, l12, l22, gx, gy):
    """L g: a raw SPH gradient sum g corrected by the (symmetric) renormalisation matrix L."""
    return l11 * gx + l12 * gy, l12 * gx + l22 * gy


@njit(cache=True, parallel=True)
def geometry(x, y, vol, start, nbr, h):
    """Per particle: lambda_i, L_i = (L11, L12, L22) and S_i = sum_j grad_i W_ij V_j.

    Stand-alone version of what the solver's first pass computes, for post-processing
    (free-surface detection, level set) and tests.
    """
    n = x.size
    lam = np.empty(n)
    l11 = np.empty(n)
    l12 = np.empty(n)
    l22 = np.empty(n)
    sx = np.empty(n)
    sy = np.empty(n)
    for i in prange(n):
        a11 = 0.0
        a12 = 0.0
        a22 = 0.0
        gx = 0.0
        gy = 0.0
        for k in range(start[i], start[i + 1]):
            j = nbr[k]
            r, ex, ey, _, dwij = pair(x[i] - x[j], y[i] - y[j], h, False, False)
            if r == 0.0:
                continue
            c11, c12, c22 = pair_moment(r, dwij, ex, ey, vol[j])
            a11 += c11
            a12 += c12
            a22 += c22
            gx += dwij * ex * vol[j]
            gy += dwij * ey * vol[j]
        lm = min_eig(a11, a12, a22)
        lam[i] = lm
        b11, b12, b22 = invert(a11, a12, a22, lm)
        l11[i] = b11
        l12[i] = b12
        l22[i] = b22
        sx[i] = gx
        sy[i] = gy
    return lam, l11, l12, l22, sx, sy
