"""Do the coalescence's surface particles stay at the surface? The CSF work after contact,
particle by particle, split by each particle's row at t = 0 and by where it is at the end.

A material particle of a free surface stays on it (the kinematic condition) except where the two
drops' surfaces meet at the neck, so the initial outer row should mostly end at the surface. The
script integrates the coalescence, sums each particle's CSF power P_sigma from --t-from (contact
+ 0.5 by default) to --t-end, and prints, for each row at t = 0 (csf_work_sources.ROW_EDGES)
and for the particles at the surface at the end (lambda < END_SURFACE_LAMBDA) and in the
interior: their count and their share of W_sigma, next to the window's W_sigma and the level
set's E_sigma(t_from) - E_sigma(t_end). Then the outer row by angle at t = 0 from its drop's
centre (0 = facing the contact, 180 = the far side). The split uses the last RK stage's P_sigma
of each step, weighted by the step: a diagnostic, which sums to the budget's W_sigma to ~0.2 %.

    python benchmarks/surface_turnover.py --N 20 40 --set symmetry=quarter
    python benchmarks/surface_turnover.py --N 40 --set symmetry=quarter --set riemann_beta=c0

Prints figures; asserts nothing.
"""
from __future__ import annotations

import argparse
import math

import numpy as np

import csf_work_sources as cws
from rhodsph.energy import Budget
from rhodsph.fields import A_LAM, C_P_SIGMA, Y_X, Y_Y
from rhodsph.solver import Solver

END_SURFACE_LAMBDA = 0.75  # the outer two rows of a resolved surface (lambda 0.50 and 0.69 at t = 0)
ANGLE_BIN = 30.0  # degrees


def by_id(solver, values):
    """A per-particle array of the modelled particles, indexed by particle id."""
    out = np.empty(solver.n, dtype=values.dtype)
    out[solver.pid] = values[:solver.n]
    return out


def run(N, t_from, t_end, opts):
    case = cws.build("coalescence", N, opts, 0.0, cws.RE, cws.WE)
    s = Solver(case)
    with cws.probing(s):  # lambda at t = 0
        s.rhs(s.Y, 0)
    row0 = by_id(s, cws.band_of(s.A[:s.n, A_LAM], cws.ROW_EDGES))
    x0, y0 = by_id(s, s.Y[Y_X]), by_id(s, s.Y[Y_Y])
    W = np.zeros(s.n)
    budget = Budget()
    win = cws.Window(s, budget, case, t_from)
    for dt in win.steps(t_end):
        if win.open:  # the last stage's P_sigma, weighted as the step: a diagnostic
            W += dt * by_id(s, s.C[:s.n, C_P_SIGMA] * s.multiplicity)
    dw, _, dls = win.release()
    lam_end = by_id(s, s.A[:, A_LAM])
    xc = np.sign(x0) * 0.5 * case.attrs["centre_distance"]
    angle = np.degrees(np.arctan2(np.abs(y0), -np.sign(x0) * (x0 - xc)))
    return dict(case=case, t=win.t, steps=win.n_steps, status=win.status, W=W, row0=row0,
                surface_end=lam_end < END_SURFACE_LAMBDA, angle=angle, dW=dw, dls=dls)


def report(res, N, t_from, opts):
    de = cws.DE
    print(f"\ncoalescence N = {N} {opts}: {res['steps']} steps, {res['status']}")
    print(f"  window [{t_from:g}, {res['t']:.3f}]: W_sigma {res['dW'] / de:+.4f}, level set "
          f"E_sigma(t_from) - E_sigma {res['dls'] / de:+.4f}, W_sigma - level set {(res['dW'] - res['dls']) / de:+.4f} dE")
    print(f"  {'row at t = 0':>12} {'at the surface at the end':>28} {'in the interior':>22}")
    for r, name in enumerate(cws.ROW_NAMES):
        m = res["row0"] == r
        a, b = m & res["surface_end"], m & ~res["surface_end"]
        print(f"  {name:>12} {a.sum():>8d} particles, W {res['W'][a].sum() / de:+.4f} {b.sum():>7d}, W {res['W'][b].sum() / de:+.4f}")
    outer = res["row0"] == 0
    print(f"  the outer row still at the surface: {np.sum(outer & res['surface_end'])} of {outer.sum()}; by angle at t = 0:")
    for lo in np.arange(0.0, 180.0, ANGLE_BIN):
        m = outer & (res["angle"] >= lo) & (res["angle"] < lo + ANGLE_BIN)
        print(f"    [{lo:3.0f}, {lo + ANGLE_BIN:3.0f}) deg: {np.sum(m & res['surface_end']):4d} of {m.sum():4d} at the surface, "
              f"W {res['W'][m].sum() / de:+.4f} dE")


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--N", type=int, nargs="+", default=[20])
    p.add_argument("--t-from", type=float, default=0.7,
                   help="start of the window (default: contact, t = 0.1-0.2, + 0.5, as issue 12's target)")
    p.add_argument("--t-end", type=float, default=6.1)
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="a run option (symmetry=quarter, riemann_beta=c0, csf_corrections=band,renormalise)")
    args = p.parse_args(argv)
    opts = cws.parse_options(args.set)
    for N in args.N:
        report(run(N, args.t_from, args.t_end, opts), N, args.t_from, opts)


if __name__ == "__main__":
    main()
