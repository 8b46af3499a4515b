"""The figures of issue 16: fig1 (coalescence, early stages) and the speed-accuracy figure's
validation panels, on small synthetic datasets with known answers, and their PNGs byte for byte
reproducible from the same files."""
from __future__ import annotations

import math

import numpy as np
import pytest
import xarray as xr

from rhodsph import figures, io
from rhodsph.errors import InputError


def _coalescence_run(N=12, snapshots=13, t_end=1.2, particles=300):
    """Two discs of particles; |u| grows at the contact line x = 0 with time."""
    rng = np.random.default_rng(0)
    r, th = np.sqrt(rng.uniform(0, 1, particles // 2)), rng.uniform(0, 2 * np.pi, particles // 2)
    x0 = np.concatenate([r * np.cos(th) - 1.05, r * np.cos(th) + 1.05])
    y0 = np.concatenate([r * np.sin(th), r * np.sin(th)])
    ts = np.linspace(0.0, t_end, snapshots + 1)
    x = np.stack([x0 * (1 - 0.02 * t) for t in ts])
    y = np.stack([y0 for _ in ts])
    u = np.stack([t * np.exp(-x0 ** 2 / 0.05) for t in ts])
    t = np.linspace(0, t_end, 50)
    snap = {n: (("t_snap", "particle"), v, {"units": "1", "long_name": n})
            for n, v in dict(x=x, y=y, u=u, v=0 * u, p=0 * u, rho=1 + 0 * u).items()}
    ds = xr.Dataset({**snap, "E_tot": ("t", 1 + 0 * t, {"units": "1", "long_name": "E_tot"}),
                     "E_K": ("t", np.exp(-t), {"units": "1", "long_name": "E_K"}),
                     "m": ("particle", np.full(x0.size, 0.01), {"units": "1", "long_name": "m"})},
                    coords={"t": t, "t_snap": ts})
    ds.attrs.update(case="coalescence", N=N, Re=242.0, We=0.5857864376269049, scheme="rhod", t0=2.0 / N,
                    U_ref=1.0, status="complete", status_reason="", dE=1.0)
    return ds


def _validation(ref, errors, second=None, unstable=()):
    """A validation dataset of three schemes x N = 10, 20, 40 with the given errors."""
    Ns = [10, 20, 40]
    schemes = ["rhod", "delta-plus", "plain"]
    err = np.array(errors, float)
    steps = np.array([[100 * n * n * n for n in Ns]] * 3)
    status = np.full((3, 3), "complete", dtype=object)
    for i, j in unstable:
        status[i, j] = "unstable"
    data = {"error": (("scheme", "N"), err, {"units": "1", "long_name": "e"}),
            "particle_steps": (("scheme", "N"), steps, {"units": "1", "long_name": "ps"}),
            "wall_time_s": (("scheme", "N"), steps * 1e-5, {"units": "s", "long_name": "w"}),
            "status": (("scheme", "N"), status.astype(str), {"long_name": "s"})}
    if second is not None:
        name = "error_extent" if ref == "elliptical-drop" else "error_gamma"
        data[name] = (("scheme", "N"), np.array(second, float), {"units": "1", "long_name": "e2"})
    ds = xr.Dataset(data, coords={"scheme": schemes, "N": Ns})
    ds.attrs["validation_reference"] = ref
    return ds


@pytest.fixture
def validation_files(tmp_path):
    out = []
    for ref, err, second, bad in [
        ("elliptical-drop", [[0.02, 0.004, 0.001]] * 3, [[0.05, 0.02, 0.01]] * 3, ()),
        ("capillary-oscillation", [[0.03, 0.01, 0.003], [0.02, 0.008, 0.002], [0.05, 0.02, 0.01]],
         [[0.7, 0.4, 0.2]] * 3, [(2, 2)]),
        ("static-drop", [[0.1, 0.06, 0.04]] * 3, None, ())]:
        p = tmp_path / f"{ref}.nc"
        io.write(_validation(ref, err, second, bad), p)
        out.append(p)
    return out


def test_fig1_picks_the_snapshots_nearest_to_the_instants(tmp_path):
    run = _coalescence_run()
    p = tmp_path / "run.nc"
    io.write(run, p)
    outs = [tmp_path / "fig1.png", tmp_path / "fig1.pdf"]
    info = figures.draw("fig1", [p], outs)
    assert outs[0].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and outs[1].read_bytes()[:5] == b"%PDF-"
    ts = run["t_snap"].values - 2.0 / 12  # (t - t0) of the snapshots: -0.17, -0.07, 0.03, 0.13, ...
    want = [ts[int(np.argmin(np.abs(ts - t)))] for t in figures.FIG1_INSTANTS]
    assert info["times"] == pytest.approx(list(dict.fromkeys(want)))
    assert info["N"] == 12 and info["vmax"] == pytest.approx(np.percentile(
        np.hypot(run["u"].values, 0)[[int(np.argmin(np.abs(ts - t))) for t in dict.fromkeys(want)]],
        figures.FIG1_SPEED_PERCENTILE), rel=0.2)
    info = figures.draw("fig1", [p], tmp_path / "b.png", instants=[0.5])
    assert len(info["times"]) == 1 and info["times"][0] == pytest.approx(ts[int(np.argmin(np.abs(ts - 0.5)))])
    with pytest.raises(InputError, match="instants"):
        figures.draw("fig1", [p], tmp_path / "c.png", instants="early")


def test_fig1_needs_a_run(validation_files, tmp_path):
    with pytest.raises(InputError, match="run dataset"):
        figures.draw("fig1", validation_files[:1], tmp_path / "x.png")


def test_speed_accuracy_validation_panels(validation_files, tmp_path):
    outs = [tmp_path / "sa.png", tmp_path / "sa.pdf"]
    info = figures.draw("speed-accuracy", validation_files, outs, tolerance=0.005)
    assert outs[0].stat().st_size > 5000 and outs[1].read_bytes()[:5] == b"%PDF-"
    c = info["choices"]
    assert set(c) == {"elliptical-drop", "capillary-oscillation", "static-drop"}  # no energy panels
    assert c["elliptical-drop"][2] == 20 and c["elliptical-drop"][0] == pytest.approx(100 * 20 ** 3)
    assert c["capillary-oscillation"][1:3] == ("delta-plus", 40)  # 0.002; plain N = 40 unstable
    assert c["static-drop"] is None
    with pytest.raises(InputError, match="cost"):
        figures.draw("speed-accuracy", validation_files, tmp_path / "x.png", cost="dollars")


def test_new_figures_are_byte_reproducible(validation_files, tmp_path):
    run = tmp_path / "run.nc"
    io.write(_coalescence_run(), run)
    for name, inputs in (("fig1", [run]), ("speed-accuracy", validation_files)):
        a, b = tmp_path / f"{name}_1.png", tmp_path / f"{name}_2.png"
        figures.draw(name, inputs, a)
        figures.draw(name, inputs, b)
        assert a.read_bytes() == b.read_bytes(), name
