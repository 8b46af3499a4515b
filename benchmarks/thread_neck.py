"""The break-up scene's neck, snapshot by snapshot: when the thread thins, how long it hangs at
the particle scale, and when it parts, for one option changed at a time (issues 12 and 13).

For each N it runs the oscillating drop (config/config.yaml's scene, Re = 194, We = 9.375) to
t_end with a snapshot every --every R/U_ref and prints, per snapshot from --from on, the
thinnest column across the thread (analysis.thread_thickness, in dx; 0 where a dx-wide column
holds no particle: the particles have parted there) and the level set's drops; then the first
snapshot with two drops and the thread on the snapshot before it (analysis.thread_before_breakup,
the reading of the claims). The drops of the level set and the particles' parting are printed
side by side because they can disagree: a single file of particles with gaps is parted for the
particles while the level set, whose surface lies dx/2 out, can still read one drop.

    python benchmarks/thread_neck.py --N 60 --cfl 0.98 --riemann-beta c0-band --with balanced
    python benchmarks/thread_neck.py --N 60 --cfl 0.98 --with balanced                  # the limiter
    python benchmarks/thread_neck.py --N 20 60 --cfl 0.98 --riemann-beta c0-band --with balanced --set kernel_ratio=5

Prints figures; asserts nothing.
"""
from __future__ import annotations

import argparse

import numpy as np

import rhodsph
from rhodsph import analysis, cases, levelset

import run_args


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--N", type=int, nargs="+", default=[40])
    p.add_argument("--t-end", type=float, default=8.0, help="R/U_ref; the default study's pinch-off is at ~5-6")
    p.add_argument("--every", type=float, default=0.25, help="snapshot interval, R/U_ref (the default study's)")
    p.add_argument("--from", dest="t_from", type=float, default=4.0, help="first snapshot printed")
    run_args.add(p, symmetry="quarter")
    args = p.parse_args(argv)
    opts = run_args.options(args)
    for N in args.N:
        case = cases.build("oscillating-drop", N=N, **opts)
        run = rhodsph.simulate(case, t_end=args.t_end, snapshots=int(round(args.t_end / args.every)),
                               progress=False, threads=args.threads)
        surf = levelset.surface(run)
        dx = float(run.attrs["dx"])
        print(f"oscillating drop N = {N}, {', '.join(f'{k} {v}' for k, v in opts.items() if k != 'csf_corrections')}, "
              f"with {args.with_ or '-'}: {run.attrs['status']}, {run.attrs['n_steps']} steps, "
              f"{run.attrs['wall_time_s']:.0f} s")
        ts, drops = surf.t_snap.values, surf.n_drops.values
        cells = []
        for k, t in enumerate(run.t_snap.values):
            if t < args.t_from - 1e-9:
                continue
            thick = analysis.thread_thickness(run.x.values[k], run.y.values[k], dx)
            cells.append(f"{t:5.2f}: {thick:4.1f} dx {int(drops[np.argmin(np.abs(ts - t))])}")
        for i in range(0, len(cells), 4):
            print("  " + " | ".join(cells[i:i + 4]))
        split = np.nonzero(drops > 1)[0]
        if split.size:
            t_b, thread = analysis.thread_before_breakup(run, float(ts[split[0]]))
            print(f"  two drops from t = {ts[split[0]]:.2f}; break-up at {t_b:.2f}, thread before it {thread:.1f} dx")
        else:
            print(f"  one drop to t = {ts[-1]:.2f}")


if __name__ == "__main__":
    main()
