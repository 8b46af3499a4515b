"""The particle system in motion: neighbour list with a skin, cell reordering, the RK4 stage
right-hand side built from the scheme's passes, shifting, and the divergence guards."""
from __future__ import annotations

import logging
import math

import numpy as np

from . import fields, rhs, schemes
from .energy import Powers
from .fields import (A_P_VISC, A_THREAD, B_ACC_X, B_ACC_Y, B_DRHO, B_P_NUM, B_SHIFT_X, B_SHIFT_Y,
                     C_ACC_SIGMA_X, C_ACC_SIGMA_Y, C_P_CORR, C_P_SIGMA, Y_RHO, Y_U, Y_V, Y_X, Y_Y)
from .integrate import RK4, acoustic_limit, time_step
from .kernel import w_np
from .terms import riemann
from .neighbours import clusters, neighbour_list, sort_order
from .options import IMAGES
from .terms import surface_tension as st

log = logging.getLogger(__name__)

SKIN = 0.15  # neighbour-list skin, fraction of R_W
DENSITY_GUARD = 0.5  # the run is unstable once a density leaves [1 - this, 1 + this] rho0 (physics.md §6)
LONE_SPEED_GUARD = 10.0  # ... or a particle with no neighbours moves faster than this times c0
# ... or E_tot has moved by more than this share of the energy the scene holds at t = 0 (E_K + E_C +
# E_sigma0; rhodsph.simulate checks it): the worst closure of a study run is ~1e-3 of it, and an
# oscillating drop at N = 10 run at 1.2x its linear time-step limit crosses it ~0.15 R/U_ref before its
# density leaves the guard, or, with other snapshot times, reaches 50x the scene's energy by t = 1.5
# with every density inside the guard (physics.md §6)
ENERGY_GUARD = 0.1

