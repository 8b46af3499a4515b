"""Where a drop at rest's surface force is balanced (#13 item 3, #12): row by row against the
pressure, or only in total.

A static drop (rhodsph.cases.static_drop, quarter) starts on its lattice at the uniform Laplace
pressure p = sigma/R and at rest, so the only forces on it are the pressure's and the surface
force. For each correction set this evaluates the right-hand side once and prints, for each row
of particles (binned by depth (R - r)/dx), the radial surface force and the radial pressure force
summed over the row and over the whole drop, per 2 pi sigma (positive inward), and their sum:
the row's imbalance, which the drop must remove by moving and by building a pressure gradient
in the surface rows. Two readings of the Laplace pressure the force asks for:

- p_moment: (1/2 pi) sum_i F_r,i / r_i, what a body force F_r(r) balanced by a continuum pressure
  gives at the centre (the force moved inward to smaller r asks for more pressure);
- the rows' imbalance: a uniform p = sigma/R balances Eq. 4 row by row (delta_F = 2 |S| is the
  pressure's lattice term -2 p V S, docs/physics.md, "A polygon perimeter force"), and a force
  moved between rows leaves an imbalance that the uniform pressure cannot take.

    python benchmarks/laplace_rows.py --N 20 30 --with spread-force

Prints figures; asserts nothing.
"""
from __future__ import annotations

import argparse
from rhodsph import cases
from rhodsph.options import DEFAULT_CSF
from rhodsph.solver import Solver
from rhodsph.terms.surface_tension import OPT_IN
from rhodsph.validation import row_forces

ROWS = 5  # rows of particles printed from the surface in; deeper ones are summed as "bulk"


def rows(N, corrections, We, Re):
    """(per-row radial surface force, per-row radial pressure force, p_moment) at t = 0
    (rhodsph.validation.row_forces); rows 0 .. ROWS - 1, then the bulk."""
    case = cases.static_drop(N=N, We=We, Re=Re, csf_corrections=list(corrections), symmetry="quarter")
    s = Solver(case)
    s.rhs(s.Y, 0)
    return row_forces(s, ROWS)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--N", type=int, nargs="+", default=[20, 30])
    p.add_argument("--We", type=float, default=1.0)
    p.add_argument("--Re", type=float, default=100.0)
    p.add_argument("--with", dest="with_", nargs="+", default=["spread-force"], choices=OPT_IN,
                   help="the opt-in corrections of the second row set (added to the default set)")
    args = p.parse_args(argv)
    sets = [("default", list(DEFAULT_CSF)), ("+" + ",".join(args.with_), list(DEFAULT_CSF) + args.with_)]
    print(f"static drop We = {args.We:g}, at p = sigma/R and rest, t = 0, quarter; radial forces summed per row "
          f"(row k: depth k..k+1 dx), per 2 pi sigma, inward > 0")
    head = " ".join(f"{'row ' + str(j):>8}" for j in range(ROWS)) + f" {'bulk':>8} {'total':>8}"
    for N in args.N:
        for label, corr in sets:
            st, pr, pm = rows(N, corr, args.We, args.Re)
            print(f"N = {N}, {label}: p_moment = {pm:.4f} sigma/R")
            print(f"  {'':>9} {head}")
            for name, f in (("surface", st), ("pressure", pr), ("sum", st + pr)):
                print(f"  {name:>9} " + " ".join(f"{v:>+8.4f}" for v in f) + f" {f.sum():>+8.4f}", flush=True)


if __name__ == "__main__":
    main()
