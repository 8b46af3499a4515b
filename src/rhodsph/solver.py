"""The particle system in motion: neighbour list with a skin, cell reordering, the RK4 stage
right-hand side built from the scheme's passes, shifting, and the divergence guards."""
from __future__ import annotations

import logging
import math

import numpy as np

from . import fields, rhs, schemes
from .energy import Powers
from .fields import (A_P_VISC, B_ACC_X, B_ACC_Y, B_DRHO, B_P_NUM, B_SHIFT_X, B_SHIFT_Y,
                     C_ACC_SIGMA_X, C_ACC_SIGMA_Y, C_P_CORR, C_P_SIGMA, Y_RHO, Y_U, Y_V, Y_X, Y_Y)
from .integrate import RK4, time_step
from .kernel import w_np
from .neighbours import clusters, neighbour_list, sort_order
from .terms import surface_tension as st

log = logging.getLogger(__name__)

SKIN = 0.15  # neighbour-list skin, fraction of R_W
DENSITY_GUARD = 0.5  # the run is unstable once a density leaves [1 - this, 1 + this] rho0 (physics.md §6)
LONE_SPEED_GUARD = 10.0  # ... or a particle with no neighbours moves faster than this times c0

MODEL_CONSTANTS = ("SKIN", "DENSITY_GUARD", "LONE_SPEED_GUARD")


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
        self.Y = np.empty((len(fields.STATE), n))
        for name in fields.STATE.names:
            self.Y[fields.STATE.index(name)] = getattr(case, name)
        self.m = case.m.astype(float).copy()
        self.pid = np.arange(n)
        self.A = np.zeros((n, len(fields.PASS_A)))
        self.B = np.zeros((n, len(fields.PASS_B)))
        self.NRM = np.zeros((n, len(fields.NORMALS)))
        self.C = np.zeros((n, len(fields.PASS_C)))
        self.K = np.empty((len(fields.STATE), n))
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
            order = sort_order(self.Y[Y_X], self.Y[Y_Y], self.rw * (1 + SKIN))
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
        self.start, self.nbr = neighbour_list(Y[Y_X], Y[Y_Y], radius, self._cap())
        self.xb = Y[[Y_X, Y_Y]].copy()
        if self.sigma > 0.0 and st.needs_pieces(self.corr):
            self.label, self.n_pieces = clusters(Y[Y_X], Y[Y_Y], self.start, self.nbr, radius)
            self.strand_piece = st.strand_pieces(self.label, self.n_pieces, self.rw, self.dx)
        else:
            self.strand_piece = np.zeros(self.n, dtype=np.uint8)

    def _cap(self):
        """Buffer width for the one-pass neighbour build: 1.5 x the last maximum count."""
        if getattr(self, "start", None) is None or self.n == 0:
            return 0
        return int(1.5 * np.max(np.diff(self.start))) + 8

    def _displacement(self, Y):
        d = Y[[Y_X, Y_Y]] - self.xb
        return math.sqrt(float(np.max(d[0] * d[0] + d[1] * d[1])))

    # --- one stage ----------------------------------------------------------------------
    def rhs(self, Y, stage):
        if stage > 0 and self._displacement(Y) > 0.5 * SKIN * self.rw:
            # safety net; the step-level check normally prevents it
            self._neighbours(Y)
        x, y, u, v, rho = Y[Y_X], Y[Y_Y], Y[Y_U], Y[Y_V], Y[Y_RHO]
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
        K[Y_X] = u
        K[Y_Y] = v
        K[Y_U] = B[:, B_ACC_X]
        K[Y_V] = B[:, B_ACC_Y]
        K[Y_RHO] = B[:, B_DRHO]
        pw = Powers(P_v=float(np.sum(self.A[:, A_P_VISC])), P_N=float(np.sum(B[:, B_P_NUM])))
        if st_on:
            rhs.normals(B, self.A, self.rw, self.corr, self.NRM)
            rhs.pass_c(x, y, u, v, rho, self.m, vol, self.start, self.nbr, self.h, self.dx, self.sigma,
                       self.c0, self.corr, self.strand_piece, self.A, self.NRM, self.C)
            if self.corr & st.ZERO_NET_FORCE:
                st.remove_net_force(u, v, self.m, vol, self.label, self.n_pieces, self.C)
            K[Y_U] += self.C[:, C_ACC_SIGMA_X]
            K[Y_V] += self.C[:, C_ACC_SIGMA_Y]
            pw.P_sigma = float(np.sum(self.C[:, C_P_SIGMA]))
            pw.P_corr = float(np.sum(self.C[:, C_P_CORR]))
        if sch.shift == rhs.SHIFT_MICHEL:
            K[Y_X] += B[:, B_SHIFT_X]
            K[Y_Y] += B[:, B_SHIFT_Y]
            self.vmax_shift = float(np.sqrt(np.max(B[:, B_SHIFT_X] ** 2 + B[:, B_SHIFT_Y] ** 2)))
        elif sch.shift == rhs.SHIFT_SUN and stage == 0:
            self.sun_shift = B[:, [B_SHIFT_X, B_SHIFT_Y]].T.copy()
        return K, pw

    # --- one step -----------------------------------------------------------------------
    def u_max(self):
        u, v = self.Y[Y_U], self.Y[Y_V]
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
            Y1[Y_X] += self.sun_shift[0]
            Y1[Y_Y] += self.sun_shift[1]
        self.check(Y1, powers)
        self.Y = Y1
        return powers

    def check(self, Y, powers):
        if not np.all(np.isfinite(Y)):
            raise Unstable("non-finite values in the particle state")
        for p in powers:
            if not all(math.isfinite(x) for x in (p.P_v, p.P_N, p.P_sigma, p.P_corr)):
                raise Unstable("non-finite power in the energy budget")
        rho = Y[Y_RHO]
        lo, hi = float(rho.min()), float(rho.max())
        if lo < (1.0 - DENSITY_GUARD) * self.rho0 or hi > (1.0 + DENSITY_GUARD) * self.rho0:
            raise Unstable(f"density left [{1.0 - DENSITY_GUARD:g}, {1.0 + DENSITY_GUARD:g}] rho0 "
                           f"(min {lo:.4g}, max {hi:.4g})")
        counts = np.diff(self.start)
        alone = counts == 0
        if np.any(alone):
            sp = np.sqrt(Y[Y_U][alone] ** 2 + Y[Y_V][alone] ** 2)
            if np.any(sp > LONE_SPEED_GUARD * self.c0):
                raise Unstable(f"a particle with no neighbours moves faster than {LONE_SPEED_GUARD:g} c0")

    # --- the state a checkpoint holds -----------------------------------------------------
    def save_state(self):
        """Arrays that, restored into a Solver of the same case, continue the run bit for bit:
        the state in the solver's particle order, the reordering, the neighbour list and where
        it was built, the connected pieces, and the scalars the next step reads (the largest
        shifting speed of the last stage, the rebuild count). Everything else is recomputed at
        the first stage of the next step."""
        out = {"Y": self.Y, "m": self.m, "pid": self.pid, "start": self.start, "nbr": self.nbr,
               "xb": self.xb, "strand_piece": self.strand_piece,
               "scalars": np.array([self.vmax_shift, float(self.n_rebuilds)])}
        if getattr(self, "label", None) is not None:
            out["label"] = self.label
            out["n_pieces"] = np.array([self.n_pieces])
        return out

    def restore_state(self, arrays):
        """Inverse of save_state (arrays from a checkpoint of this case)."""
        if arrays["Y"].shape != self.Y.shape:
            raise ValueError(f"checkpoint state has shape {arrays['Y'].shape}, this case {self.Y.shape}")
        self.Y = np.ascontiguousarray(arrays["Y"], dtype=float)
        self.m = np.array(arrays["m"], dtype=float)
        self.pid = np.array(arrays["pid"])
        self.start = np.array(arrays["start"])
        self.nbr = np.array(arrays["nbr"])
        self.xb = np.array(arrays["xb"])
        self.strand_piece = np.array(arrays["strand_piece"])
        if "label" in arrays:
            self.label = np.array(arrays["label"])
            self.n_pieces = int(arrays["n_pieces"][0])
        self.vmax_shift = float(arrays["scalars"][0])
        self.n_rebuilds = int(arrays["scalars"][1])

    # --- views in the original particle order -----------------------------------------
    def _inverse(self):
        inv = np.empty(self.n, dtype=np.int64)
        inv[self.pid] = np.arange(self.n)
        return inv

    def state(self):
        """(Y, m) in the original particle order (rows of Y: fields.STATE)."""
        inv = self._inverse()
        return self.Y[:, inv], self.m[inv]

    def field(self, name):
        """A per-particle field by its name in :mod:`rhodsph.fields` (state or pass workspace, as
        left by the last stage evaluated), in the original particle order."""
        if name not in fields.BY_NAME:
            raise KeyError(f"no solver field {name!r}; fields: {', '.join(fields.BY_NAME)}")
        ws, k = fields.BY_NAME[name]
        arrays = {fields.STATE: self.Y.T, fields.PASS_A: self.A, fields.PASS_B: self.B,
                  fields.NORMALS: self.NRM, fields.PASS_C: self.C}
        return arrays[ws][self._inverse(), k].copy()