MODEL_CONSTANTS = ("SKIN", "DENSITY_GUARD", "LONE_SPEED_GUARD", "ENERGY_GUARD")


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
        self.ale = o["ale"]  # the quasi-Lagrangian terms of the shifting velocity (rhs.pass_ale)
        n = case.n
        self.n = n
        self.Y = np.empty((len(fields.STATE), n))
        for name in fields.STATE.names:
            self.Y[fields.STATE.index(name)] = getattr(case, name)
        self.m = case.m.astype(float).copy()
        self.pid = np.arange(n)
        # symmetry: the modelled particles come first in every workspace, their mirror ghosts
        # (within R_W (1 + skin) of a mirror, chosen at each neighbour rebuild) after them; the
        # passes compute the modelled rows and the ghost rows are signed copies (fields parity)
        self.images = IMAGES[o["symmetry"]]
        self.multiplicity = 1 + len(self.images)
        self._signs = {ws.prefix: np.array([ws.signs(mx, my) for mx, my in self.images], dtype=float)
                       for ws in (fields.STATE, fields.PASS_A, fields.NORMALS, fields.PASS_C)}
        self.ghost_src = np.zeros(0, dtype=np.int64)
        self.ghost_img = np.zeros(0, dtype=np.int64)
        self._allocate(n)
        self.K = np.empty((len(fields.STATE), n))
        self.rk = RK4(n)
        self.xb = None
        self.sun_shift = None
        self.vmax_shift = 0.0
        self.n_rebuilds = 0
        self.rebuild(reorder=True)
        self.c0_dt_over_h_max = acoustic_limit(o["scheme"], o["kernel_ratio"], o["delta"], o["riemann_beta"])
        self._dt = self.dt()  # the step the stages belong to (step() sets it)

    # --- workspaces and mirror ghosts ------------------------------------------------------
    def _allocate(self, n_ext):
        """Workspaces for the modelled particles and n_ext - n ghosts."""
        if getattr(self, "A", None) is not None and self.A.shape[0] == n_ext:
            return
        self.A = np.zeros((n_ext, len(fields.PASS_A)))
        self.B = np.zeros((n_ext, len(fields.PASS_B)))
        self.NRM = np.zeros((n_ext, len(fields.NORMALS)))
        self.C = np.zeros((n_ext, len(fields.PASS_C)))
        self._vol = np.empty(n_ext)
        self._Ye = np.empty((len(fields.STATE), n_ext))

    def _choose_ghosts(self, Y):
        """The ghosts until the next rebuild: every modelled particle within R_W (1 + skin) of a
        mirror (of both mirrors, for the corner image), so that no pair within R_W is missed
        while particles move less than the skin allows."""
        band = self.rw * (1 + SKIN)
        src, img = [], []
        for k, (mx, my) in enumerate(self.images):
            near = np.ones(self.n, dtype=bool)
            if mx:
                near &= Y[Y_X] < band
            if my:
                near &= Y[Y_Y] < band
            idx = np.nonzero(near)[0]
            src.append(idx)
            img.append(np.full(idx.size, k, dtype=np.int64))
        self._set_ghosts(np.concatenate(src), np.concatenate(img))  # called only with images

    def _set_ghosts(self, src, img):
        self.ghost_src, self.ghost_img = src, img
        self._allocate(self.n + src.size)
        self._ghost_signs = {k: s[img] for k, s in self._signs.items()}  # (ghost, field)
        self.m_ext = np.concatenate([self.m, self.m[src]]) if self.images else self.m

    def _extend(self, Y):
        """The state of the modelled particles and their ghosts (Y itself without symmetry)."""
        if not self.images:
            return Y
        n = self.n
        Ye = self._Ye
        Ye[:, :n] = Y
        Ye[:, n:] = Y[:, self.ghost_src] * self._ghost_signs["Y"].T
        return Ye

    def _mirror(self, ws, prefix, column=None):
        """Fill the ghost rows of a workspace (or of its one ``column``) from their sources, with
        the fields' parities."""
        if self.images:
            if column is None:
                ws[self.n:] = ws[self.ghost_src] * self._ghost_signs[prefix]
            else:
                ws[self.n:, column] = ws[self.ghost_src, column] * self._ghost_signs[prefix][:, column]

    def _reflect(self, Y):
        """A modelled particle that crossed a mirror swaps places with its image (x -> -x,
        u -> -u): the whole scene is unchanged, and modelled particles stay on their side, where
        the ghost band holds every image they can meet (a particle deep on the far side would
        miss the images of particles beyond the band)."""
        for row, vel, on in ((Y_X, Y_U, any(mx for mx, _ in self.images)), (Y_Y, Y_V, any(my for _, my in self.images))):
            if on:
                far = Y[row] < 0.0
                Y[row, far] = -Y[row, far]
                Y[vel, far] = -Y[vel, far]

    def _piece_images(self, label, n_pieces):
        """Per piece: which net-force components its mirror images cancel (keep 0) and how many
        copies of it make the whole piece. A piece joined to its own ghost across a mirror is
        joined to its image: across x = 0 its whole has no net x force, across both none."""
        keep = np.ones((n_pieces, 2))
        if not self.images:
            return keep, None
        n = self.n
        gl = label[n:]
        joined = gl == label[self.ghost_src]
        flags = np.zeros((n_pieces, len(self.images)), dtype=bool)
        flags[gl[joined], self.ghost_img[joined]] = True
        flips = np.array(self.images, dtype=bool)  # (image, (flips x, flips y))
        keep[:, 0] = ~np.any(flags & flips[:, 0], axis=1)
        keep[:, 1] = ~np.any(flags & flips[:, 1], axis=1)
        count = flags.sum(axis=1)
        copies = np.where(count == 0, 1, np.where(count == 1, 2, 4))  # two images imply the third
        return keep, copies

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
        """Neighbour list with the skin, and the connected pieces of fluid for "zero-net-force",
        "strand-tension" and riemann_beta c0-band-thread (a thread particle's speed is taken
        relative to its piece).

        The pieces are labelled with the same radius R_W (1 + skin): until the next rebuild no
        pair can come closer than R_W that was not within it here, so each labelled piece is a
        union of the pieces that interact during the next stages (the identity it enforces,
        sum F_sigma = 0, holds on a union too)."""
        radius = self.rw * (1 + SKIN)
        if self.images:
            self._choose_ghosts(Y)
        else:
            self.m_ext = self.m
        Ye = self._extend(Y)
        self._set_list(*neighbour_list(Ye[Y_X], Ye[Y_Y], radius, self._cap()))
        self.xb = Y[[Y_X, Y_Y]].copy()
        if (self.sigma > 0.0 and st.needs_pieces(self.corr)) or self.scheme.beta == riemann.BETA_C0_BAND_THREAD:
            label, self.n_pieces = clusters(Ye[Y_X], Ye[Y_Y], self.start, self.nbr, radius)
            self.label = label[:self.n]
            self.piece_keep, copies = self._piece_images(label, self.n_pieces)
            self.strand_piece = st.strand_pieces(self.label, self.n_pieces, self.rw, self.dx, copies)
        else:
            self.strand_piece = np.zeros(self.n, dtype=np.uint8)

    def _set_list(self, start, nbr):
        """The neighbour list with the skin, and room for the part of it inside the support that
        each stage's first pass sorts out (rhs.pass_a: nbr_in[start[i]:stop_in[i]])."""
        self.start, self.nbr = start, nbr
        self.nbr_in = np.empty_like(nbr)
        self.stop_in = np.empty(start.size - 1, dtype=np.int64)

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
        n = self.n
        Ye = self._extend(Y)
        x, y, u, v, rho = Ye[Y_X], Ye[Y_Y], Ye[Y_U], Ye[Y_V], Ye[Y_RHO]
        sch = self.scheme
        m = self.m_ext
        vol = np.divide(m, rho, out=self._vol)
        rhs.pass_a(x, y, u, v, rho, m, vol, self.start, self.nbr, self.h, self.wdx, self.mu,
                   sch.need_grad_rho, sch.need_grad_u, sch.shift, n, self.A, self.nbr_in, self.stop_in)
        self._mirror(self.A, "A")
        if sch.beta == riemann.BETA_C0_BAND_THREAD:  # from the mirrored fields, then to the ghosts
            rel2 = rhs.piece_relative_speed2(u[:n], v[:n], m[:n], self.label, self.n_pieces, self.piece_keep)
            rhs.thread_flags(x, y, self.A, self.start, self.stop_in, self.nbr_in, rel2,
                             (riemann.THREAD_MACH * self.c0) ** 2, n)
            self._mirror(self.A, "A", A_THREAD)
        if sch.shift == rhs.SHIFT_SUN:
            # Sun's CFL Ma (2h)^2 with the step actually taken: (c0 dt/h)(U_max/c0)(2h)^2
            coef = (self._dt / self.h) * self._umax * (2 * self.h) ** 2
        else:
            coef = (self.rw / self.dx) ** 3
        shift_kind = sch.shift if (sch.shift != rhs.SHIFT_SUN or stage == 0) else rhs.SHIFT_NONE
        st_on = self.sigma > 0.0
        rhs.pass_b(x, y, u, v, rho, m, vol, self.start, self.stop_in, self.nbr_in, self.h, self.dx, self.rho0,
                   self.c0, self.o["delta"], sch.diffusion, sch.tensile_control, sch.limiter, sch.beta,
                   shift_kind, coef, st_on, self.A, n, self.B)
        K = self.K
        A, B, C = self.A[:n], self.B[:n], self.C[:n]  # the modelled particles' rows
        K[Y_X] = u[:n]
        K[Y_Y] = v[:n]
        K[Y_U] = B[:, B_ACC_X]
        K[Y_V] = B[:, B_ACC_Y]
        K[Y_RHO] = B[:, B_DRHO]
        pw = Powers(P_v=float(np.sum(A[:, A_P_VISC])), P_N=float(np.sum(B[:, B_P_NUM])))
        if self.ale and sch.shift != rhs.SHIFT_NONE:
            pw.P_N += self._ale(Ye, m, vol, stage)
        if st_on:
            rhs.normals(self.B, self.A, self.rw, self.corr, n, self.NRM)
            self._mirror(self.NRM, "N")
            rhs.pass_c(x, y, u, v, rho, m, vol, self.start, self.stop_in, self.nbr_in, self.h, self.dx, self.sigma,
                       self.rho0, self.c0, self.corr, self.strand_piece, self.A, self.NRM, n, self.C)
            if self.corr & st.SPREAD_FORCE:
                rhs.spread_weights(x, y, vol, self.start, self.stop_in, self.nbr_in, self.h, n, self.C)
                self._mirror(self.C, "C")
                rhs.spread(x, y, u, v, m, vol, self.start, self.stop_in, self.nbr_in, self.h, n, self.C)
            if self.corr & st.ZERO_NET_FORCE:
                st.remove_net_force(u[:n], v[:n], m[:n], vol[:n], self.label, self.n_pieces, self.piece_keep, C)
            K[Y_U] += C[:, C_ACC_SIGMA_X]
            K[Y_V] += C[:, C_ACC_SIGMA_Y]
            pw.P_sigma = float(np.sum(C[:, C_P_SIGMA]))
            pw.P_corr = float(np.sum(C[:, C_P_CORR]))
        if self.multiplicity > 1:  # the powers of the whole scene: the images contribute alike
            for name in ("P_v", "P_N", "P_sigma", "P_corr"):
                setattr(pw, name, self.multiplicity * getattr(pw, name))
        if sch.shift == rhs.SHIFT_MICHEL:
            K[Y_X] += B[:, B_SHIFT_X]
            K[Y_Y] += B[:, B_SHIFT_Y]
            self.vmax_shift = float(np.sqrt(np.max(B[:, B_SHIFT_X] ** 2 + B[:, B_SHIFT_Y] ** 2)))
        elif sch.shift == rhs.SHIFT_SUN and stage == 0:
            self.sun_shift = B[:, [B_SHIFT_X, B_SHIFT_Y]].T.copy()
        return K, pw

    def _ale(self, Ye, m, vol, stage):
        """Add the quasi-Lagrangian terms of the shifting velocity to K (rhs.pass_ale) and return
        their power. The shifting velocity is Michel's of this stage, or Sun's displacement of
        this step (stage 0's) over the step; the ghosts' is their sources' with the x/y parity."""
        n = self.n
        if self.scheme.shift == rhs.SHIFT_MICHEL:
            du = self.B[:n, [B_SHIFT_X, B_SHIFT_Y]].T
        elif stage == 0:
            du = self.B[:n, [B_SHIFT_X, B_SHIFT_Y]].T / self._dt
        else:
            du = self.sun_shift / self._dt
        if self.images:
            g = self._ghost_signs["Y"]
            du = np.concatenate([du, du[:, self.ghost_src] * g[:, [Y_X, Y_Y]].T], axis=1)
        du = np.ascontiguousarray(du)
        n_ext = du.shape[1]
        acc_x, acc_y, drho, power = (np.empty(n_ext) for _ in range(4))
        rhs.pass_ale(Ye[Y_X], Ye[Y_Y], Ye[Y_U], Ye[Y_V], Ye[Y_RHO], m, vol, self.start, self.stop_in, self.nbr_in,
                     self.h, du[0], du[1], self.rho0, self.c0, n, acc_x, acc_y, drho, power)
        K = self.K
        K[Y_U] += acc_x[:n]
        K[Y_V] += acc_y[:n]
        K[Y_RHO] += drho[:n]
        return float(np.sum(power[:n]))

    # --- one step -----------------------------------------------------------------------
    def u_max(self):
        u, v = self.Y[Y_U], self.Y[Y_V]
        return math.sqrt(float(np.max(u * u + v * v)))

    def dt(self):
        self._umax = self.u_max()
        return time_step(self.h, self.c0, self._umax, self.o["cfl"], self.nu, self.sigma, self.rho0,
                         self.c0_dt_over_h_max)

    def step(self, dt, accept=None):
        """Advance by dt. Returns the list of stage powers.

        Raises Unstable (state untouched) if a guard trips: the solver's own (``check``), or
        ``accept(Y1, powers)``, the caller's check of the new state before it is taken.
        """
        self._dt = dt
        vmax = self._umax + self.vmax_shift
        if self._displacement(self.Y) + 1.5 * vmax * dt > 0.5 * SKIN * self.rw:
            self.rebuild(reorder=True)
        Y1, powers = self.rk.step(self.Y, dt, self.rhs)
        if self.sun_shift is not None and self.scheme.shift == rhs.SHIFT_SUN:
            Y1[Y_X] += self.sun_shift[0]
            Y1[Y_Y] += self.sun_shift[1]
        if self.images:
            self._reflect(Y1)
        self.check(Y1, powers)
        if accept is not None:
            accept(Y1, powers)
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
        counts = np.diff(self.start)[: self.n]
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
               "xb": self.xb, "strand_piece": self.strand_piece, "ghost_src": self.ghost_src,
               "ghost_img": self.ghost_img, "scalars": np.array([self.vmax_shift, float(self.n_rebuilds)])}
        if getattr(self, "label", None) is not None:
            out["label"] = self.label
            out["n_pieces"] = np.array([self.n_pieces])
            out["piece_keep"] = self.piece_keep
        return out

    def restore_state(self, arrays):
        """Inverse of save_state (arrays from a checkpoint of this case)."""
        if arrays["Y"].shape != self.Y.shape:
            raise ValueError(f"checkpoint state has shape {arrays['Y'].shape}, this case {self.Y.shape}")
        self.Y = np.ascontiguousarray(arrays["Y"], dtype=float)
        self.m = np.array(arrays["m"], dtype=float)
        self.pid = np.array(arrays["pid"])
        self._set_list(np.array(arrays["start"]), np.array(arrays["nbr"]))
        self.xb = np.array(arrays["xb"])
        self.strand_piece = np.array(arrays["strand_piece"])
        self._set_ghosts(np.array(arrays["ghost_src"]), np.array(arrays["ghost_img"]))
        if "label" in arrays:
            self.label = np.array(arrays["label"])
            self.n_pieces = int(arrays["n_pieces"][0])
            self.piece_keep = np.array(arrays["piece_keep"])
        self.vmax_shift = float(arrays["scalars"][0])
        self.n_rebuilds = int(arrays["scalars"][1])

    # --- views in the original particle order -----------------------------------------
    def _inverse(self):
        inv = np.empty(self.n, dtype=np.int64)
        inv[self.pid] = np.arange(self.n)
        return inv

    def state(self):
        """(Y, m) of the modelled particles in the original particle order (rows of Y: fields.STATE)."""
        inv = self._inverse()
        return self.Y[:, inv], self.m[inv]

    def whole_state(self):
        """(Y, m) of the whole scene: the modelled particles, then each mirror image of them."""
        Y, m = self.state()
        if not self.images:
            return Y, m
        parts = [Y] + [Y * s[:, None] for s in self._signs["Y"]]
        return np.concatenate(parts, axis=1), np.tile(m, self.multiplicity)

    def field(self, name):
        """A per-particle field by its name in :mod:`rhodsph.fields` (state or pass workspace, as
        left by the last stage evaluated), in the original particle order."""
        if name not in fields.BY_NAME:
            raise KeyError(f"no solver field {name!r}; fields: {', '.join(fields.BY_NAME)}")
        ws, k = fields.BY_NAME[name]
        arrays = {fields.STATE: self.Y.T, fields.PASS_A: self.A, fields.PASS_B: self.B,
                  fields.NORMALS: self.NRM, fields.PASS_C: self.C}
        return arrays[ws][self._inverse(), k].copy()
