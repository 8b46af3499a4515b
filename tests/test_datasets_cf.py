"""The files a real (tiny) run writes: UDUNITS-valid units ("1" with the scale as an attribute,
or a wall-clock unit), a long_name for every variable that is not its own name, one time
dimension per meaning (``t`` for the series, ``t_snap`` for the snapshots) across the run,
surface and energy datasets, counts stored as integers, and, where the `cfchecker` package and
the UDUNITS-2 library are installed, zero CF errors."""
from __future__ import annotations

import importlib.util
import subprocess
import sys

import netCDF4
import numpy as np
import pytest

import rhodsph
from rhodsph import cases, datasets, io, levelset

UDUNITS_OK = {"1", "s", "1/s"}  # what the project writes; each a valid UDUNITS-2 string


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("cf")
    run = rhodsph.simulate(cases.oscillating_drop(N=8), t_end=0.2, snapshots=2, path=d / "run.nc", progress=False)
    surf = levelset.surface(io.read(d / "run.nc"))
    io.write(io.stamp(surf, surf.attrs["title"]), d / "surface.nc")
    io.write(datasets.energy_dataset([io.read(d / "run.nc")], [io.read(d / "surface.nc")]), d / "energy.nc")
    io.write(datasets.stability_dataset([run], ["rhod"], [8], [20.0], [1.0]), d / "stability.nc")
    return {name: d / f"{name}.nc" for name in ("run", "surface", "energy", "stability")}


@pytest.mark.parametrize("name", ["run", "surface", "energy", "stability"])
def test_every_variable_has_udunits_units_and_a_real_long_name(files, name):
    with netCDF4.Dataset(files[name]) as nc:
        assert nc.getncattr("Conventions") == "CF-1.8"
        for var in nc.variables.values():
            attrs = set(var.ncattrs())
            assert "long_name" in attrs and var.long_name != var.name, (name, var.name)
            if var.dtype == "S1" or var.dtype is str:  # text: no units
                continue
            assert var.units in UDUNITS_OK, (name, var.name, var.units)
            if var.units == "1" and "scale" in attrs:  # a dimensional quantity made non-dimensional
                scale = var.getncattr("scale")  # (netCDF4.Variable.scale is its auto-scaling switch)
                assert any(s in scale for s in ("R", "rho0", "U_ref")), (name, var.name, scale)


def test_energies_keep_their_scale(files):
    run = io.read(files["run"], drop_snapshots=True)
    assert run["E_K"].attrs["units"] == "1" and run["E_K"].attrs["scale"] == "rho0 U_ref^2 R^2"
    assert run["P_sigma"].attrs["scale"] == "rho0 U_ref^3 R" and run["t"].attrs["scale"] == "R/U_ref"


def test_one_time_dimension_per_meaning(files):
    run, surf, energy = (io.read(files[n]) for n in ("run", "surface", "energy"))
    for ds in (run, surf, energy):
        assert "snapshot" not in ds.dims
        assert ds["t_snap"].dims == ("t_snap",)
    assert run["x"].dims == ("t_snap", "particle") and surf["L_F"].dims == ("t_snap",)
    assert run["E_K"].dims == ("t",) and energy["E_K"].dims == ("N", "t") and energy["gap"].dims == ("N", "t_snap")
    t1 = float(run["t_snap"][1])
    np.testing.assert_array_equal(run.sel(t_snap=t1)["x"].values, run["x"].values[1])
    assert float(surf.sel(t_snap=t1)["L_F"]) == float(surf["L_F"].values[1])


def test_counts_are_integers_on_file(files):
    with netCDF4.Dataset(files["energy"]) as nc:
        for name in ("n_steps", "n_particles", "threads", "n_drops"):
            assert nc[name].dtype.kind == "i", (name, nc[name].dtype)
    with netCDF4.Dataset(files["surface"]) as nc:
        assert nc["n_drops"].dtype.kind == "i"
    energy = io.read(files["energy"])
    assert int(energy["n_steps"][0]) == io.read(files["run"]).attrs["n_steps"] > 0
    assert energy["n_drops"].values[0, 0] == 1  # a count, read back as the count


def test_a_run_written_with_the_old_snapshot_dimension_reads_with_t_snap(files, tmp_path):
    old = io.read(files["run"]).swap_dims(t_snap="snapshot")
    old.to_netcdf(tmp_path / "old.nc", engine="netcdf4")
    back = io.read(tmp_path / "old.nc")
    assert back["x"].dims == ("t_snap", "particle")
    assert "t_snap" not in io.read(tmp_path / "old.nc", drop_snapshots=True).dims


CF_TABLES = {  # minimal local tables: the checker fetches the official ones from the web otherwise
    "sn.xml": '<?xml version="1.0"?><standard_name_table><version_number>84</version_number>'
              '<last_modified>2024-01-01T00:00:00Z</last_modified><institution>-</institution><contact>-</contact>'
              '<entry id="time"><canonical_units>s</canonical_units><grib></grib><amip></amip>'
              '<description>time</description></entry></standard_name_table>',
    "area.xml": '<?xml version="1.0"?><area_type_table><version_number>10</version_number><date>2024-01-01</date>'
                '<entry id="all_area_types"><description>-</description></entry></area_type_table>',
    "region.xml": '<?xml version="1.0"?><standard_region_names><version_number>4</version_number><date>2024</date>'
                  '<entry id="global"></entry></standard_region_names>',
}


@pytest.mark.skipif(importlib.util.find_spec("cfchecker") is None,
                    reason="cfchecker (pip) with the UDUNITS-2 library (apt: libudunits2-0) not installed")
@pytest.mark.parametrize("name", ["run", "surface", "energy", "stability"])
def test_cfchecker_finds_no_error(files, name, tmp_path):
    for f, text in CF_TABLES.items():
        (tmp_path / f).write_text(text)
    proc = subprocess.run([sys.executable, "-m", "cfchecker.cfchecks", "-v", "1.8", "-s", str(tmp_path / "sn.xml"),
                           "-a", str(tmp_path / "area.xml"), "-r", str(tmp_path / "region.xml"), str(files[name])],
                          capture_output=True, text=True, timeout=300)
    assert "ERRORS detected: 0" in proc.stdout, proc.stdout[-3000:] + proc.stderr[-2000:]
