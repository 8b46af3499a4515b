"""The stability map from short runs spread over several results trees (#13 item 5).

The full map (config/stability.yaml, 288 runs) is ~8 h of one core's job time, and each of its
batch jobs covers a whole (scene, scheme, N), the longest ~3.2 h. On a small machine it is run
in pieces, each a `snakemake stability_map` with its own `results:` and a subset of the grid
(one CFL subset per core, one scheme, one N). This finds every run dataset
<root>/stability/<case>/<scheme>/N<N>/c0_*-cfl_*/run.nc under the roots given, builds one stability dataset per scene on the full grid with the same
function as the workflow's `stability` rule (rhodsph.datasets.stability_dataset: a run not found
is "not run", a completed run whose last state has clumped is a failure), writes them and prints
one line per run: status, reason, time reached, clumped share, energy closure, steps and wall
time. Where two roots hold the same run, the first root named wins (they are the same run if
the numerics are the same: the solver is deterministic for a given machine and thread count).
Earlier merged maps (--maps, their stability.nc files) fill the points that no root holds, so a
map can be completed without its run datasets being kept: a point from a run always wins over
one from a map, and a map of another scene (Re, We, t_end) is refused.

    python benchmarks/stability_merge.py results/stabA results/stabB -o results/stabfull
    python benchmarks/stability_merge.py results/stabF --maps old/stability/*/stability.nc -o results/stabfull
    rhodsph figure stability results/stabfull/stability/*/stability.nc -o stability_full.png

The grid and each scene's t_end come from the stability mapping of config/stability.yaml
(--config to name another). Prints figures; asserts nothing.
"""
from __future__ import annotations

import argparse
import glob
import os

import numpy as np
import yaml

from rhodsph import datasets, io

HERE = os.path.dirname(os.path.abspath(__file__))
DEFAULT_CONFIG = os.path.join(HERE, "..", "config", "stability.yaml")


def find_runs(roots, case):
    """{(scheme, N, c0, cfl): path} of the runs of one scene under the roots, first root first."""
    found = {}
    for root in roots:
        for path in sorted(glob.glob(os.path.join(root, "stability", case, "*", "N*", "c0_*-cfl_*", "run.nc"))):
            scheme, n, point = path.split(os.sep)[-4:-1]
            c0, cfl = (float(v) for v in point[len("c0_"):].split("-cfl_"))
            found.setdefault((scheme, int(n[1:]), c0, cfl), path)
    return found


MAP_FIELDS = ("stable", "status_reason", "t_reached", "n_steps", "wall_time_s", "closure_error", "clumped_fraction")
SCENE_KEYS = ("Re", "We", "t_end")


def fill_from_maps(ds, maps, case):
    """Fill the points of ``ds`` (the map built from runs) that are "not run" from the first of the
    earlier maps ``maps`` (datasets) of the same scene that holds them, matched by coordinate
    label; returns {point index: map number}. A map of the same case with another Re, We or
    t_end is an input error: its points would be another experiment's."""
    filled = {}
    st = ds["stable"].values
    for m, old in enumerate(maps):
        if old.attrs.get("case") != case:
            continue
        for k in SCENE_KEYS:
            if k in ds.attrs and k in old.attrs and not np.isclose(float(ds.attrs[k]), float(old.attrs[k])):
                raise SystemExit(f"stability_merge: map {m} of {case} has {k} = {old.attrs[k]}, "
                                 f"the runs have {ds.attrs[k]}")
        for k in ("Re", "We", "case"):  # a scene no root holds a run of: its scene is the map's
            if k in old.attrs:
                ds.attrs.setdefault(k, old.attrs[k])
        for idx in zip(*np.nonzero(st < 0)):
            label = {d: ds[d].values[i] for d, i in zip(ds["stable"].dims, idx)}
            try:
                point = old.sel(label)
            except KeyError:
                continue  # the old map's grid lacks this point
            if int(point["stable"]) < 0:
                continue
            for f in MAP_FIELDS:
                ds[f].values[idx] = point[f].item()
            filled[idx] = m
    return filled


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("roots", nargs="+", help="results trees (the `results:` of each piece)")
    ap.add_argument("-o", "--output", required=True, help="where to write stability/<case>/stability.nc")
    ap.add_argument("--config", default=DEFAULT_CONFIG, help="the yaml whose `stability` mapping is the grid")
    ap.add_argument("--maps", nargs="*", default=[], help="earlier merged maps (stability.nc) for the points no root holds")
    args = ap.parse_args(argv)
    maps = [io.read(p) for p in args.maps]
    with open(args.config) as fh:
        grid = yaml.safe_load(fh)["stability"]
    schemes, N = list(grid["schemes"]), [int(n) for n in grid["N"]]
    c0, cfl = [float(c) for c in grid["c0"]], [float(c) for c in grid["cfl"]]
    for case in grid["case"]:
        found = find_runs(args.roots, case)
        on_grid = {k: p for k, p in found.items() if k[0] in schemes and k[1] in N and k[2] in c0 and k[3] in cfl}
        ds = datasets.stability_dataset_from_files(list(on_grid.values()), schemes=schemes, N=N, c0=c0, cfl=cfl,
                                                   t_end=float(grid["t_end"][case]))
        filled = fill_from_maps(ds, maps, case)
        out = os.path.join(args.output, "stability", case, "stability.nc")
        os.makedirs(os.path.dirname(out), exist_ok=True)
        io.write(ds, out)
        st = ds["stable"].values
        print(f"{case}: {len(on_grid)} of {st.size} runs found, {len(filled)} points from earlier maps, "
              f"{int((st == 1).sum())} stable, "
              f"{int((st == 0).sum())} failed -> {out}")
        for i, j, a, b in np.ndindex(st.shape):
            head = f"  {schemes[i]:10s} N{N[j]:<3d} c0 {c0[a]:4g} cfl {cfl[b]:3g}"
            if st[i, j, a, b] < 0:
                print(f"{head} not run")
                continue
            v = {k: ds[k].values[i, j, a, b] for k in ("t_reached", "clumped_fraction", "closure_error", "n_steps",
                                                       "wall_time_s", "status_reason")}
            print(f"{head} {'stable' if st[i, j, a, b] else 'FAILED':6s} t {v['t_reached']:6.3f} "
                  f"clumped {100 * np.nan_to_num(v['clumped_fraction']):4.1f} % closure {v['closure_error']:.1e} "
                  f"steps {v['n_steps']:6d} wall {v['wall_time_s']:6.0f} s  "
                  f"{'(map ' + str(filled[i, j, a, b]) + ') ' if (i, j, a, b) in filled else ''}"
                  f"{str(v['status_reason'])[:80]}")

if __name__ == "__main__":
    main()
