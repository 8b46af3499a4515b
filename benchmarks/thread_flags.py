"""Which particles riemann_beta c0-band-thread hands to the limiter (rhs.thread_flags), where they
are and how fast they move, at the times asked for, in either paper scene (issue 12).

It steps the scene with the solver's own time step and, at each time of --at, prints the number
of flagged particles of the modelled part, the x and y span they cover, their speed |u| (median
and max) and the fastest particle of the scene with its y. Under another riemann_beta nothing is
flagged, and the speeds are that scheme's: the same times under c0-band show what the flags
change. Geometry alone would flag both the break-up's thread and the coalescence contact's
cusp (both faces of a thin sheet, back to back, in one support); the cusp's sheet moves at
5-14 U_ref, above riemann.THREAD_MACH c0 relative to its piece, and is not flagged.

    python benchmarks/thread_flags.py --scene coalescence --N 60 --at 0.05 0.06 0.08 0.1 0.15 0.2 0.3
    python benchmarks/thread_flags.py --scene coalescence --N 60 --at 0.05 0.06 0.1 0.2 --riemann-beta c0-band
    python benchmarks/thread_flags.py --scene oscillating-drop --N 60 --cfl 0.98 --at 4 4.5 5 5.5
    python benchmarks/thread_flags.py --scene coalescence --N 60 --at 0.2 0.6 1 2 --groups

--groups also prints each group of flagged particles (those closer than 1.5 dx to one another):
its size, its centre, its extent along x and y in dx, its |u| median, and the lambda of its
particles (median): a thread's faces sit at lambda ~0.5, a resolved surface's inner rows near 1.

Prints figures; asserts nothing.
"""
from __future__ import annotations

import argparse

import numba
import numpy as np

from rhodsph import cases
from rhodsph.neighbours import clusters, neighbour_list
from rhodsph.solver import Solver

import run_args

GROUP_RADIUS = 1.5  # in dx: a particle's lattice neighbours, the diagonal ones (sqrt(2) dx) included


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--scene", default="coalescence", choices=("coalescence", "oscillating-drop"))
    p.add_argument("--N", type=int, default=60)
    p.add_argument("--at", type=float, nargs="+", required=True, help="times, R/U_ref, rising")
    run_args.add(p, symmetry="quarter", with_default=["balanced"],
                 with_help="opt-in corrections added to the default set (balanced unless named)")
    p.set_defaults(riemann_beta="c0-band-thread")
    p.add_argument("--groups", action="store_true", help="each group of adjacent flagged particles too")
    args = p.parse_args(argv)
    if sorted(args.at) != args.at or args.at[0] < 0:
        p.error("--at: times must be non-negative and rising")
    numba.set_num_threads(args.threads)
    opts = run_args.options(args)
    s = Solver(cases.build(args.scene, N=args.N, **opts))
    print(f"{args.scene} N = {args.N}, {', '.join(f'{k} {v}' for k, v in opts.items() if k != 'csf_corrections')}, "
          f"with {args.with_ or '-'}")
    t = 0.0
    for T in args.at:
        while t < T - 1e-12:
            dt = min(s.dt(), T - t)
            s.step(dt)
            t += dt
        x, y = s.field("x"), s.field("y")
        speed = np.hypot(s.field("u"), s.field("v"))
        f = s.field("thread") > 0.0
        k = int(np.argmax(speed))
        line = f"t {T:6.3f}: fastest |u| {speed[k]:5.2f} at y {y[k]:.3f}; {int(f.sum()):4d} flagged"
        if f.any():
            line += (f" in x {x[f].min():.3f}..{x[f].max():.3f}, y {y[f].min():.3f}..{y[f].max():.3f}, "
                     f"|u| median {np.median(speed[f]):.2f} max {speed[f].max():.2f}")
        print(line, flush=True)
        if args.groups and f.any():
            print_groups(x[f], y[f], speed[f], s.field("lam")[f], s.dx)


def print_groups(x, y, speed, lam, dx):
    """One line per group of flagged particles, largest first: particles closer than
    GROUP_RADIUS dx (the lattice's diagonal neighbours) belong to one group."""
    start, nbr = neighbour_list(x, y, GROUP_RADIUS * dx)
    label, n_groups = clusters(x, y, start, nbr, GROUP_RADIUS * dx)
    size = np.bincount(label, minlength=n_groups)
    for g in np.argsort(-size, kind="stable"):
        k = label == g
        print(f"    {size[g]:4d} at ({x[k].mean():.3f}, {y[k].mean():.3f}), extent "
              f"{np.ptp(x[k]) / dx:4.1f} x {np.ptp(y[k]) / dx:4.1f} dx, |u| median {np.median(speed[k]):.2f}, "
              f"lambda median {np.median(lam[k]):.2f}")


if __name__ == "__main__":
    main()
