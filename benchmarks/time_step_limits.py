"""The time-step limits, measured: runs at rising dt until they go unstable (#13 item 4).

Two constants of rhodsph.integrate.time_step set the step: STABILITY_MARGIN (the fraction of
the scheme's linear limit on c0 dt/h, rhodsph.linear_stability, that CFL = 1 gives) and
CAPILLARY_DT (kappa: dt <= kappa sqrt(rho0 h^3/(2 pi sigma))). This sets them to each pair of
a ladder (module constants, read by time_step at every step) and runs a scene for each scheme
and N to the same time, marking a run unstable if a solver guard trips or if its largest
kinetic energy exceeds GROWTH times that of the first pair of the ladder (a mode slightly
outside RK4's region grows slowly and may not reach a guard; a drop at rest has its own slow
spurious growth, the same at every step). It prints c0 dt/h of the step actually taken (the
mean: it says which limit bound), the energy closure |E_tot(end) - E_tot(0)| in the scene's
unit (dE, or E_K(0) for the oscillating drop), and the first unstable pair per (scheme, N).

Scenes, all quarter-symmetric:
- ``static``: a drop at rest at the coalescence's We = 2 - sqrt 2 and Re = 242 (its capillary
  and viscous scales; a larger sigma at the same c0 is a lower-Mach scene whose spurious
  currents reach c0), to t = 3. A smaller --c0 moves the acoustic limit out of the way of the
  capillary one.
- ``coalescence`` (to t = 6.1, through the contact) and ``oscillating-drop`` (to t = 20, the
  thread and the break-up): the paper's scenes.

    python benchmarks/time_step_limits.py --scene static --schemes delta-plus --c0 10 --cfl 2 --kappa 1 1.4 2 2.8
    python benchmarks/time_step_limits.py --scene coalescence --N 20 30 --kappa 0.25 0.5 0.7 1.0
    python benchmarks/time_step_limits.py --scene oscillating-drop --N 20 30 --margin 0.4 0.6 0.89

Prints figures; asserts nothing.
"""
from __future__ import annotations

import argparse
import itertools
import math
import time

import numpy as np

import rhodsph
from rhodsph import cases, integrate
from rhodsph.linear_stability import c0_dt_over_h_limit

GROWTH = 10.0  # max E_K over that of the ladder's first pair above which a run counts as unstable
T_END = {"static": 3.0, "coalescence": 6.1, "oscillating-drop": 20.0}


def run_once(scene, scheme, N, margin, kappa, args, ek_ref=None):
    integrate.STABILITY_MARGIN, integrate.CAPILLARY_DT = margin, kappa
    opts = dict(scheme=scheme, symmetry="quarter", c0=args.c0, cfl=args.cfl)
    if scene == "static":
        case = cases.static_drop(N=N, We=args.We, Re=args.Re, **opts)
    else:
        case = cases.build(scene, N=N, **opts)
    t0 = time.perf_counter()
    run = rhodsph.simulate(case, t_end=args.t_end or T_END[scene], snapshots=1, progress=False,
                           threads=args.threads)
    wall = time.perf_counter() - t0
    t, ek, e = run.t.values, run.E_K.values, run.E_tot.values
    steps = int(run.attrs["n_steps"])
    dt_taken = float(t[-1]) / max(steps, 1)  # the energy rows may be thinned: the mean step
    growth = float(np.max(ek) / ek_ref) if ek_ref else 1.0
    bad = run.attrs["status"] != "complete"
    reason = run.attrs["status_reason"] if bad else (f"E_K grew x{growth:.3g}" if growth > GROWTH else "")
    return dict(ek_max=float(np.max(ek)), c0dt_h=args.c0 * dt_taken / run.attrs["h"], t_end=float(t[-1]),
                steps=steps, growth=growth, unstable=bad or growth > GROWTH, reason=str(reason), wall=wall,
                closure=float(abs(e[-1] - e[0]) / run.attrs["dE"]))


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--scene", choices=tuple(T_END), default="static")
    p.add_argument("--schemes", nargs="+", default=["rhod", "delta-plus"])
    p.add_argument("--N", type=int, nargs="+", default=[20, 30, 40])
    p.add_argument("--kappa", type=float, nargs="+", default=[integrate.CAPILLARY_DT])
    p.add_argument("--margin", type=float, nargs="+", default=[integrate.STABILITY_MARGIN])
    p.add_argument("--We", type=float, default=2.0 - math.sqrt(2.0), help="static scene: sigma = 1/We")
    p.add_argument("--Re", type=float, default=242.0, help="static scene")
    p.add_argument("--c0", type=float, default=20.0)
    p.add_argument("--cfl", type=float, default=1.0)
    p.add_argument("--t-end", type=float, default=None, help="run length (default: " +
                   ", ".join(f"{k} {v:g}" for k, v in T_END.items()) + ")")
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--stop-at-first", action="store_true", help="end each ladder at its first failure")
    args = p.parse_args(argv)
    saved = integrate.STABILITY_MARGIN, integrate.CAPILLARY_DT
    print(f"scene {args.scene}, c0 = {args.c0:g}, cfl = {args.cfl:g}; now STABILITY_MARGIN = {saved[0]:g}, "
          f"CAPILLARY_DT = {saved[1]:g}")
    print("acoustic c0 dt/h limits (linear): " + ", ".join(f"{s} {c0_dt_over_h_limit(s):.3g}" for s in args.schemes))
    print(f"{'scheme':>10} {'N':>4} {'margin':>6} {'kappa':>6} {'c0dt/h':>7} {'steps':>6} {'t_end':>7} "
          f"{'EK/EK_ref':>9} {'|dE_tot|':>9} {'wall s':>7}  result")
    first = {}
    try:
        for scheme, N in itertools.product(args.schemes, args.N):
            ek_ref = None
            for margin, kappa in itertools.product(sorted(args.margin), sorted(args.kappa)):
                r = run_once(args.scene, scheme, N, margin, kappa, args, ek_ref)
                ek_ref = ek_ref or r["ek_max"]
                print(f"{scheme:>10} {N:>4} {margin:>6.3g} {kappa:>6.3g} {r['c0dt_h']:>7.3f} {r['steps']:>6} "
                      f"{r['t_end']:>7.3f} {r['growth']:>9.3g} {r['closure']:>9.3g} {r['wall']:>7.1f}  "
                      f"{'UNSTABLE ' + r['reason'] if r['unstable'] else 'stable'}", flush=True)
                if r["unstable"]:
                    first.setdefault((scheme, N), (margin, kappa))
                    if args.stop_at_first:
                        break
    finally:
        integrate.STABILITY_MARGIN, integrate.CAPILLARY_DT = saved
    print("first unstable (margin, kappa): " +
          (", ".join(f"{s} N={n}: {m:g}, {k:g}" for (s, n), (m, k) in first.items()) or "none"))


if __name__ == "__main__":
    main()
