"""The CSF ablation study (rhodsph.ablation): its variants, its metrics on synthetic datasets
whose answers are known, the claims table, and its place in the workflow."""
from __future__ import annotations

import math

import numpy as np
import pytest
import xarray as xr

from rhodsph import ablation, analysis, datasets
from rhodsph.options import DEFAULT_CSF

from test_figures import _pairs, _run, _surface


def test_variants_switch_each_default_correction_off_once():
    v = ablation.variants()
    assert v["default"] == list(DEFAULT_CSF) and v["bare"] == []
    off = {name[3:]: corr for name, corr in v.items() if name.startswith("no-")}
    assert set(off) == set(DEFAULT_CSF)
    for c, corr in off.items():
        assert set(DEFAULT_CSF) - set(corr) == {c}
    assert ablation.order(["bare", "no-band", "default", "other"]) == ["default", "no-band", "bare", "other"]


def test_coalescence_metrics_are_the_analysis_definitions():
    runs, surfs = _pairs("coalescence", "rhod")
    e = datasets.energy_dataset(runs, surfs, n_t=101, label="coalescence", variant="default")
    tab = ablation.table([e])
    m = tab["coalescence"]["default"]
    i = int(np.argmax(e["N"].values))
    assert m["N"] == 40 and m["status"] == "complete"
    g0, _ = analysis.contact_gap(e["t_snap"].values, e["gap"].values[i], float(e["t0_N"].values[i]))
    assert m["gap_contact"] == pytest.approx(g0)
    # the synthetic gap is constant after contact: no drift; W_sigma = 0.5 t dE peaks at t_end
    assert m["gap_range"] == pytest.approx(0.0, abs=1e-12)
    assert m["W_sigma_max"] == pytest.approx(0.5 * float(runs[-1].attrs["t_end"]))
    assert m["closure"] == pytest.approx(float(e["closure_error"].values[i]))


def _thread_run(run, part_at):
    """The synthetic run's snapshots replaced by a thread 40 dx long and 3 particles thick,
    whose middle column is emptied from snapshot ``part_at`` on (the particles part)."""
    dx = float(run.attrs["dx"])
    gx, gy = np.meshgrid(np.arange(40) * dx, np.arange(3) * dx)
    gx, gy = gx.ravel(), gy.ravel()
    n_t = run.sizes["t_snap"]
    X = np.repeat(gx[None], n_t, 0)
    Y = np.repeat(gy[None], n_t, 0)
    mid = np.isclose(gx, 20 * dx)
    X[part_at:, mid] = 0.0  # moved into the first column: the middle one is empty
    n = gx.size
    return run.drop_vars([v for v in run.data_vars if "particle" in run[v].dims]).assign(
        x=(("t_snap", "particle"), X), y=(("t_snap", "particle"), Y),
        m=("particle", np.full(n, dx * dx)))


def test_breakup_metrics_read_the_events_and_the_thread_before_break_up():
    runs, surfs = [], []
    for N in (10, 20):
        r = _run(N, "rhod", "oscillating-drop", snapshots=10)
        runs.append(r)
        surfs.append(_surface(r, drops=[1, 1, 1, 2, 2, 2, 1, 1, 1, 1, 1]))
    e = datasets.energy_dataset(runs, surfs, n_t=101, label="oscillating-drop", variant="default")
    ts = runs[-1]["t_snap"].values
    # the level set sees two drops from snapshot 3 on and one again from 6
    m = ablation.table([e], runs=[_thread_run(runs[-1], part_at=5)])["oscillating-drop"]["default"]
    assert m["t_breakup"] == pytest.approx(ts[3]) and m["t_reconnect"] == pytest.approx(ts[6])
    assert m["thread"] == pytest.approx(3.0)  # three rows: extent 2 dx, plus dx
    assert m["gap_max"] == pytest.approx(20 ** -2.0)  # the synthetic gap before break-up
    # the particles part at snapshot 2, before the level set sees it: that is the break-up
    m = ablation.table([e], runs=[_thread_run(runs[-1], part_at=2)])["oscillating-drop"]["default"]
    assert m["t_breakup"] == pytest.approx(ts[2]) and m["thread"] == pytest.approx(3.0)


def test_claims_and_markdown_mark_what_fails():
    assert ablation.holds("thread", 2.5) and not ablation.holds("thread", 4.0)
    assert not ablation.holds("t_reconnect", math.nan)  # no reconnection: the claim fails
    assert ablation.holds("W_sigma_max", 0.9) and not ablation.holds("W_sigma_max", 1.4)
    tab = {"coalescence": {
        "default": dict(gap_contact=0.4, gap_range=0.1, W_sigma_max=0.9, fragments=0.0, closure=1e-4,
                        status="complete", t_reached=6.1, N=20),
        "bare": dict(gap_contact=0.4, gap_range=1.5, W_sigma_max=1.4, fragments=12.0, closure=1e-4,
                     status="unstable", t_reached=1.2, N=20)}}
    md = ablation.markdown(tab)
    rows = {line.split("|")[1].strip(): line for line in md.splitlines() if line.startswith("| ")}
    assert "(x)" not in rows["default"]
    assert rows["bare"].count("(x)") == 3 and "unstable at t = 1.2" in rows["bare"]
