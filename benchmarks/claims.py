"""The paper's claims, read off the pipeline's results (results/default/{case}/{variant}/N{N}/).

    python benchmarks/claims.py [results]

Prints one markdown table per scene (the numbers behind docs/reproduction.md). Reads only what
the pipeline wrote; runs nothing.
"""
from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

from rhodsph import analysis, datasets, io


def _runs(root, case):
    for run_path in sorted(Path(root, case).glob("*/N*/run.nc"), key=lambda p: (p.parts[-3], int(p.parts[-2][1:]))):
        surf_path = run_path.with_name("surface.nc")
        if surf_path.exists():
            yield run_path.parts[-3], int(run_path.parts[-2][1:]), io.read(run_path), io.read(surf_path)


def _fmt(v, f="{:.3g}"):
    return "—" if v is None or (isinstance(v, float) and not math.isfinite(v)) else f.format(v)


def coalescence(root):
    print("| variant | N | status | max abs(E_tot − E_tot(0))/ΔE | gap before contact | gap opened at contact (δE_σ/ΔE) | gap at end | E_K cap margin /ΔE | first touch / t0 | drops at end (+spray) | wall s |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for var, N, run, s in _runs(root, "coalescence"):
        dE, t0 = run.attrs["dE"], run.attrs["t0"]
        closure = datasets.closure_error(run)
        ts, gap = s.t_snap.values, s.gap.values
        before = float(np.max(np.abs(gap[ts < t0]))) if np.any(ts < t0) else float("nan")
        opened, _ = analysis.contact_gap(ts, gap, t0)  # the number Fig. 2 annotates
        touch = analysis.first_touch(run, int(run.attrs["n_left"])) if "n_left" in run.attrs else None
        cap = analysis.energy_cap(run, dE) / dE
        print(f"| {var} | {N} | {run.attrs['status']} | {_fmt(closure)} | {_fmt(before)} | {_fmt(opened)} | {_fmt(float(gap[-1]))} "
              f"| {_fmt(cap)} | {_fmt(None if touch is None else touch / t0)} | {int(s.n_drops[-1])} (+{int(s.n_fragments[-1]) if 'n_fragments' in s else 0}) "
              f"| {float(run.attrs['wall_time_s']):.0f} |")


def oscillating(root):
    print("| variant | N | status | max abs(E_tot − E_tot(0))/E_K(0) | E_K cap margin /E_K(0) | break-ups t | thread before break-up (Δx) | particles part t | reconnections t | max abs(gap) before break-up | gap at end | drops at end (+spray) | wall s |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for var, N, run, s in _runs(root, "oscillating-drop"):
        ek0 = float(run.E_K[0])
        e = run.E_tot.values
        closure = float(np.max(np.abs(e - e[0]))) / ek0
        cap = analysis.energy_cap(run, float(run.E_C[0])) / ek0
        ups, downs = analysis.drop_events(s)
        ts, gap = s.t_snap.values, s.gap.values
        t_b = ups[0] if ups else float(ts[-1]) + 1
        t_part = analysis.particles_part(run, t_b)
        thick = None
        if ups:
            t_b, thick = analysis.thread_before_breakup(run, t_b)
        elif t_part is not None:
            t_b = t_part
        pre = gap[ts < t_b]
        print(f"| {var} | {N} | {run.attrs['status']} | {_fmt(closure)} | {_fmt(cap)} | {', '.join(f'{t:.2f}' for t in ups[:3]) or '—'} "
              f"| {_fmt(thick, '{:.1f}')} | {_fmt(t_part, '{:.2f}')} | {', '.join(f'{t:.2f}' for t in downs[:3]) or '—'} | {_fmt(float(np.max(np.abs(pre))) if pre.size else None)} "
              f"| {_fmt(float(gap[-1]))} | {int(s.n_drops[-1])} (+{int(s.n_fragments[-1]) if 'n_fragments' in s else 0}) "
              f"| {float(run.attrs['wall_time_s']):.0f} |")


if __name__ == "__main__":
    root = sys.argv[1] if len(sys.argv) > 1 else "results/default"
    print("## Coalescence\n")
    coalescence(root)
    print("\n## Oscillating drop\n")
    oscillating(root)
