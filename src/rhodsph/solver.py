"""The particle system in motion: neighbour list with a skin, cell reordering, the RK4 stage
right-hand side built from the scheme's passes, shifting, and the divergence guards."""
from __future__ import annotations

import logging
import math

import numpy as np

from . import rhs, schemes
from .integrate import RK4, time_step
from .energy import Powers
from .kernel import w_np
from .neighbours import clusters, neighbour_list, sort_order
from .terms import surface_tension as st

log = logging.getLogger(__name__)

SKIN = 0.15  # neighbour-list skin, fraction of R_W


class Unstable(RuntimeError):
    """Raised inside the step when a divergence guard trips; the step is rejected."""


class Solver:
    def __init__(self, case):
        o = case.options
        self.case = case
        self.o = o
        self.scheme = schemes.build(o)
        self.dx = case.dx
        self.rw = o["kernel_ratio"] * case.dx
        self.h = 0.5 * self.rw
        self.c0 = o["c0"]
        self.rho0 = o["rho0"]
        self.mu = case.mu
        self.nu = self.mu / self.rho0
        self.sigma = case.sigma
        self.wdx = float(w_np(case.dx, self.h))
        self.corr = st.mask(o["csf_corrections"])
        n = case.n
        self.n = n
        self.Y = np.empty((5, n))
        self.Y[0] = case.x
        self.Y[1] = case.y
        self.Y[2] = case.u
        self.Y[3] = case.v
        self.Y[4] = case.rho
        self.m = case.m.astype(float).copy()
        self.pid = np.arange(n)
        self.A = np.zeros((n, len(rhs.A_FIELDS)))
        self.B = np.zeros((n, len(rhs.B_FIELDS)))
        self.NRM = np.zeros((n, 3))
        self.C = np.zeros((n, len(rhs.C_FIELDS)))
        self.K = np.empty((5, n))
        self._vol = np.empty(n)
        self.rk = RK4(n)
        self.xb = None
        self.sun_shift = None
        self.vmax_shift = 0.0
        self.n_rebuilds = 0
        self.rebuild(reorder=True)

    # --- neighbours -------------------------------------------------------------------
    def rebuild(self, reorder):
        if reorder:
            order = sort_order(self.Y[0], self.Y[1], self.rw * (1 + SKIN))
            self.Y = np.ascontiguousarray(self.Y[:, order])
            self.m = self.m[order]
            self.pid = self.pid[order]
        self._neighbours(self.Y)
        self.n_rebuilds += 1

    def _neighbours(self, Y):
        """Neighbour list with the skin, and the connected pieces of fluid for "zero-net-force".

        The pieces are labelled with the same radius R_W (1 + skin): until the next rebuild no
        pair can come closer than R_W that was not within it here, so each labelled piece is a
        union of the pieces that interact during the next stages (the identity it enforces,
        sum F_sigma = 0, holds on a union too)."""
        radius = self.rw * (1 + SKIN)
        self.start, self.nbr = neighbour_list(Y[0], Y[1], radius, self._cap())
        self.xb = Y[:2].copy()
        if self.sigma > 0.0 and self.corr & (st.ZERO_NET_FORCE | st.STRAND_TENSION):
            self.label, self.n_pieces = clusters(Y[0], Y[1], self.start, self.nbr, radius)
            size = np.bincount(self.label, minlength=self.n_pieces)[self.label]
            # "strand-tension" only on pieces larger than one kernel support (pi (R_W/dx)^2
            # particles): a sub-kernel droplet is all tips, and pulling them at each other only
            # rattles it (measured: 10-20 particles, E_tot drifting ~2e-3 E_K(0) over t = 10-20)
            self.strand_piece = (size >= math.pi * (self.rw / self.dx) ** 2).astype(np.uint8)
        else:
            self.strand_piece = np.zeros(self.n, dtype=np.uint8)

    def _cap(self):
        """Buffer width for the one-pass neighbour build: 1.5 x the last maximum count."""
        if getattr(self, "start", None) is None or self.n == 0:
            return 0
        return int(1.5 * np.max(np.diff(self.start))) + 8

    def _displacement(self, Y):
        d = Y[:2] - self.xb
        return math.sqrt(float(np.max(d[0] * d[0] + d[1] * d[1])))

    # --- one stage ----------------------------------------------------------------------
    def rhs(self, Y, stage):
        if stage > 0 and self._displacement(Y) > 0.5 * SKIN * self.rw:
            # safety net; the step-level check normally prevents it
            self._neighbours(Y)
        x, y, u, v, rho = Y
        sch = self.scheme
        vol = np.divide(self.m, rho, out=self._vol)
        rhs.pass_a(x, y, u, v, rho, self.m, vol, self.start, self.nbr, self.h, self.wdx, self.mu,
                   sch.need_grad_rho, sch.need_grad_u, sch.shift, self.A)
        if sch.shift == rhs.SHIFT_SUN:
            coef = self.o["cfl"] * (self._umax / self.c0) * (2 * self.h) ** 2
        else:
            coef = (self.rw / self.dx) ** 3
        shift_kind = sch.shift if (sch.shift != rhs.SHIFT_SUN or stage == 0) else rhs.SHIFT_NONE
        st_on = self.sigma > 0.0
        rhs.pass_b(x, y, u, v, rho, self.m, vol, self.start, self.nbr, self.h, self.dx, self.rho0,
                   self.c0, self.o["delta"], sch.diffusion, sch.tensile_control, sch.limiter,
                   shift_kind, coef, st_on, self.A, self.B)
        K = self.K
        B = self.B
        K[0] = u
        K[1] = v
        K[2] = B[:, 0]
        K[3] = B[:, 1]
        K[4] = B[:, 2]
        pw = Powers(P_v=float(np.sum(self.A[:, 15])), P_N=float(np.sum(B[:, 3])))
        if st_on:
            rhs.normals(B, self.A, self.rw, self.corr, self.NRM)
            rhs.pass_c(x, y, u, v, rho, self.m, vol, self.start, self.nbr, self.h, self.dx, self.sigma,
                       self.c0, self.corr, self.strand_piece, self.A, self.NRM, self.C)
            if self.corr & st.ZERO_NET_FORCE:
                rhs.remove_net_force(u, v, self.m, vol, self.label, self.n_pieces, self.C)
            K[2] += self.C[:, 0]
            K[3] += self.C[:, 1]
            pw.P_sigma = float(np.sum(self.C[:, 2]))
        if sch.shift == rhs.SHIFT_MICHEL:
            K[0] += B[:, 4]
            K[1] += B[:, 5]
            self.vmax_shift = float(np.sqrt(np.max(B[:, 4] ** 2 + B[:, 5] ** 2)))
        elif sch.shift == rhs.SHIFT_SUN and stage == 0:
            self.sun_shift = B[:, 4:6].T.copy()
        return K, pw

    # --- one step -----------------------------------------------------------------------
    def u_max(self):
        u, v = self.Y[2], self.Y[3]
        return math.sqrt(float(np.max(u * u + v * v)))

    def dt(self):
        self._umax = self.u_max()
        return time_step(self.h, self.c0, self._umax, self.o["cfl"], self.nu, self.sigma, self.rho0)

    def step(self, dt):
        """Advance by dt. Returns the stage-1 powers and the list of stage powers.

        Raises Unstable (state untouched) if a guard trips.
        """
        vmax = self._umax + self.vmax_shift
        if self._displacement(self.Y) + 1.5 * vmax * dt > 0.5 * SKIN * self.rw:
            self.rebuild(reorder=True)
        Y1, powers = self.rk.step(self.Y, dt, self.rhs)
        if self.sun_shift is not None and self.scheme.shift == rhs.SHIFT_SUN:
            Y1[0] += self.sun_shift[0]
            Y1[1] += self.sun_shift[1]
        self.check(Y1, powers)
        self.Y = Y1
        return powers

    def check(self, Y, powers):
        if not np.all(np.isfinite(Y)):
            raise Unstable("non-finite values in the particle state")
        for p in powers:
            if not (math.isfinite(p.P_v) and math.isfinite(p.P_N) and math.isfinite(p.P_sigma)):
                raise Unstable("non-finite power in the energy budget")
        rho = Y[4]
        lo, hi = float(rho.min()), float(rho.max())
        if lo < 0.5 * self.rho0 or hi > 1.5 * self.rho0:
            raise Unstable(f"density left [0.5, 1.5] rho0 (min {lo:.4g}, max {hi:.4g})")
        counts = np.diff(self.start)
        alone = counts == 0
        if np.any(alone):
            sp = np.sqrt(Y[2][alone] ** 2 + Y[3][alone] ** 2)
            if np.any(sp > 10 * self.c0):
                raise Unstable("a particle with no neighbours moves faster than 10 c0")

    # --- views in the original particle order -----------------------------------------
    def state(self):
        inv = np.empty(self.n, dtype=np.int64)
        inv[self.pid] = np.arange(self.n)
        Y = self.Y[:, inv]
        return Y, self.m[inv]
