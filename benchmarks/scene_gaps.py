"""The W_sigma gap of both paper scenes at one N, straight from the current code (no pipeline):
the coalescence's gap opened at contact (analysis.contact_gap), its range afterwards and the
largest W_sigma; the break-up's largest |gap| before break-up, its end value, and W_corr (the
added forces' work) at break-up and at the end. Gaps are ((E_sigma0 - E_sigma) - W_sigma)/dE with
E_sigma from the level set (for the oscillating drop dE = E_K(0)); the default study's snapshot
counts (61 and 80).

    python benchmarks/scene_gaps.py --N 20
    python benchmarks/scene_gaps.py --N 20 --ale --symmetry quarter   # one option changed
    python benchmarks/scene_gaps.py --N 40 --riemann-beta c0 --symmetry quarter
    python benchmarks/scene_gaps.py --N 20 --symmetry quarter --with surface-depth   # an opt-in correction
    python benchmarks/scene_gaps.py --N 40 --symmetry quarter --scene coalescence --c0 40   # the sound speed
    python benchmarks/scene_gaps.py --N 40 --symmetry quarter --scene coalescence --cfl 0.98  # another trajectory
    python benchmarks/scene_gaps.py --N 60 --symmetry quarter --scene coalescence --riemann-beta c0-band --with balanced --set kernel_ratio=5

Prints figures; asserts nothing.
"""
from __future__ import annotations

import argparse

import numpy as np

import rhodsph
from rhodsph import analysis, cases
from rhodsph.cli import set_items
from rhodsph.options import DEFAULTS

import run_args

SCENES = (("coalescence", 6.1, 61), ("oscillating-drop", 20.0, 80))  # t_end, snapshots of config/config.yaml


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--N", type=int, default=20)
    p.add_argument("--ale", action="store_true", help="the quasi-Lagrangian shifting terms on")
    p.add_argument("--scene", choices=[s[0] for s in SCENES], help="one scene only")
    p.add_argument("--c0", type=float, default=DEFAULTS["c0"], help="the sound speed, in U_ref")
    run_args.add(p)
    args = p.parse_args(argv)
    extra = dict(set_items(args.set))  # for the header line only; run_args.options applies them
    for scene, t_end, snaps in SCENES:
        if args.scene and scene != args.scene:
            continue
        case = cases.build(scene, N=args.N, ale=args.ale, c0=args.c0, **run_args.options(args))
        run = rhodsph.simulate(case, t_end=t_end, snapshots=snaps, progress=False, threads=args.threads)
        surf = rhodsph.levelset.surface(run)
        t, gap, drops = surf.t_snap.values, surf.gap.values, surf.n_drops.values
        dE = case.attrs["dE"]
        w_corr = np.interp(t, run.t.values, run.W_corr.values) / dE
        closure = float(np.max(np.abs(run.E_tot.values - run.E_tot.values[0]))) / dE
        print(f"{scene} N = {args.N}, c0 {args.c0:g}, cfl {args.cfl:g}, ale {args.ale}, riemann_beta {args.riemann_beta}, {args.symmetry}, with {args.with_ or '-'}{', set ' + str(extra) if extra else ''} ({run.attrs['status']}, {run.attrs['n_steps']} steps, "
              f"{run.attrs['wall_time_s']:.0f} s): E_tot closure {closure:.2e} dE")
        if scene == "coalescence":
            g0, t_read = analysis.contact_gap(t, gap, case.attrs["t0"])
            after = t >= t_read
            print(f"  gap opened at contact {g0:+.4f} (read at t = {t_read:.2f}); after it {np.nanmin(gap[after]):+.4f} "
                  f"... {np.nanmax(gap[after]):+.4f}, at t_end {gap[-1]:+.4f}; max W_sigma {run.W_sigma.values.max() / dE:.3f} dE; "
                  f"W_corr at t_end {w_corr[-1]:+.4f}; spray pieces at t = {t[after][0]:.2f} / t_end: "
                  f"{int(surf.n_fragments.values[after][0])} / {int(surf.n_fragments.values[-1])}")
        else:
            split = np.nonzero(drops > 1)[0]
            k = split[0] if split.size else t.size
            print(f"  first snapshot with two drops t = {t[k] if split.size else float('nan'):.2f}; max |gap| before it "
                  f"{np.nanmax(np.abs(gap[:k])):.4f}; gap at t_end {gap[-1]:+.4f}; W_corr at break-up "
                  f"{w_corr[min(k, t.size - 1)]:+.4f}, at t_end {w_corr[-1]:+.4f}; drops at t_end {int(drops[-1])}")


if __name__ == "__main__":
    main()
