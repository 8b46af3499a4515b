"""Spurious surface-tension work on a drop at rest (issue: W_sigma consistency).

A drop at rest cannot change its surface energy, so every bit of W_sigma (the CSF work) and
W_corr (the added forces' work) it collects is spurious. This runs the static drop at the
coalescence scene's We = 2 - sqrt(2), Re = 242 (so the numbers read in the coalescence's dE =
2 pi) for t_end, at each N, with the default CSF corrections and with each one switched off in
turn (--ablate), and prints W_sigma, W_corr, E_K and Q_diss at t = 1, 2, 4, t_end in units of dE.

    python benchmarks/rest_drop_work.py --N 20 30 40            # default corrections
    python benchmarks/rest_drop_work.py --N 20 --ablate         # each correction off in turn, and none
    python benchmarks/rest_drop_work.py --N 20 40 --ale --symmetry quarter   # one option changed
    python benchmarks/rest_drop_work.py --N 20 30 40 60 --symmetry quarter --riemann-beta c0
    python benchmarks/rest_drop_work.py --N 20 30 --symmetry quarter --with surface-depth   # and an opt-in one
    python benchmarks/rest_drop_work.py --N 20 30 40 --symmetry quarter --scheme delta-plus --with balanced
    python benchmarks/rest_drop_work.py --N 20 40 --symmetry quarter --riemann-beta c0-band --with balanced --set kernel_ratio=5

Prints figures; asserts nothing.
"""
from __future__ import annotations

import argparse
import math

import numpy as np

import rhodsph
from rhodsph import cases
from rhodsph.options import DEFAULT_CSF, DEFAULTS, SCHEMES

import run_args

WE, RE = 2.0 - math.sqrt(2.0), 242.0
DE = 2.0 * math.pi  # the coalescence's dE = 2 pi sigma R (2 - sqrt 2) at We = 2 - sqrt 2


def measure(N, corrections, t_end, threads, shifting=True, **opts):
    case = cases.static_drop(N=N, We=WE, Re=RE, csf_corrections=list(corrections), shifting=shifting, **opts)
    run = rhodsph.simulate(case, t_end=t_end, snapshots=1, progress=False, threads=threads)
    t = run.t.values
    rows = []
    for tt in (1.0, 2.0, 4.0, t_end):
        k = min(int(np.searchsorted(t, tt)), t.size - 1)
        rows.append((t[k], *(float(run[v].values[k]) / DE for v in ("W_sigma", "W_corr", "E_K", "Q_diss"))))
    return run.attrs["status"], rows


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--N", type=int, nargs="+", default=[20, 30, 40])
    p.add_argument("--t-end", type=float, default=6.0)
    p.add_argument("--ablate", action="store_true", help="also each correction off in turn, and none")
    p.add_argument("--no-shifting", action="store_true")
    p.add_argument("--ale", action="store_true", help="the quasi-Lagrangian shifting terms on")
    p.add_argument("--scheme", default=DEFAULTS["scheme"], choices=SCHEMES)
    run_args.add(p, with_help="also a row with these opt-in corrections added to the default set")
    args = p.parse_args(argv)
    opts = {"scheme": args.scheme, "ale": args.ale} | run_args.options(args, corrections=False)
    sets = [("default", DEFAULT_CSF)]
    if args.with_:
        sets.append(("+" + ",".join(args.with_), list(DEFAULT_CSF) + args.with_))
    if args.ablate:
        sets += [(f"-{c}", [d for d in DEFAULT_CSF if d != c]) for c in DEFAULT_CSF] + [("bare Eq. 4", [])]
    print(f"static drop, We = {WE:.4f}, Re = {RE:g}, t_end = {args.t_end:g}, {opts}; values / dE (= 2 pi)")
    print(f"{'N':>4} {'corrections':>18} {'t':>5} {'W_sigma':>9} {'W_corr':>9} {'E_K':>9} {'Q_diss':>9}  status")
    for N in args.N:
        for label, corr in sets:
            status, rows = measure(N, corr, args.t_end, args.threads, shifting=not args.no_shifting, **opts)
            for t, ws, wc, ek, q in rows:
                print(f"{N:>4} {label:>18} {t:>5.2f} {ws:>+9.4f} {wc:>+9.4f} {ek:>9.4f} {q:>+9.4f}  {status}", flush=True)


if __name__ == "__main__":
    main()
