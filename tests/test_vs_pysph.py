"""The side-by-side benchmark against PySPH (benchmarks/vs_pysph.py) without PySPH: its results
file drawn by the speed-accuracy figure (a panel with one curve per code, found by its line
labels), the reader's errors naming the bad key, the benchmark's measures and particle-count
match, its clear error when PySPH is missing, and the pipeline adding the file to the figure's
inputs only where it exists."""
from __future__ import annotations

import importlib.util
import json
import math
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from rhodsph import cases, figures, validation
from rhodsph.errors import InputError

REPO = Path(__file__).resolve().parents[1]


def _bench():
    spec = importlib.util.spec_from_file_location("vs_pysph", REPO / "benchmarks" / "vs_pysph.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _run(code, res, n, wall, err, status="complete"):
    return {"code": code, "resolution_name": "nx" if code == "pysph" else "N", "resolution": res,
            "n_particles": n, "wall_time_s": wall, "particle_steps": 100 * n, "status": status,
            **{k: None if err is None else -f * err for k, f in
               (("error_max", 2.0), ("error_max_half", 1.0), ("error_moment", 0.5))}}


def _results(tmp_path, runs=None, **extra):
    runs = runs if runs is not None else [
        _run("pysph", 20, 1264, 2.0, 0.020), _run("pysph", 40, 5025, 15.0, 0.010),
        _run("rhodsph", 20, 1257, 1.0, 0.004), _run("rhodsph", 40, 5027, 10.0, 0.0008)]
    res = {"benchmark": "vs_pysph", "codes": {"pysph": "PySPH 1.0b2", "rhodsph": "rhodsph"},
           "scene": {"A0_t_end": 0.76, "c0_over_A0R": 14.0}, "runs": runs, **extra}
    p = tmp_path / "vs_pysph.json"
    p.write_text(json.dumps(res))
    return p


@pytest.fixture
def labels(monkeypatch):
    """The line labels of every figure saved while the test runs."""
    seen = []
    save = figures._save

    def record(fig, output):
        seen.extend(line.get_label() for ax in fig.axes for line in ax.get_lines())
        return save(fig, output)

    monkeypatch.setattr(figures, "_save", record)
    return seen


def test_speed_accuracy_draws_one_curve_per_code_from_the_results(tmp_path, labels):
    info = figures.draw("speed-accuracy", [_results(tmp_path)], tmp_path / "sa.png", tolerance=0.005)
    assert (tmp_path / "sa.png").stat().st_size > 5000
    for code in ("PySPH 1.0b2", "rhodsph"):
        for _, name, _, _ in figures.VS_PYSPH_MEASURES:
            assert f"{code}: {name}" in labels
    # the cheapest within 0.5 %, by wall time (never particle-steps), on max coordinate + dx/2
    assert info["choices"]["vs-pysph"] == (1.0, "rhodsph", 20, pytest.approx(0.004))


def test_the_pysph_panel_joins_the_validation_panels(tmp_path, labels):
    import xarray as xr

    from rhodsph import io

    v = xr.Dataset({"error": (("scheme", "N"), [[0.02, 0.004]]), "error_extent": (("scheme", "N"), [[0.05, 0.02]]),
                    "particle_steps": (("scheme", "N"), [[1e5, 8e5]]), "wall_time_s": (("scheme", "N"), [[1.0, 8.0]]),
                    "status": (("scheme", "N"), [["complete", "complete"]])},
                   coords={"scheme": ["rhod"], "N": [10, 20]}, attrs={"validation_reference": "elliptical-drop"})
    vp = tmp_path / "elliptical-drop.nc"
    io.write(v, vp)
    info = figures.draw("speed-accuracy", [vp], tmp_path / "a.png")
    assert "vs-pysph" not in info["choices"] and not any("PySPH" in s for s in labels)
    info = figures.draw("speed-accuracy", [vp, _results(tmp_path)], tmp_path / "b.png")
    assert set(info["choices"]) == {"elliptical-drop", "vs-pysph"}
    assert any(s.startswith("PySPH 1.0b2:") for s in labels) and "rhod: second moments" in labels


def test_a_failed_run_is_crossed_out_not_chosen(tmp_path, labels):
    runs = [_run("pysph", 20, 1264, 2.0, 0.02), _run("rhodsph", 20, 1257, 1.0, 0.001, status="unstable: NaN"),
            _run("rhodsph", 40, 5027, None, None)]
    info = figures.draw("speed-accuracy", [_results(tmp_path, runs)], tmp_path / "c.png")
    assert info["choices"]["vs-pysph"][1:3] == ("PySPH 1.0b2", 20)


@pytest.mark.parametrize("edit, match", [
    (lambda r: r.pop("benchmark"), "not the results of benchmarks/vs_pysph.py"),
    (lambda r: r.update(runs=[]), "'runs'"),
    (lambda r: r["runs"][1].pop("error_max_half"), r"runs\[1\] lacks key\(s\) error_max_half"),
    (lambda r: r["runs"][0].update(wall_time_s="fast"), r"runs\[0\]\.wall_time_s must be a number"),
    (lambda r: r["runs"][0].update(n_particles=0), r"runs\[0\]\.n_particles must be a positive integer"),
    (lambda r: r.update(codes=["pysph"]), "'codes'"),
])
def test_the_reader_names_the_bad_key(tmp_path, edit, match):
    p = _results(tmp_path)
    res = json.loads(p.read_text())
    edit(res)
    p.write_text(json.dumps(res))
    with pytest.raises(InputError, match=match):
        figures.draw("speed-accuracy", [p], tmp_path / "x.png")
    p.write_text("{not json")
    with pytest.raises(InputError, match="not a JSON file"):
        figures.read_vs_pysph(p)


def test_the_benchmark_measures_and_matches_the_particle_count():
    bench = _bench()
    x, y, dx = cases.ring_disc(20)
    m = np.full(x.size, math.pi / x.size)
    e = bench.semi_major_errors(x, y, m, dx, 1e-9, 1.0)  # the disc at t ~ 0: a_exact = 1
    assert e["a_exact"] == pytest.approx(1.0)
    assert e["a_max_half"] == pytest.approx(e["a_max"] + dx / 2)
    assert abs(e["error_max_half"]) < 0.5 * dx and abs(e["error_moment"]) < 0.01
    # stretched along x (rhodsph's orientation) or along y (PySPH's): the same measures
    along_x = bench.semi_major_errors(2 * x, y / 2, m, dx, 0.5, 1.0)
    along_y = bench.semi_major_errors(y / 2, 2 * x, m, dx, 0.5, 1.0)
    assert along_x == pytest.approx(along_y) and along_x["a_max"] == pytest.approx(2 * float(np.max(x)))
    # PySPH's units (A0 = 100, t = 0.0076) and rhodsph's (A0 = 1, t = 0.76): the same ellipse
    a = bench.semi_major_errors(x, y, m, dx, 0.0076, 100.0)["a_exact"]
    assert a == pytest.approx(float(validation.elliptical_drop_axes([0.76])[1, 0]), rel=1e-8) and a > 1.5
    n40 = cases.ring_disc(40)[0].size
    assert bench.matched_N(n40 - 2, 40) == 40 and bench.matched_N(cases.ring_disc(38)[0].size, 40) == 38


def test_without_pysph_the_benchmark_says_how_to_install_it(tmp_path, monkeypatch):
    bench = _bench()
    real = importlib.util.find_spec
    monkeypatch.setattr(bench.importlib.util, "find_spec", lambda name, *a: None if name == "pysph" else real(name, *a))
    with pytest.raises(SystemExit, match=r"pip install -e '\.\[bench\]'"):
        bench.main(["--nx", "10", "--out", str(tmp_path)])


def test_the_pipeline_adds_the_results_where_they_exist(tmp_path):
    wf = tmp_path / "wf"
    wf.mkdir()
    shutil.copy(REPO / "Snakefile", wf / "Snakefile")
    for d in ("workflow", "config", "profiles"):
        shutil.copytree(REPO / d, wf / d, ignore=shutil.ignore_patterns("__pycache__"))
    cmd = [sys.executable, "-m", "snakemake", "-n", "-p", "--forceall", "results/smoke/figures/speed-accuracy.png",
           "--configfile", "config/smoke.yaml"]

    def figure_inputs():
        out = subprocess.run(cmd, cwd=wf, capture_output=True, text=True, timeout=300)
        assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-3000:]
        job = out.stdout.split("rule figure:")[1].split("\n\n")[0]
        return job

    assert "vs_pysph.json" not in figure_inputs()
    (wf / "benchmarks" / "out").mkdir(parents=True)
    _results(wf / "benchmarks" / "out")
    assert "benchmarks/out/vs_pysph.json" in figure_inputs()
