"""The holes of the level set's phi = 0 contours at chosen snapshots of a run: where each is, its
area and contour length in dx units, its mean width 2 area/length, and whether L_F counts it
(levelset.PINHOLE_AREA, levelset.PINHOLE_WIDTH), beside the snapshot's L_F, L_shepard and
sum V delta_F. A jump of L_F that the other two do not show is a hole the measure counted.

    python benchmarks/level_set_holes.py results/default/oscillating-drop/rhod/N40/run.nc 4.0 4.25 4.5

Prints figures; asserts nothing.
"""
from __future__ import annotations

import argparse

import numpy as np
import xarray as xr

from rhodsph import levelset


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("run", help="a run dataset (netCDF)")
    p.add_argument("t", type=float, nargs="+", help="snapshot times (the nearest snapshot is taken)")
    a = p.parse_args(argv)
    run = xr.open_dataset(a.run)
    dx = float(run.attrs["dx"])
    ts = run.t_snap.values
    m = run.m.values
    for t in a.t:
        k = int(np.argmin(np.abs(ts - t)))
        x = run.x.isel(t_snap=k).values
        y = run.y.isel(t_snap=k).values
        vol = m / run.rho.isel(t_snap=k).values
        r = levelset.measure(x, y, vol, dx)
        print(f"t = {ts[k]:.2f}: L_F {r['L_F']:.4f}, L_shepard {r['L_shepard']:.4f}, sum V delta_F {r['L_SPH']:.4f}, "
              f"{r['n_contours']} contours, {r['n_pinholes']} left out")
        ls = levelset.levelset(x, y, dx, vol)
        pieces, _ = levelset.contours(ls["phi"], 0.0, ls["spacing"], (ls["x0"], ls["y0"]))
        for xy, length, encloses_fluid, area in pieces:
            if encloses_fluid:
                continue
            c = xy.mean(axis=0)
            width = 2.0 * area / length
            counted = not levelset.is_pinhole(area, length, *levelset.pinhole_bounds(dx))
            print(f"   hole at ({c[0]:+.3f}, {c[1]:+.3f}): area {area / dx ** 2:.2f} dx^2, length {length / dx:.2f} dx, "
                  f"width {width / dx:.2f} dx, {'counted in L_F' if counted else 'left out'}")


if __name__ == "__main__":
    main()
