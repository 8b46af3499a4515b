"""The per-particle fields of the solver, declared once: name, units, meaning.

Each workspace of :mod:`rhodsph.rhs` is a 2-D array (particle, field), particle-major so that
the fields of one neighbour share a cache line. Its columns are declared here, and the column
index constants the numba passes use (``A_LAM``, ``C_KAPPA``, ...) are generated from the
declaration, so no pass, solver method or test reads a field by a bare column number, and
reordering a declaration reorders every user with it. ``Solver.field(name)`` gives any of them,
in the original particle order.

The state Y has its own rows (``Y_X`` ... ``Y_RHO``); dY/dt uses the same rows.
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Field:
    name: str
    units: str  # non-dimensional units: R = rho0 = U_ref = 1
    meaning: str
    # how the field changes under the mirror x -> -x and under y -> -y ("x": it flips under the
    # first, "y" under the second, "xy" under both, "" under neither): an x-component of a vector
    # is "x", the off-diagonal of a tensor "xy". The ghosts of a symmetric run are copies with
    # these signs (Solver: symmetry "half", "quarter").
    parity: str = ""

    def sign(self, mirror_x, mirror_y):
        """+1 or -1: the factor of this field in the image under the given mirrors."""
        s = 1
        if mirror_x and "x" in self.parity:
            s = -s
        if mirror_y and "y" in self.parity:
            s = -s
        return s


@dataclass(frozen=True)
class Workspace:
    """One solver array: its prefix for the index constants and its columns."""

    prefix: str
    what: str
    fields: tuple

    @property
    def names(self):
        return tuple(f.name for f in self.fields)

    def __len__(self):
        return len(self.fields)

    def index(self, name):
        return self.names.index(name)

    def signs(self, mirror_x, mirror_y):
        """The factors of every column in the image under the given mirrors."""
        return tuple(f.sign(mirror_x, mirror_y) for f in self.fields)


def _ws(prefix, what, *fields):
    return Workspace(prefix, what, tuple(Field(*f) for f in fields))


STATE = _ws("Y", "the integrated state (rows; dY/dt uses the same rows)",
            ("x", "R", "x position", "x"),
            ("y", "R", "y position", "y"),
            ("u", "U_ref", "x velocity", "x"),
            ("v", "U_ref", "y velocity", "y"),
            ("rho", "rho0", "density"))

PASS_A = _ws("A", "first pass: positions and state only",
             ("lam", "1", "smallest eigenvalue lambda_i of M_i = sum (x_j - x_i) (x) grad W V_j"),
             ("l11", "1", "renormalisation matrix L_i = M_i^-1, component xx"),
             ("l12", "1", "renormalisation matrix L_i, component xy", "xy"),
             ("l22", "1", "renormalisation matrix L_i, component yy"),
             ("sx", "1/R", "S_i = sum_j grad_i W_ij V_j, x", "x"),
             ("sy", "1/R", "S_i, y", "y"),
             ("grad_rho_x", "rho0/R", "renormalised density gradient, x", "x"),
             ("grad_rho_y", "rho0/R", "renormalised density gradient, y", "y"),
             ("grad_u_x", "U_ref/R", "renormalised du/dx"),
             ("grad_u_y", "U_ref/R", "renormalised du/dy", "xy"),
             ("grad_v_x", "U_ref/R", "renormalised dv/dx", "xy"),
             ("grad_v_y", "U_ref/R", "renormalised dv/dy"),
             ("drho_centred", "rho0 U_ref/R", "centred continuity -rho_i sum (u_j - u_i).grad W V_j"),
             ("acc_visc_x", "U_ref^2/R", "viscous acceleration, x", "x"),
             ("acc_visc_y", "U_ref^2/R", "viscous acceleration, y", "y"),
             ("p_visc", "rho0 U_ref^3 R", "viscous power F^mu_i.u_i"),
             ("clump_x", "1/R", "shifting sum sum [1 + 0.2 (W/W(dx))^4] grad W (V_j or m_j/(rho_i+rho_j)), x", "x"),
             ("clump_y", "1/R", "shifting sum, y", "y"),
             ("u_rel", "U_ref", "Michel's U_i = max_j |(u_j - u_i).e_ij|"),
             ("n_geo_x", "1", "geometric outward normal -L S/|L S|, x", "x"),
             ("n_geo_y", "1", "geometric outward normal, y", "y"),
             ("thread", "1", "riemann_beta c0-band-thread: 1 on a face particle with a face neighbour whose "
                             "geometric normal faces away, back to back with its own (both faces of a thread in "
                             "its support), moving slower than THREAD_MACH c0 relative to its piece, else 0; "
                             "written by rhs.thread_flags after the first pass"))

PASS_B = _ws("B", "second pass: needs the first-pass fields of neighbours",
             ("acc_x", "U_ref^2/R", "pressure (+ flux) and viscous acceleration, x", "x"),
             ("acc_y", "U_ref^2/R", "pressure (+ flux) and viscous acceleration, y", "y"),
             ("drho", "rho0 U_ref/R", "drho/dt of the scheme"),
             ("p_num", "rho0 U_ref^3 R", "numerical power P_N,i of the scheme's added terms"),
             ("shift_x", "R or U_ref", "shift: a displacement (Sun) or a velocity (Michel), x", "x"),
             ("shift_y", "R or U_ref", "shift, y", "y"),
             ("grad_lam_x", "1/R", "renormalised grad lambda, x (surface tension only)", "x"),
             ("grad_lam_y", "1/R", "renormalised grad lambda, y", "y"),
             ("near_surface", "1", "1 where i is a free-surface particle or neighbours one"))

NORMALS = _ws("N", "surface-tension normals",
              ("n_x", "1", "outward unit normal used by the CSF, x", "x"),
              ("n_y", "1", "outward unit normal, y", "y"),
              ("has_normal", "1", "1 where the particle carries a normal"))

PASS_C = _ws("C", "third pass: the surface-tension force",
             ("acc_sigma_x", "U_ref^2/R", "acceleration of the surface force, x", "x"),
             ("acc_sigma_y", "U_ref^2/R", "acceleration of the surface force, y", "y"),
             ("p_sigma", "rho0 U_ref^3 R", "power of the surface force F_i.u_i"),
             ("kappa", "1/R", "curvature (-1/R on a circle)"),
             ("delta_f", "1/R", "surface delta delta_F,i = 2 |S_i|"),
             ("forced", "1", "weight of i in the net-force removal (0 no force, 1 CSF, tip weight)"),
             ("p_corr", "rho0 U_ref^3 R", "power of the added surface forces on i (strand pull, net-force removal, balanced)"),
             ("f_csf_x", "rho0 U_ref^2 R", "CSF force of Eq. 4 on i, before \"spread-force\" moves it, x", "x"),
             ("f_csf_y", "rho0 U_ref^2 R", "CSF force of Eq. 4 on i, before spreading, y", "y"),
             ("spread_weight", "1", "\"spread-force\": D_i = W(0) V_i + sum_j W_ij V_j over i's support (0 where F_i = 0)"))

WORKSPACES = (STATE, PASS_A, PASS_B, NORMALS, PASS_C)
BY_NAME = {f.name: (ws, k) for ws in WORKSPACES for k, f in enumerate(ws.fields)}
if len(BY_NAME) != sum(len(ws) for ws in WORKSPACES):
    raise ImportError("rhodsph.fields: two fields share a name")

# the column constants: STATE "rho" -> Y_RHO = 4, PASS_A "lam" -> A_LAM = 0, ...
for _ws_ in WORKSPACES:
    for _k, _f in enumerate(_ws_.fields):
        globals()[f"{_ws_.prefix}_{_f.name.upper()}"] = _k
del _ws_, _k, _f
