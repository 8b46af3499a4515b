"""Wendland C2 kernel in 2D [std, physics.md §1].

W(q) = 7/(4 pi h^2) (1 - q/2)^4 (1 + 2q),  q = r/h <= 2, support R_W = 2h.

The solver uses h = R_W/2 with R_W = kernel_ratio * dx (default 4 dx, so h = 2 dx).
``w`` and ``dw`` are numba functions meant to be called from inside the pair loops;
``w_np`` is the vectorised numpy twin for post-processing and tests.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

ALPHA_2D = 7.0 / (4.0 * math.pi)  # Wendland C2 normalisation in 2D

MODEL_CONSTANTS = ("ALPHA_2D",)


@njit(cache=True, inline="always")
def w(r, h):
    """Kernel value W(r) for support 2h."""
    q = r / h
    if q >= 2.0:
        return 0.0
    a = 1.0 - 0.5 * q
    return ALPHA_2D / (h * h) * a * a * a * a * (1.0 + 2.0 * q)


@njit(cache=True, inline="always")
def dw(r, h):
    """Radial derivative dW/dr (<= 0). The gradient is dW/dr * x_ij / r."""
    q = r / h
    if q >= 2.0:
        return 0.0
    a = 1.0 - 0.5 * q
    # d/dq[(1-q/2)^4 (1+2q)] = -5 q (1-q/2)^3
    return -5.0 * ALPHA_2D / (h * h * h) * q * a * a * a


@njit(cache=True, inline="always")
def _w_dw_inside(q, h):
    """(W, dW/dr) at q = r/h <= 2, without a branch; (1 - q/2) is clamped at 0 so that a q past 2
    by rounding gives 0."""
    a = max(1.0 - 0.5 * q, 0.0)
    a3 = a * a * a
    c = ALPHA_2D / (h * h)
    return c * a3 * a * (1.0 + 2.0 * q), -5.0 * c / h * q * a3


@njit(cache=True, inline="always")
def w_dw(r, h):
    """(W(r), dW/dr) together, sharing the powers of (1 - q/2)."""
    q = r / h
    if q >= 2.0:
        return 0.0, 0.0
    return _w_dw_inside(q, h)


@njit(cache=True, inline="always")
def pair(xij, yij, h, need_w, by_reciprocal):
    """Geometry and kernel of the pair (i, j) with x_i - x_j = (xij, yij), for every pair loop.

    Returns (r, ex, ey, W, dW/dr) with e = x_ij/r, so grad_i W_ij = dW/dr * e. r = 0 marks a pair
    that carries no term: outside the support 2h, or coincident (two spray particles on top of one
    another have no direction). W is computed only where ``need_w`` (else 0), since most passes
    need the gradient only. ``by_reciprocal`` normalises e with one division and two products
    (the first pass) instead of two divisions (the others); the two round differently in the
    last bit, and each pass keeps the one its results were established with.
    """
    rw = 2.0 * h
    r2 = xij * xij + yij * yij
    if r2 >= rw * rw or r2 == 0.0:
        return 0.0, 0.0, 0.0, 0.0, 0.0
    r = math.sqrt(r2)
    if by_reciprocal:
        ir = 1.0 / r
        ex = xij * ir
        ey = yij * ir
    else:
        ex = xij / r
        ey = yij / r
    if need_w:
        wij, dwij = w_dw(r, h)
    else:
        wij = 0.0
        dwij = dw(r, h)
    return r, ex, ey, wij, dwij


@njit(cache=True, inline="always")
def pair_in_support(xij, yij, h):
    """:func:`pair` (with W, by reciprocal) for a pair known to lie inside the support, without a
    branch: the pair loops that call it then compile to vector code (docs/performance.md). A
    coincident pair (r = 0) still gives r = e = W = dW/dr = 0, through selects instead of an
    early return; q <= 2 up to rounding, and (1 - q/2) is clamped at 0 for that last bit."""
    r2 = xij * xij + yij * yij
    r = math.sqrt(r2)
    coincident = r2 == 0.0
    ir = 1.0 / (1.0 if coincident else r)
    ex = xij * ir
    ey = yij * ir
    wij, dwij = _w_dw_inside(r / h, h)
    wij = 0.0 if coincident else wij
    return r, ex, ey, wij, dwij


def w_np(r, h):
    """Vectorised W(r) (numpy)."""
    q = np.asarray(r, dtype=float) / h
    a = np.clip(1.0 - 0.5 * q, 0.0, None)
    return ALPHA_2D / (h * h) * a**4 * (1.0 + 2.0 * q)


def dw_np(r, h):
    """Vectorised dW/dr (numpy)."""
    q = np.asarray(r, dtype=float) / h
    a = np.clip(1.0 - 0.5 * q, 0.0, None)
    return -5.0 * ALPHA_2D / h**3 * q * a**3
