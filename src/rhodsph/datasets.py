"""The datasets the figures are drawn from, built from run and surface datasets.

Pure functions of xarray datasets (no file is read or written here, except by the two
``*_from_files`` wrappers the workflow scripts call):

- ``energy_dataset(runs, surfaces)``: one case and variant, every N along a dimension ``N``
  (<results>/{case}/{variant}/energy.nc): the run series E_K, E_C, P_sigma, P_v, P_N, P_diss,
  Q_diss, W_sigma, E_tot, dt on a common time grid ``t`` (NaN past the last good state); the
  surface series L_F, E_sigma, L_SPH, L_shepard, n_drops, W_sigma_snap, gap on the union
  ``t_snap`` of the snapshot times; and per run status, status_reason, wall_time_s, n_steps,
  n_particles, particle_steps_per_s, threads, dx, t_reached, closure_error, gap_end.
- ``stability_dataset(runs, schemes, N, c0, cfl)``: the stability map on (scheme, N, c0, cfl)
  (<results>/stability/{case}/stability.nc).

The surface dataset of one run is ``rhodsph.levelset.surface(run)`` (the level set belongs there).
"""
from __future__ import annotations

import math

import numpy as np

from .errors import InputError
from .io import ENERGY_UNITS, nondim, read, stamp
from .simulate import SERIES

RUN_SERIES = ("E_K", "E_C", "P_sigma", "P_corr", "P_v", "P_N", "P_diss", "Q_diss", "W_sigma", "W_corr", "E_tot", "dt")
SURFACE_SERIES = {"L_F": "L_F", "E_sigma": "E_sigma", "L_SPH": "L_SPH", "L_shepard": "L_shepard",
                  "n_drops": "n_drops", "W_sigma": "W_sigma_snap", "gap": "gap",
                  "E_sigma_drops": "E_sigma_drops", "gap_drops": "gap_drops", "n_fragments": "n_fragments"}
PER_RUN = ("wall_time_s", "n_steps", "n_particles", "particle_steps_per_s", "threads", "dx")
SCENE_ATTRS = ("U_ref", "U0", "t0", "dE", "E_sigma0", "E_sigma_inf", "R_W", "a", "mode", "A0",
               "omega2", "period")
SHARED_ATTRS = ("case", "scheme", "Re", "We", "sigma", "mu", "c0", "cfl", "kernel_ratio", "rho0",
                "shifting", "limiter", "riemann_beta", "delta", "csf_corrections", "initial_pressure", "t_end")
# attributes of the series a run from before their introduction lacks (the run's own are copied)
SERIES_FALLBACK = {
    "P_corr": SERIES["P_corr"],
    "W_corr": SERIES["W_corr"],
    "W_sigma_snap": ("work of the CSF surface-tension force W_sigma at the level-set snapshot times", ENERGY_UNITS),
}
COUNTS = ("n_steps", "n_particles", "threads")  # per-run integers (-1 where a run does not say)


def closure_error(run):
    """Energy closure of a run, max|E_tot - E_tot(0)|/dE over its finite rows (NaN if none)."""
    e = np.asarray(run["E_tot"].values, float)
    e = e[np.isfinite(e)]
    dE = float(run.attrs.get("dE", 1.0)) or 1.0
    return float(np.max(np.abs(e - e[0])) / dE) if e.size else math.nan


def _last_finite(a):
    a = np.asarray(a, float)
    ok = np.flatnonzero(np.isfinite(a))
    return float(a[ok[-1]]) if ok.size else math.nan


