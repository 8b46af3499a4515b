"""Reading and writing datasets: netCDF4 engine named explicitly, CF-style attributes, atomic
writes (temporary name in the same folder, then rename), zlib level 4 on snapshot variables."""
from __future__ import annotations

import datetime as _dt
import os
import tempfile
from pathlib import Path

import xarray as xr

from . import __version__, faults
from .errors import InputError, MissingInputError

ENGINE = "netcdf4"
# the scales of energies and powers (per unit depth), every dataset's (their units are "1": nondim)
ENERGY_UNITS = "rho0 U_ref^2 R^2"
POWER_UNITS = "rho0 U_ref^3 R"


def _encoding(ds):
    enc = {}
    for name, var in ds.variables.items():
        if var.ndim >= 1 and var.dtype.kind in "fiu":
            enc[name] = {"zlib": True, "complevel": 4}
            # a count held as float only for its NaN holes is stored as an integer with a fill value
            enc[name].update({k: var.encoding[k] for k in ("dtype", "_FillValue") if k in var.encoding})
        elif var.ndim >= 1 and var.dtype.kind in "OU":
            enc[name] = {"dtype": "S1"}  # strings as char arrays: CF checkers refuse netCDF-4 vlen strings
    return enc


def nondim(long_name, scale="1", **extra):
    """CF attributes of one variable of this non-dimensional project (R = rho0 = U_ref = 1): the
    UDUNITS unit "1" and, for a quantity that is not a pure number, the product of reference
    scales it is measured in as ``scale`` (e.g. "rho0 U_ref^2 R^2" for an energy per unit depth),
    so that CF checkers accept the units and a reader can still convert to dimensional values."""
    attrs = {"long_name": long_name, "units": "1"}
    if scale != "1":
        attrs["scale"] = scale
    attrs.update(extra)
    return attrs


def stamp(ds, title):
    """Add the global CF attributes every dataset of the project carries."""
    ds.attrs.setdefault("Conventions", "CF-1.8")
    ds.attrs["title"] = title
    ds.attrs["source"] = f"rhodsph {__version__}"
    ds.attrs["rhodsph_version"] = __version__
    now = _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")
    ds.attrs["history"] = (ds.attrs.get("history", "") + f"{now} written by rhodsph {__version__}\n")
    return ds


def umask_mode(path):
    """Give a file made by mkstemp (mode 0600) the mode a plain open() would: 0666 less the
    umask, so results on a shared file system are readable by the group as usual."""
    mask = os.umask(0)
    os.umask(mask)
    os.chmod(path, 0o666 & ~mask)


def write(ds, path):
    """Write ``ds`` to ``path`` atomically: a killed job never leaves a file that looks finished."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".part", dir=path.parent)
    os.close(fd)
    try:
        ds.to_netcdf(tmp, engine=ENGINE, encoding=_encoding(ds))
        if faults.due("kill-in-final-write"):
            faults.kill()
        umask_mode(tmp)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    for stale in path.parent.glob(f".{path.name}.*.part"):  # left by a writer that was killed
        stale.unlink(missing_ok=True)
    return path


def read(path, drop_snapshots=False):
    """Open a dataset fully into memory (the file is closed on return); the snapshot fields left
    out when only the series are needed (a run's snapshots are most of its size)."""
    path = Path(path)
    if not path.exists():
        raise MissingInputError(f"no such dataset: {path}")
    try:
        ds = xr.open_dataset(path, engine=ENGINE)
    except (OSError, ValueError) as exc:
        raise InputError(f"{path} is not a netCDF dataset ({exc})") from exc
    with ds:
        if "snapshot" in ds.dims and "t_snap" in ds.variables:  # a run written before t_snap was its dimension
            ds = ds.swap_dims({"snapshot": "t_snap"})
        if drop_snapshots and "t_snap" in ds.dims and "particle" in ds.dims:
            ds = ds.drop_dims("t_snap")
        return ds.load()
