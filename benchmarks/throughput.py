"""Solver throughput: particle-steps per second (4 RK stages per step) and memory per particle,
for each scheme, N = 20, 40, 80 (the oscillating drop: a disc in motion, so shifting works),
with and without surface tension, on 1 and 2 threads. JIT time is reported apart.

    python benchmarks/throughput.py [--N 20 40 80] [--steps 40] [--threads 1 2]

Prints figures; asserts nothing (the machines are shared and noisy).
"""
from __future__ import annotations

import argparse
import resource
import time

import numba
import numpy as np

from rhodsph import cases, options
from rhodsph.solver import Solver


def footprint(s):
    arrays = [s.Y, s.m, s.pid, s.A, s.B, s.NRM, s.C, s.K, s.rk.Ys, s.rk.acc, s.start, s.nbr, s.xb,
              s.nbr_in, s.stop_in]  # the last two: the stage's in-support list
    if getattr(s, "label", None) is not None:  # connected pieces ("zero-net-force")
        arrays.append(s.label)
    if getattr(s, "strand_piece", None) is not None:  # pieces large enough for "strand-tension"
        arrays.append(s.strand_piece)
    return sum(a.nbytes for a in arrays)


def measure(case, steps):
    s = Solver(case)
    s.step(s.dt())  # warm-up (and JIT on the first call)
    t0 = time.perf_counter()
    for _ in range(steps):
        s.step(s.dt())
    wall = time.perf_counter() - t0
    return case.n * steps / wall, footprint(s) / case.n, s.n_rebuilds


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--N", type=int, nargs="+", default=[20, 40, 80])
    p.add_argument("--steps", type=int, default=40)
    p.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    p.add_argument("--schemes", nargs="+", default=list(options.SCHEMES), choices=options.SCHEMES)
    args = p.parse_args(argv)

    t0 = time.perf_counter()
    for sch in args.schemes:
        for we in (9.375, float("inf")):
            s = Solver(cases.oscillating_drop(N=8, scheme=sch) if we < 1e9 else
                       cases.from_particles(*_disc(8), scheme=sch))
            s.step(s.dt())
    print(f"JIT compile (all schemes, with and without CSF; 0 when cached): {time.perf_counter() - t0:.1f} s")

    print(f"{'scheme':>10} {'CSF':>4} {'N':>4} {'particles':>9} {'threads':>7} {'p-steps/s':>10} "
          f"{'bytes/particle':>14} {'ratio CSF/noCSF':>15}")
    for sch in args.schemes:
        for N in args.N:
            for th in args.threads:
                numba.set_num_threads(th)
                with_st = cases.oscillating_drop(N=N, scheme=sch)
                no_st = cases.from_particles(with_st.x, with_st.y, with_st.u, with_st.v, with_st.dx,
                                             volume=with_st.m / with_st.rho, Re=with_st.Re, scheme=sch)
                r_no, mem, _ = measure(no_st, args.steps)
                r_st, mem_st, _ = measure(with_st, args.steps)
                print(f"{sch:>10} {'no':>4} {N:>4} {no_st.n:>9} {th:>7} {r_no:>10.3g} {mem:>14.0f}")
                print(f"{sch:>10} {'yes':>4} {N:>4} {with_st.n:>9} {th:>7} {r_st:>10.3g} {mem_st:>14.0f} "
                      f"{r_st / r_no:>15.2f}")
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"peak resident memory of this process: {rss:.0f} MiB")


def _disc(N):
    x, y, dx = cases.ring_disc(N)
    return x, y, x, -y, dx


if __name__ == "__main__":
    main()
