"""The pipeline continues killed runs from their checkpoints, and plans long runs in segments
that fit the queue's time limit (the dry run says how many)."""
from __future__ import annotations

import re

import numpy as np
import pytest
import xarray as xr
import yaml

from test_workflow import _copy_workflow, _snakemake

def tiny_config(wf):
    """The smoke study, with a checkpoint after every step and its own results folder."""
    cfg = yaml.safe_load((wf / "config" / "smoke.yaml").read_text())
    cfg.update(results="results/tiny", checkpoint_minutes=1e-5)
    (wf / "config" / "tiny.yaml").write_text(yaml.safe_dump(cfg))
    return cfg


@pytest.mark.slow
def test_a_killed_run_job_resumes_from_its_checkpoint(tmp_path):
    wf = _copy_workflow(tmp_path)
    cfg = tiny_config(wf)
    target = "results/tiny/coalescence/rhod/N10/run.nc"
    t_end, snaps = cfg["cases"]["coalescence"]["t_end"], cfg["cases"]["coalescence"]["snapshots"]
    # every attempt SIGKILLs itself right after its 5th checkpoint: the first at step 5; the
    # rule's retry resumes from there and is killed at step 10
    import os

    os.environ["RHODSPH_FAULT"] = "kill-after-checkpoint:5"
    try:
        p = _snakemake(wf, target, "-j1", "--configfile", "config/tiny.yaml", check=False)
    finally:
        del os.environ["RHODSPH_FAULT"]
    assert p.returncode != 0
    out = wf / target
    assert not out.exists()
    ckpts = sorted((wf / (target + ".ckpt")).glob("step-*.npz"))
    assert [c.name for c in ckpts] == ["step-0000000009.npz", "step-0000000010.npz"]
    # the rerun carries on from step 10 (its log says so) and finishes
    _snakemake(wf, target, "-j1", "--configfile", "config/tiny.yaml")
    log = (wf / "results/tiny/coalescence/rhod/N10/logs/run.log").read_text()
    assert re.search(r"resumed .* from its checkpoint at t = [0-9.e-]+ \(step 10\)", log), log
    assert not (wf / (target + ".ckpt")).exists()
    # the same run (the case the workflow built: the variant's options, quarter symmetry),
    # never interrupted, gives the same numbers
    import rhodsph
    from rhodsph import cases, io

    case = cases.Case.from_dataset(io.read(wf / "results/tiny/coalescence/rhod/N10/case.nc"))
    assert case.options["symmetry"] == "quarter"  # config.yaml's rhod variant
    ref = rhodsph.simulate(case, t_end=t_end, snapshots=snaps, progress=False)
    with xr.open_dataset(out, engine="netcdf4") as run:
        for v in ("E_tot", "W_sigma", "x", "u", "rho"):
            assert np.array_equal(run[v].values, ref[v].values), v


def test_dry_run_shows_the_segments_of_long_runs(tmp_path):
    wf = _copy_workflow(tmp_path)
    p = _snakemake(wf, "-n", "figures", "--configfile", "config/paper.yaml")
    text = p.stdout + p.stderr
    # N = 800 coalescence: ~50 h at the paper config's 32 threads, in jobs of at most 24 h
    m = re.search(r"run coalescence/rhod/N800: about (\d+) h in (\d+) jobs of at most 24 h", text)
    assert m, text[-3000:]
    hours, jobs = int(m.group(1)), int(m.group(2))
    assert jobs == -(-hours // 22.8) or jobs == -(-hours // 22.8) + 1  # 24 h less the 5 % margin
    runtimes = [int(r) for r in re.findall(r"runtime=(\d+)", text)]
    assert max(runtimes) == 1440  # no job asks for more than the limit
    # a queue limit of 12 h: more, shorter jobs
    cfg = yaml.safe_load((wf / "config" / "paper.yaml").read_text())
    cfg["wall_limit_minutes"] = 720
    (wf / "config" / "paper12h.yaml").write_text(yaml.safe_dump(cfg))
    p = _snakemake(wf, "-n", "figures", "--configfile", "config/paper12h.yaml")
    m12 = re.search(r"run coalescence/rhod/N800: about (\d+) h in (\d+) jobs of at most 12 h", p.stdout + p.stderr)
    assert m12 and int(m12.group(1)) == hours and int(m12.group(2)) > jobs
