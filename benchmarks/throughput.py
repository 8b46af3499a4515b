"""Solver throughput: particle-steps per second (4 RK stages per step) and memory per particle,
for each scheme, N = 20, 40, 80 (the oscillating drop: a disc in motion, so shifting works),
with and without surface tension, on 1 and 2 threads. JIT time is reported apart.
``--riemann-beta`` runs `rhod` under each Riemann dissipation named, side by side in one process
(the ratio column is against the first one named).

    python benchmarks/throughput.py [--N 20 40 80] [--steps 40] [--threads 1 2]
    python benchmarks/throughput.py --schemes rhod --N 40 --riemann-beta c0-band c0-band-thread

Prints figures; asserts nothing (the machines are shared and noisy).
"""
from __future__ import annotations

import argparse
import resource
import time

import numba
import numpy as np

from rhodsph import cases, options
from rhodsph.options import BETAS, DEFAULTS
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
    p.add_argument("--riemann-beta", nargs="+", default=[DEFAULTS["riemann_beta"]], choices=BETAS,
                   help="rhod's Riemann dissipations to time side by side")
    args = p.parse_args(argv)
    variants = [(sch, b) for sch in args.schemes for b in (args.riemann_beta if sch == "rhod" else [None])]

    t0 = time.perf_counter()
    for sch, beta in variants:
        o = _opts(sch, beta)
        for we in (9.375, float("inf")):
            s = Solver(cases.oscillating_drop(N=8, **o) if we < 1e9 else cases.from_particles(*_disc(8), **o))
            s.step(s.dt())
    print(f"JIT compile (all schemes, with and without CSF; 0 when cached): {time.perf_counter() - t0:.1f} s")

    print(f"{'scheme':>10} {'riemann_beta':>15} {'CSF':>4} {'N':>4} {'particles':>9} {'threads':>7} "
          f"{'p-steps/s':>10} {'bytes/particle':>14} {'ratio CSF/noCSF':>15} {'ratio to first beta':>19}")
    for N in args.N:
        for th in args.threads:
            numba.set_num_threads(th)
            first = {}
            for sch, beta in variants:
                o = _opts(sch, beta)
                with_st = cases.oscillating_drop(N=N, **o)
                no_st = cases.from_particles(with_st.x, with_st.y, with_st.u, with_st.v, with_st.dx,
                                             volume=with_st.m / with_st.rho, Re=with_st.Re, **o)
                r_no, mem, _ = measure(no_st, args.steps)
                r_st, mem_st, _ = measure(with_st, args.steps)
                b = beta or "-"
                for csf, r, n, mm in (("no", r_no, no_st.n, mem), ("yes", r_st, with_st.n, mem_st)):
                    ref = first.setdefault((sch, csf), r)
                    ratio = f"{r_st / r_no:>15.2f}" if csf == "yes" else f"{'':>15}"
                    print(f"{sch:>10} {b:>15} {csf:>4} {N:>4} {n:>9} {th:>7} {r:>10.3g} {mm:>14.0f} "
                          f"{ratio} {r / ref:>19.3f}")
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"peak resident memory of this process: {rss:.0f} MiB")


def _opts(scheme, beta):
    """The case options of one timed variant: the scheme, and rhod's riemann_beta if named."""
    return {"scheme": scheme} | ({"riemann_beta": beta} if beta is not None else {})


def _disc(N):
    x, y, dx = cases.ring_disc(N)
    return x, y, x, -y, dx


if __name__ == "__main__":
    main()