def energy_dataset(runs, surfaces, n_t=1001, label=None, variant=None):
    """Merge the run and surface datasets of one case and variant (one pair per N) along a
    dimension ``N``: run series on a common grid of ``n_t`` times from 0 to t_end, surface
    series on the union of the snapshot times, NaN where a run did not reach."""
    import xarray as xr

    runs, surfaces = list(runs), list(surfaces)
    if len(runs) != len(surfaces) or not runs:
        raise InputError(f"need one surface per run, got {len(runs)} runs and {len(surfaces)} surfaces")
    pairs = sorted(zip(runs, surfaces), key=lambda p: int(p[0].attrs["N"]))
    Ns = [int(r.attrs["N"]) for r, _ in pairs]
    if len(set(Ns)) != len(Ns):
        raise InputError(f"the runs of one energy dataset need distinct N, got {Ns}")
    first = pairs[0][0].attrs
    for r, _ in pairs:
        for k in ("case", "scheme", "Re", "We", "c0", "cfl"):
            if k in first and r.attrs.get(k) != first[k]:
                raise InputError(f"runs of one energy dataset differ in {k}: {first[k]!r} and {r.attrs.get(k)!r}")
    t_end = max(float(r.attrs["t_end"]) for r, _ in pairs)
    t = np.linspace(0.0, t_end, int(n_t))
    t_snap = np.unique(np.round(np.concatenate([s["t_snap"].values for _, s in pairs]), 9))

    data = {name: np.full((len(Ns), t.size), np.nan) for name in RUN_SERIES}
    snap = {name: np.full((len(Ns), t_snap.size), np.nan) for name in SURFACE_SERIES.values()}
    scalars = {name: np.zeros(len(Ns)) for name in PER_RUN + ("t_reached", "closure_error", "gap_end")}
    scalars.update({name: np.full(len(Ns), -1, dtype=np.int64) for name in COUNTS})
    strings = {name: [] for name in ("status", "status_reason", "config_json")}
    for i, (r, s) in enumerate(pairs):
        rt = np.asarray(r["t"].values, float)
        reach = t <= rt[-1] + 1e-9 * t_end
        for name in RUN_SERIES:
            if name not in r:  # a run from before the series existed (P_corr, W_corr): NaN
                continue
            data[name][i, reach] = np.interp(t[reach], rt, np.asarray(r[name].values, float))
        idx = np.searchsorted(t_snap, np.round(s["t_snap"].values, 9))
        for src, dst in SURFACE_SERIES.items():
            if src in s:
                snap[dst][i, idx] = np.asarray(s[src].values, float)
        for name in PER_RUN:
            scalars[name][i] = int(r.attrs.get(name, -1)) if name in COUNTS else float(r.attrs.get(name, math.nan))
        scalars["t_reached"][i] = float(rt[-1])
        scalars["closure_error"][i] = closure_error(r)
        scalars["gap_end"][i] = _last_finite(s["gap"].values)
        for name in strings:
            strings[name].append(str(r.attrs.get(name, "")))

    def series(name, src, dim, source_name=None):
        a = src[name]
        return (("N", dim), a, _series_attrs(pairs[0][0] if dim == "t" else pairs[0][1], name, source_name))

    variables = {name: series(name, data, "t") for name in RUN_SERIES}
    variables.update({dst: series(dst, snap, "t_snap", src) for src, dst in SURFACE_SERIES.items()})
    meta = {  # (long_name, units) for the wall-clock quantities, (long_name, scale) otherwise
        "wall_time_s": ("wall time of the run", "s"), "n_steps": ("time steps", "1"),
        "n_particles": ("particles", "1"), "particle_steps_per_s": ("particle-steps per second", "1/s"),
        "threads": ("threads of the run", "1"), "dx": ("lattice spacing", "R"),
        "t_reached": ("time reached (t_end unless unstable)", "R/U_ref"),
        "closure_error": ("energy closure max|E_tot - E_tot(0)|/dE", "1"),
        "gap_end": ("gap at the last good snapshot", "1"),
    }
    for name, (long_name, units) in meta.items():
        attrs = ({"long_name": long_name, "units": units} if name in ("wall_time_s", "particle_steps_per_s")
                 else nondim(long_name, units))
        variables[name] = ("N", scalars[name], attrs)
    variables["status"] = ("N", np.array(strings["status"], dtype=object), {"long_name": "run status"})
    variables["status_reason"] = ("N", np.array(strings["status_reason"], dtype=object),
                                  {"long_name": "why the run stopped early (empty when complete)"})
    variables["config_json"] = ("N", np.array(strings["config_json"], dtype=object),
                                {"long_name": "all run options of the run, as JSON"})
    ds = xr.Dataset(variables, coords={
        "N": ("N", np.array(Ns, dtype=np.int64), {"long_name": "resolution R/dx", "units": "1"}),
        "t": ("t", t, nondim("time of the energy series", "R/U_ref")),
        "t_snap": ("t_snap", t_snap, nondim("time of the level-set snapshot", "R/U_ref")),
    })
    for name in ("n_drops", "n_fragments"):  # a count: stored as an integer, -1 (read back as NaN) where a run has no snapshot
        ds[name].encoding.update(dtype="int32", _FillValue=-1)
    # the scene constants of the finest run (t0 and R_W depend on N: also kept per N)
    finest = pairs[-1][0].attrs
    attrs = {k: finest[k] for k in SHARED_ATTRS + SCENE_ATTRS if k in finest}
    for k in ("t0", "R_W"):
        if all(k in r.attrs for r, _ in pairs):
            ds[f"{k}_N"] = ("N", np.array([float(r.attrs[k]) for r, _ in pairs]),
                            nondim(f"scene constant {k} of each run", "R/U_ref" if k == "t0" else "R"))
    attrs.update(label=label or str(first.get("case")), variant=variant or str(first.get("scheme")),
                 scene=str(first.get("case")), n_runs=len(Ns))
    ds.attrs.update(attrs)
    stamp(ds, f"rhodsph energy dataset: {attrs['label']}, {attrs['variant']}, N = {', '.join(map(str, Ns))}")
    return ds


