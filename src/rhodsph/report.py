"""The end-of-pipeline summary: which runs went unstable, when and why.

An unstable run is a valid output (its dataset says ``status="unstable"`` and keeps the last good
state), so Snakemake finishes without a word about it; the Snakefile's ``onsuccess:`` and
``onerror:`` handlers print ``summary(...)`` so that the console names every such run. Only the
attributes and the last time of each file are read (netCDF4 directly, no data loaded).
"""
from __future__ import annotations

import math
from pathlib import Path


def run_status(path):
    """{path, status, reason, t_reached, t_end} of one run dataset; status "missing" when the file
    does not exist (the job did not finish) and "unreadable" when it is not a run dataset."""
    import netCDF4

    path = Path(path)
    out = {"path": str(path), "status": "missing", "reason": "", "t_reached": math.nan, "t_end": math.nan}
    if not path.exists():
        return out
    try:
        with netCDF4.Dataset(path) as nc:
            out["status"] = str(nc.getncattr("status"))
            out["reason"] = str(nc.getncattr("status_reason")) if "status_reason" in nc.ncattrs() else ""
            out["t_end"] = float(nc.getncattr("t_end")) if "t_end" in nc.ncattrs() else math.nan
            t = nc.variables["t"]
            out["t_reached"] = float(t[t.shape[0] - 1]) if t.shape[0] else math.nan
    except (OSError, KeyError, AttributeError) as exc:
        out.update(status="unreadable", reason=str(exc))
    return out


def summary(production, short=()):
    """Lines for the console: every production run that is not complete (unstable, missing or
    unreadable), with the time it reached and its reason, and a count of the unstable short runs
    of the stability map (instability is what that map shows, so they are not listed one by one)."""
    prod = [run_status(p) for p in production]
    done = sum(r["status"] == "complete" for r in prod)
    missing = sum(r["status"] == "missing" for r in prod)
    lines = [f"rhodsph: {done} of {len(prod)} production runs complete"
             + (f", {missing} not made (not requested, or their job failed)" if missing else "")]
    for r in prod:
        if r["status"] == "unstable":
            lines.append(f"  UNSTABLE at t = {r['t_reached']:.4g} of t_end = {r['t_end']:.4g}: {r['path']}: {r['reason']}")
        elif r["status"] not in ("complete", "missing"):
            lines.append(f"  {r['status'].upper()}: {r['path']}" + (f": {r['reason']}" if r["reason"] else ""))
    short = [run_status(p) for p in short]
    if short:
        n_unstable = sum(r["status"] == "unstable" for r in short)
        n_missing = sum(r["status"] not in ("complete", "unstable") for r in short)
        lines.append(f"rhodsph: stability map: {n_unstable} of {len(short)} short runs unstable (as mapped)"
                     + (f", {n_missing} missing or unreadable" if n_missing else ""))
    return lines
