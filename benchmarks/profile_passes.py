"""Where a stage's time goes, and full physics end to end against the gather-pass ceiling.

    python benchmarks/profile_passes.py [--N 80] [--t-end 0.05] [--threads 2] [--symmetry none]

1. ``../shared/tools/roofline.py`` (a bare numba gather pass over ~50 neighbours on a lattice)
   gives the ceiling: particle-passes/s / (3 passes x 4 RK stages), in particle-steps/s.
2. The coalescence scene (``rhod``, CSF with its corrections, viscosity: the full physics) runs
   end to end through :func:`rhodsph.simulate` (after a small warm-up run, so that JIT
   compilation is not counted), and its ``particle_steps_per_s`` is compared with the ceiling.
3. A profile of the same scene: every solver pass and the neighbour rebuild wrapped in a timer
   over ``--steps`` steps; what is left is Python and numpy work per stage (state extension,
   powers, the RK combination, the displacement check).
4. The ceiling once more, so that a drift of the machine during the run shows.

Prints figures; asserts nothing (the machines are shared and noisy: run it on an idle one and
compare only numbers of one invocation).
"""
from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import time
from pathlib import Path

import numba

ROOFLINE = Path(__file__).resolve().parents[1].parent / "shared" / "tools" / "roofline.py"
PASSES = ("pass_a", "pass_b", "normals", "pass_c")  # rhodsph.rhs
SOLVER_CALLS = ("neighbour_list", "clusters", "sort_order")  # rhodsph.solver's imports
ST_CALLS = ("remove_net_force", "strand_pieces")  # rhodsph.terms.surface_tension


def ceiling(threads):
    """The roofline's particle-steps/s ceiling (3 passes x 4 stages) at ``threads`` threads."""
    if not ROOFLINE.is_file():
        sys.exit(f"profile_passes: {ROOFLINE} not found (it ships in the workplace's shared/tools)")
    env = dict(os.environ, NUMBA_NUM_THREADS=str(threads))
    out = subprocess.run([sys.executable, str(ROOFLINE)], capture_output=True, text=True, env=env, check=True).stdout
    m = re.search(r"ceiling particle-steps/s \(P=3,S=4\)=([0-9.eE+-]+)", out)
    if m is None:
        sys.exit(f"profile_passes: cannot read the ceiling from roofline.py's output:\n{out}")
    return float(m.group(1)), out.strip()


def end_to_end(N, t_end, threads, symmetry):
    from rhodsph import cases, simulate

    simulate(cases.coalescence(N=12, symmetry=symmetry), t_end=0.01, snapshots=1, threads=threads, progress=False)
    ds = simulate(cases.coalescence(N=N, symmetry=symmetry), t_end=t_end, snapshots=1, threads=threads, progress=False)
    return ds.attrs["particle_steps_per_s"], int(ds.attrs["n_steps"]), int(ds.attrs["n_particles"]), ds.attrs["wall_time_s"]


def profile(N, steps, threads, symmetry):
    """{call: seconds} over ``steps`` steps of the coalescence scene, and the wall time."""
    from rhodsph import cases, rhs, solver
    from rhodsph.terms import surface_tension as st

    numba.set_num_threads(threads)
    spent = {}

    def timed(module, name):
        f = getattr(module, name)

        def g(*a, **k):
            t = time.perf_counter()
            r = f(*a, **k)
            spent[name] = spent.get(name, 0.0) + time.perf_counter() - t
            return r

        setattr(module, name, g)
        return f

    originals = [(rhs, n, timed(rhs, n)) for n in PASSES] + [(solver, n, timed(solver, n)) for n in SOLVER_CALLS] \
        + [(st, n, timed(st, n)) for n in ST_CALLS]
    try:
        s = solver.Solver(cases.coalescence(N=N, symmetry=symmetry))
        for _ in range(3):
            s.step(s.dt())
        spent.clear()
        t0 = time.perf_counter()
        for _ in range(steps):
            s.step(s.dt())
        wall = time.perf_counter() - t0
    finally:
        for module, name, f in originals:
            setattr(module, name, f)
    return spent, wall, s.n, s.A.shape[0], s.n_rebuilds


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--N", type=int, default=80)
    p.add_argument("--t-end", type=float, default=0.05, help="end-to-end run length (R/U_ref)")
    p.add_argument("--steps", type=int, default=20, help="steps of the profile")
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--symmetry", default="none", choices=("none", "half", "quarter"))
    args = p.parse_args(argv)

    print(f"load: {os.getloadavg()[0]:.2f} {os.getloadavg()[1]:.2f} {os.getloadavg()[2]:.2f}; threads {args.threads}")
    c1, raw = ceiling(args.threads)
    print(f"roofline (before): {raw}")
    rate, n_steps, n, wall = end_to_end(args.N, args.t_end, args.threads, args.symmetry)
    spent, pwall, n_mod, n_ext, rebuilds = profile(args.N, args.steps, args.threads, args.symmetry)
    c2, raw = ceiling(args.threads)
    print(f"roofline (after):  {raw}")
    c = 0.5 * (c1 + c2)
    print(f"\nend to end: coalescence N = {args.N}, symmetry {args.symmetry}, {n} particles, {n_steps} steps "
          f"in {wall:.1f} s: {rate:.3e} particle-steps/s = {rate / c:.2f} x the ceiling "
          f"(ceiling {c1:.3e} before, {c2:.3e} after)")
    prate = n_mod * args.steps / pwall
    print(f"\nprofile: {args.steps} steps, {n_mod} modelled + {n_ext - n_mod} ghost particles, "
          f"{prate:.3e} particle-steps/s, {rebuilds} neighbour builds since the start")
    print(f"{'call':>18} {'s':>8} {'share':>7} {'ms/stage':>9}")
    stages = 4 * args.steps
    for name, t in sorted(spent.items(), key=lambda kv: -kv[1]):
        print(f"{name:>18} {t:8.3f} {100 * t / pwall:6.1f}% {1e3 * t / stages:9.2f}")
    rest = pwall - sum(spent.values())
    print(f"{'python + numpy':>18} {rest:8.3f} {100 * rest / pwall:6.1f}% {1e3 * rest / stages:9.2f}")


if __name__ == "__main__":
    main()
