"""rhodsph.report: the end-of-pipeline summary names every unstable run with its time and reason."""
from __future__ import annotations

import numpy as np
import xarray as xr

from rhodsph import io, report


def _run(path, status, t_last, reason=""):
    ds = xr.Dataset({"E_K": ("t", np.ones(5), io.nondim("kinetic energy", "rho0 U_ref^2 R^2"))},
                    coords={"t": ("t", np.linspace(0.0, t_last, 5), io.nondim("time", "R/U_ref"))})
    ds.attrs.update(status=status, status_reason=reason, t_end=2.0)
    io.write(ds, path)
    return path


def test_summary_lists_unstable_runs_with_time_and_reason(tmp_path):
    good = _run(tmp_path / "a" / "run.nc", "complete", 2.0)
    bad = _run(tmp_path / "b" / "run.nc", "unstable", 0.107, "density left [0.5, 1.5] rho0 at t = 0.107")
    short = [_run(tmp_path / f"s{k}.nc", s, 1.0, "x" if s == "unstable" else "") for k, s in
             enumerate(["unstable", "complete", "unstable"])]
    lines = report.summary([good, bad, tmp_path / "never" / "run.nc"], short)
    text = "\n".join(lines)
    assert lines[0].startswith("rhodsph: 1 of 3 production runs complete, 1 not made")
    unstable = [line for line in lines if "UNSTABLE" in line]
    assert len(unstable) == 1 and str(bad) in unstable[0] and "t = 0.107 of t_end = 2" in unstable[0]
    assert "density left [0.5, 1.5]" in unstable[0] and str(good) not in text
    assert "stability map: 2 of 3 short runs unstable" in lines[-1]


def test_an_unreadable_file_is_reported_not_raised(tmp_path):
    junk = tmp_path / "run.nc"
    junk.write_text("not netcdf")
    (line,) = [x for x in report.summary([junk]) if "UNREADABLE" in x]
    assert str(junk) in line
