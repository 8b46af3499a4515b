"""Classical RK4 [std, physics.md §6] with its coefficient table, and the time-step limits.

The state is one (5, n) array Y = [x, y, u, v, rho]; ``rhs(Y, stage)`` returns (dY/dt, the
stage's powers). Positions advance with dx/dt = u + du_shift where the scheme has a shifting
velocity (Michel); a per-step shifting displacement (Sun) is applied by the caller after the step.
"""
from __future__ import annotations

import math

import numpy as np


class RK4:
    c = (0.0, 0.5, 0.5, 1.0)
    a = (0.0, 0.5, 0.5, 1.0)  # stage k starts from Y0 + a_k dt K_{k-1}
    b = (1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0)

    def __init__(self, n):
        self.Ys = np.empty((5, n))
        self.acc = np.empty((5, n))

    def step(self, Y0, dt, rhs):
        """Advance Y0 by dt; returns (Y1, [powers per stage])."""
        powers = []
        self.acc[:] = 0.0
        K = None
        for k in range(4):
            if k == 0:
                Ys = Y0
            else:
                np.multiply(K, self.a[k] * dt, out=self.Ys)
                self.Ys += Y0
                Ys = self.Ys
            K, pw = rhs(Ys, k)
            powers.append(pw)
            self.acc += self.b[k] * K
        return Y0 + dt * self.acc, powers


VISCOUS_DT = 0.125  # dt <= VISCOUS_DT h^2/nu [std]
CAPILLARY_DT = 0.25  # dt <= CAPILLARY_DT sqrt(rho0 h^3/(2 pi sigma)) [std; Brackbill's limit with h]

MODEL_CONSTANTS = ("VISCOUS_DT", "CAPILLARY_DT")


def time_step(h, c0, u_max, cfl, nu, sigma, rho0):
    """dt = min(CFL h/(c0 + U_max), VISCOUS_DT h^2/nu, CAPILLARY_DT sqrt(rho0 h^3/(2 pi sigma)))."""
    dt = cfl * h / (c0 + u_max)
    if nu > 0.0:
        dt = min(dt, VISCOUS_DT * h * h / nu)
    if sigma > 0.0:
        dt = min(dt, CAPILLARY_DT * math.sqrt(rho0 * h ** 3 / (2.0 * math.pi * sigma)))
    return dt
