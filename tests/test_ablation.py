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


def test_breakup_metrics_read_the_events_and_the_thread_before_break_up():
    runs, surfs = [], []
    for N in (10, 20):
        r = _run(N, "rhod", "oscillating-drop", snapshots=10)
        runs.append(r)
        surfs.append(_surface(r, drops=[1, 1, 1, 2, 2, 2, 1, 1, 1, 1, 1]))
    e = datasets.energy_dataset(runs, surfs, n_t=101, label="oscillating-drop", variant="default")
    m = ablation.table([e], runs=[runs[-1]])["oscillating-drop"]["default"]
    ts = runs[-1]["t_snap"].values
    assert m["t_breakup"] == pytest.approx(ts[3]) and m["t_reconnect"] == pytest.approx(ts[6])
    k = 2  # the last snapshot before break-up
    expect = analysis.thread_thickness(runs[-1]["x"].values[k], runs[-1]["y"].values[k], runs[-1].attrs["dx"])
    assert m["thread"] == pytest.approx(expect)
    assert m["gap_max"] == pytest.approx(20 ** -2.0)  # the synthetic gap before break-up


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