def _series_attrs(ds, name, source_name=None):
    """long_name, units and scale of a series: the run's or surface's own (``source_name`` there),
    else those of SERIES_FALLBACK; units "1" with the scale (io.nondim) for files written before."""
    if name in SERIES_FALLBACK and (source_name not in (None, name) or name not in ds.variables):
        return nondim(*SERIES_FALLBACK[name])
    src = ds[source_name or name].attrs if (source_name or name) in ds.variables else {}
    if "long_name" in src:
        scale = src.get("scale", src.get("units", "1"))
        return nondim(src["long_name"], scale)
    return nondim(name, ENERGY_UNITS)


def stability_dataset(runs, schemes, N, c0, cfl, t_end=None):
    """The stability map of the short runs on (scheme, N, c0, cfl); ``stable`` is 1 for a
    complete run, 0 for an unstable one and -1 where no run was given. A run that completed but
    whose last state has clumped (analysis.clumped_fraction above analysis.CLUMP_FRACTION: the
    tensile instability, which trips no guard) counts as failed too, with that reason."""
    import xarray as xr

    from .analysis import CLUMP_DISTANCE, CLUMP_FRACTION, clumped_fraction

    shape = (len(schemes), len(N), len(c0), len(cfl))
    stable = np.full(shape, -1, dtype=np.int8)
    t_reached = np.full(shape, np.nan)
    n_steps = np.full(shape, -1, dtype=np.int64)
    wall = np.full(shape, np.nan)
    closure = np.full(shape, np.nan)
    reason = np.full(shape, "", dtype=object)
    clumped = np.full(shape, np.nan)
    runs = list(runs)
    for r in runs:
        a = r.attrs
        try:
            key = (list(schemes).index(a["scheme"]), list(N).index(int(a["N"])),
                   _index(c0, a["c0"]), _index(cfl, a["cfl"]))
        except ValueError:
            raise InputError(f"a run of {a.get('case')} with scheme {a['scheme']}, N {a['N']}, c0 {a['c0']}, "
                             f"cfl {a['cfl']} is not on the map's grid") from None
        stable[key] = 1 if a["status"] == "complete" else 0
        reason[key] = str(a.get("status_reason", ""))
        t_reached[key] = float(r["t"].values[-1])
        if "x" in r and "t_snap" in r.dims:  # the last state: has the tensile instability clumped it?
            clumped[key] = clumped_fraction(r["x"].values[-1], r["y"].values[-1], float(a["dx"]))
            if stable[key] == 1 and clumped[key] > CLUMP_FRACTION:
                stable[key] = 0
                reason[key] = (f"tensile clumping: {100 * clumped[key]:.0f} % of the particles within "
                               f"{CLUMP_DISTANCE:g} dx of another at t = {t_reached[key]:.4g}")
        n_steps[key] = int(a.get("n_steps", -1))
        wall[key] = float(a.get("wall_time_s", math.nan))
        closure[key] = closure_error(r)
        case = a["case"]
        scene = {k: a[k] for k in ("Re", "We", "case") if k in a}
    dims = ("scheme", "N", "c0", "cfl")
    ds = xr.Dataset(
        {
            "stable": (dims, stable, {"long_name": "1 stable (reached t_end), 0 unstable, -1 not run", "units": "1"}),
            "status_reason": (dims, reason, {"long_name": "why the run stopped"}),
            "t_reached": (dims, t_reached, nondim("time reached", "R/U_ref")),
            "n_steps": (dims, n_steps, {"long_name": "time steps", "units": "1"}),
            "wall_time_s": (dims, wall, {"long_name": "wall time", "units": "s"}),
            "closure_error": (dims, closure, {"long_name": "energy closure max|E_tot - E_tot(0)|/dE", "units": "1"}),
            "clumped_fraction": (dims, clumped, {"long_name": f"share of the particles of the last state within "
                                                              f"{CLUMP_DISTANCE:g} dx of another", "units": "1"}),
        },
        coords={
            "scheme": ("scheme", np.array(list(schemes), dtype=object), {"long_name": "SPH scheme (rhodsph.options.SCHEMES)"}),
            "N": ("N", np.array(N, dtype=np.int64), {"long_name": "resolution R/dx", "units": "1"}),
            "c0": ("c0", np.array(c0, float), nondim("numerical sound speed", "U_ref")),
            "cfl": ("cfl", np.array(cfl, float), {"long_name": "CFL number", "units": "1"}),
        },
    )
    if runs:
        ds.attrs.update(scene)
        ds.attrs["case"] = case
    if t_end is not None:
        ds.attrs["t_end"] = float(t_end)
    ds.attrs.update(clump_distance_dx=CLUMP_DISTANCE, clump_fraction_limit=CLUMP_FRACTION)
    return stamp(ds, "rhodsph stability map: short runs on scheme x N x c0 x cfl")


def _index(values, v):
    for i, x in enumerate(values):
        if math.isclose(float(x), float(v), rel_tol=1e-9):
            return i
    raise ValueError(v)


# ---------------------------------------------------------------------------------------------
# the same from files (what the workflow scripts and the documented figures.energy_dataset take)
# ---------------------------------------------------------------------------------------------
def energy_dataset_from_files(runs, surfaces, **kw):
    """``energy_dataset`` of run and surface files (paths, one pair per N); the runs' snapshot
    fields are not read."""
    return energy_dataset([read(r, drop_snapshots=True) for r in runs],
                          [read(s) for s in surfaces], **kw)


def stability_dataset_from_files(runs, schemes, N, c0, cfl, t_end=None):
    """``stability_dataset`` of short-run files (paths); their last states are read for the
    clumping test (a stability run keeps only its first and last state)."""
    return stability_dataset([read(r) for r in runs], schemes, N, c0, cfl, t_end)


__all__ = ["energy_dataset", "stability_dataset", "energy_dataset_from_files", "stability_dataset_from_files",
           "open_dataset", "closure_error"]
