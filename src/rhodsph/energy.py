"""Energy accounting [paper Eqs. 5, 6, 8; physics.md §5].

E_K = sum m |u|^2/2,  E_C = sum m e(rho) (see eos),  P_sigma = sum F^sigma.u (the CSF force of paper
Eq. 4, with the corrections that change how n and kappa are computed),  P_corr = the power of the
forces added to it (strand pull, net-force removal, balanced),  P_v = sum F^mu.u,
P_N = what the scheme adds to the exactly conservative centred pressure/continuity pair
(diffusion, Riemann dissipation, tensile control) computed from its own terms in rhs.pass_b,
P_diss = P_v + P_N,  Q_diss = int P_diss dt,  W_sigma = int P_sigma dt, W_corr = int P_corr dt (same
RK weights as the state),  E_tot = E_K + E_C - Q_diss - W_sigma - W_corr, constant up to
time-integration error. W_sigma is what the paper compares with the level set's E_sigma0 - E_sigma.

Per-particle powers are summed here, outside the parallel loops (deterministic order).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .eos import compressible_energy


def kinetic_energy(m, u, v):
    return float(0.5 * np.sum(m * (u * u + v * v)))


@dataclass
class Powers:
    P_v: float = 0.0
    P_N: float = 0.0
    P_sigma: float = 0.0
    P_corr: float = 0.0

    @property
    def P_diss(self):
        return self.P_v + self.P_N


@dataclass
class Budget:
    """The time integrals Q_diss, W_sigma and W_corr, advanced with the integrator's weights."""

    Q_diss: float = 0.0
    W_sigma: float = 0.0
    W_corr: float = 0.0

    def advance(self, dt, weights, stage_powers):
        self.Q_diss += dt * sum(b * p.P_diss for b, p in zip(weights, stage_powers))
        self.W_sigma += dt * sum(b * p.P_sigma for b, p in zip(weights, stage_powers))
        self.W_corr += dt * sum(b * p.P_corr for b, p in zip(weights, stage_powers))


def row(t, dt, m, u, v, rho, rho0, c0, powers, budget):
    """One row of the energy time series (dict of floats)."""
    ek = kinetic_energy(m, u, v)
    ec = compressible_energy(m, rho, rho0, c0)
    r = {"t": t, "dt": dt, "E_K": ek, "E_C": ec, "Q_diss": budget.Q_diss, "W_sigma": budget.W_sigma,
         "W_corr": budget.W_corr,
         "E_tot": ek + ec - budget.Q_diss - budget.W_sigma - budget.W_corr}
    set_powers(r, powers)
    return r


def set_powers(r, p):
    """Put the powers ``p`` (of the state the row was taken at) into row ``r``."""
    r["P_sigma"], r["P_corr"], r["P_v"], r["P_N"], r["P_diss"] = p.P_sigma, p.P_corr, p.P_v, p.P_N, p.P_diss
