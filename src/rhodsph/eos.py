"""Linear equation of state and the compressible energy it stores [std, physics.md §1, §5].

p = c0^2 (rho - rho0);   e(rho) = int_{rho0}^{rho} p(s)/s^2 ds = c0^2 [ln(rho/rho0) + rho0/rho - 1]
so that E_C = sum_i m_i e(rho_i) and de/drho = p/rho^2 [derived from paper Eq. 5].
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True, inline="always")
def pressure(rho, rho0, c0):
    return c0 * c0 * (rho - rho0)


@njit(cache=True, inline="always")
def density(p, rho0, c0):
    """Inverse of ``pressure``."""
    return rho0 + p / (c0 * c0)


def compressible_energy(m, rho, rho0, c0):
    """E_C = sum_i m_i c0^2 [ln(rho_i/rho0) + rho0/rho_i - 1] (>= 0, zero at rest density)."""
    r = np.asarray(rho, dtype=float) / rho0
    return float(np.sum(m * c0 * c0 * _energy_shape(r)))


@njit(cache=True)
def _energy_shape(r):
    """ln r + 1/r - 1 per particle, the logarithm from the C library: numpy's ``log`` may pick a
    SIMD implementation by the CPU it runs on (it has one for AVX-512F), which would make the E_C
    series depend on the machine."""
    out = np.empty(r.size)
    for i in range(r.size):
        out[i] = math.log(r[i]) + 1.0 / r[i] - 1.0
    return out
