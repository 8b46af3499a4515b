"""The Snakemake pipeline: planning, lint, config validation, targeted reruns, which package
edits replan which jobs, the job logs, the smoke study end to end (its datasets carry the
interface.md variables and attributes), the SLURM profile.

Every test copies the workflow (Snakefile, workflow/, config/) into a temporary folder and runs
Snakemake there, so the repository's results/ and .snakemake/ are never touched.
"""
from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from rhodsph.figures import STUDY as STUDY_FIGURES
from rhodsph.options import CORRECTIONS, SCHEMES

REPO = Path(__file__).resolve().parents[1]
SNAKEMAKE = [sys.executable, "-m", "snakemake"]
RULES = ("run", "surface", "energy", "stability_run", "stability", "figure", "figures",
         "validation_run", "validation_errors", "movie")


def _copy_workflow(dst):
    dst = Path(dst)
    shutil.copy(REPO / "Snakefile", dst / "Snakefile")
    for d in ("workflow", "config", "profiles"):
        shutil.copytree(REPO / d, dst / d, ignore=shutil.ignore_patterns("__pycache__"))
    return dst


PINNED = "test-pinned-version"


def _snakemake(cwd, *args, check=True, timeout=600, version=PINNED, package=None):
    # the code version is pinned so that edits of src/rhodsph by others during the test session
    # do not rerun everything; test_solver_edit_reruns_the_physics checks the unpinned behaviour.
    # version=None leaves it unpinned; package: a folder holding a copy of the rhodsph package,
    # imported (and hashed) instead of the installed one
    env = dict(os.environ)
    env.pop("RHODSPH_CODE_VERSION", None)
    if version is not None:
        env["RHODSPH_CODE_VERSION"] = version
    if package is not None:
        env["PYTHONPATH"] = os.pathsep.join([str(package)] + ([env["PYTHONPATH"]] if env.get("PYTHONPATH") else []))
    proc = subprocess.run(SNAKEMAKE + list(args), cwd=cwd, capture_output=True, text=True, timeout=timeout, env=env)
    if check and proc.returncode != 0:
        raise AssertionError(f"snakemake {' '.join(args)} failed ({proc.returncode}):\n{proc.stdout[-4000:]}\n{proc.stderr[-4000:]}")
    return proc


def _job_counts(out):
    """{rule: count} from the 'Job stats' table of a dry run."""
    counts = {}
    m = re.search(r"Job stats:\n.*?\n-+\s+-+\n(.*?)\ntotal\s+(\d+)", out, re.S)
    if not m:
        return counts
    for line in m.group(1).splitlines():
        parts = line.split()
        if len(parts) == 2 and parts[1].isdigit():
            counts[parts[0]] = int(parts[1])
    return counts


def _planned_outputs(out):
    return re.findall(r"^\s+output: (.+)$", out, re.M)


@pytest.fixture(scope="module")
def wf(tmp_path_factory):
    return _copy_workflow(tmp_path_factory.mktemp("wf"))


def _config(wf, name):
    base = yaml.safe_load((wf / "config" / "config.yaml").read_text())
    if name == "config":
        return base
    over = yaml.safe_load((wf / "config" / f"{name}.yaml").read_text())

    def merge(a, b):
        for k, v in b.items():
            if isinstance(v, dict) and isinstance(a.get(k), dict):
                merge(a[k], v)
            else:
                a[k] = v
        return a

    return merge(base, over)


def _res(wf, name):
    """The results folder of config ``name`` (relative to the workflow copy)."""
    return _config(wf, name)["results"].rstrip("/")


@pytest.mark.parametrize("configfile", [None, "config/smoke.yaml", "config/paper.yaml"])
def test_dry_run_plans_every_rule(wf, configfile):
    """Every rule is planned, each variant at its resolutions, every output in the study's folder."""
    args = ["-n", "figures"] + (["--configfile", configfile] if configfile else [])
    proc = _snakemake(wf, *args)
    counts = _job_counts(proc.stdout + proc.stderr)
    assert set(counts) == set(RULES), counts
    cfg = _config(wf, Path(configfile).stem if configfile else "config")
    # each variant at its own resolutions where the case lists them (variant_N), else at N
    n_runs = sum(len(c.get("variant_N", {}).get(v, c["N"])) for c in cfg["cases"].values() for v in c["variants"])
    s = cfg["stability"]
    n_scenes = 1 if isinstance(s["case"], str) else len(s["case"])  # one map per stability case
    n_stab = n_scenes * len(s["schemes"]) * len(s["N"])  # one job per scene, scheme and N: its (c0, cfl) runs
    assert counts["run"] == counts["surface"] == n_runs
    assert counts["energy"] == sum(len(c["variants"]) for c in cfg["cases"].values())
    assert counts["stability_run"] == n_stab
    v = cfg["validation"]  # one job per reference and scheme: its runs at every N
    assert counts["validation_run"] == len(v["references"]) * len(v["schemes"]), counts
    assert counts["figure"] == len(STUDY_FIGURES) and counts["stability"] == n_scenes
    outs = _planned_outputs(proc.stdout + proc.stderr)
    res = cfg["results"].rstrip("/")
    for name in STUDY_FIGURES:
        assert any(f"{res}/figures/{name}.png" in o and f"{res}/figures/{name}.pdf" in o for o in outs), name
    for o in outs:  # every output below the study's own folder
        assert all(f.startswith(res + "/") for f in o.split(", ")), o


def test_convergence_study_plans_rhod_at_every_resolution(wf):
    """config/convergence.yaml: rhod only, each scene at its seven N, below results/convergence;
    the local overlay stops at N = 80."""
    for files, n_N in ((["config/convergence.yaml"], 7), (["config/convergence.yaml", "config/convergence-to-80.yaml"], 5)):
        proc = _snakemake(wf, "-n", "convergence", "--configfile", *files)
        counts = _job_counts(proc.stdout + proc.stderr)
        assert counts["run"] == counts["surface"] == 2 * n_N, counts
        assert counts["energy"] == 2 and counts["figure"] == 1, counts
        outs = _planned_outputs(proc.stdout + proc.stderr)
        assert all(f.startswith("results/convergence/") for o in outs for f in o.split(", ")), outs
        assert not any("delta-plus" in o for o in outs)


def test_ablation_study_runs_each_correction_off_on_both_scenes(wf):
    """config/ablation.yaml: the variants of rhodsph.ablation (default, each correction off, bare)
    on both scenes, a figure and a table, everything below results/ablation."""
    from rhodsph.ablation import variants

    proc = _snakemake(wf, "-n", "ablation", "--configfile", "config/ablation.yaml")
    counts = _job_counts(proc.stdout + proc.stderr)
    n = len(variants())
    assert counts["run"] == counts["energy"] == 2 * n and counts["figure"] == counts["ablation_table"] == 1, counts
    outs = _planned_outputs(proc.stdout + proc.stderr)
    assert all(f.startswith("results/ablation/") for o in outs for f in o.split(", ")), outs
    for name in variants():
        assert any(f"results/ablation/coalescence/{name}/N20/run.nc" in o for o in outs), name


def test_every_study_writes_below_its_own_results_folder(wf):
    folders = [_res(wf, name) for name in ("config", "smoke", "paper")]
    assert len(set(folders)) == len(folders), folders
    for a in folders:  # not one nested in another either
        assert not any(b != a and b.startswith(a + "/") for b in folders), folders


def test_lint(wf):
    proc = _snakemake(wf, "--lint", check=False)
    text = proc.stdout + proc.stderr
    assert proc.returncode == 0, text
    assert "Congratulations, your workflow is in a good condition!" in text, text


def test_default_target_is_figures(wf):
    counts = _job_counts(_snakemake(wf, "-n", "--configfile", "config/smoke.yaml").stdout)
    assert counts.get("figures") == 1


@pytest.mark.parametrize(
    "edit, key",
    [
        (lambda c: c.update(colour="blue"), "config.colour"),
        (lambda c: c["cases"]["coalescence"].update(Rey=100.0), "config.cases.coalescence.Rey"),
        (lambda c: c["variants"]["rhod"].update(c00=20.0), "config.variants.rhod.c00"),
        (lambda c: c["cases"]["oscillating-drop"].update(N=[20, -40]), "config.cases.oscillating-drop.N[1]"),
        (lambda c: c["stability"].update(N=[-10]), "config.stability.N[0]"),
        (lambda c: c["cases"]["coalescence"].update(Re="242"), "config.cases.coalescence.Re"),
        (lambda c: c["cases"]["oscillating-drop"].update(We="high"), "config.cases.oscillating-drop.We"),
        (lambda c: c["cases"]["coalescence"].update(variants=["rhod", "nope"]), "config.cases.coalescence.variants"),
        (lambda c: c["cases"]["coalescence"].update(a=1.0), "config.cases.coalescence.a"),
        (lambda c: c["figures"]["fig2"].update(N=999), "config.figures.fig2.N"),
        (lambda c: c["variants"]["rhod"].update(csf_corrections=["band", "bogus"]),
         "config.variants.rhod.csf_corrections[1]"),
        (lambda c: c["stability"].update(schemes=["rhod", "sph"]), "config.stability.schemes[1]"),
        (lambda c: c["variants"]["rhod"].update(limiter="vanleer"), "config.variants.rhod.limiter"),
        (lambda c: c["variants"]["rhod"].update(riemann_beta="roe"), "config.variants.rhod.riemann_beta"),
    ],
    ids=["unknown-top", "unknown-case-key", "unknown-option", "negative-N", "negative-stability-N",
         "string-Re", "string-We", "undefined-variant", "scene-key", "figure-N", "unknown-csf-switch",
         "unknown-scheme", "unknown-limiter", "unknown-riemann-beta"],
)
def test_bad_config_fails_before_any_job(wf, tmp_path, edit, key):
    cfg = _config(wf, "config")
    edit(cfg)
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(cfg))
    # --replace-workflow-config: the bad file alone, not laid over config/config.yaml
    proc = _snakemake(wf, "-n", "figures", "--replace-workflow-config", "--configfile", str(bad), check=False)
    text = proc.stdout + proc.stderr
    assert proc.returncode != 0
    assert "invalid configuration" in text, text
    assert key in text, text
    assert "Job stats" not in text and "rule run:" not in text


def test_schema_accepts_every_scheme_and_csf_switch_of_the_package(wf, tmp_path):
    """The schema's names are the package's: a variant per scheme, each naming every CSF switch
    (same-face, strand-tension... included), plans."""
    cfg = _config(wf, "config")
    cfg["variants"] = {s: {"scheme": s, "csf_corrections": list(CORRECTIONS)} for s in SCHEMES}
    for c in cfg["cases"].values():
        c["variants"] = list(SCHEMES)
    cfg["stability"]["schemes"] = list(SCHEMES)
    for fig in ("fig2", "fig4"):
        cfg["figures"][fig]["variant"] = SCHEMES[0]
    good = tmp_path / "all.yaml"
    good.write_text(yaml.safe_dump(cfg))
    proc = _snakemake(wf, "-n", "figures", "--replace-workflow-config", "--configfile", str(good))
    counts = _job_counts(proc.stdout + proc.stderr)
    assert counts["energy"] == len(SCHEMES) * len(cfg["cases"]), counts


# ---------------------------------------------------------------------------------------------
# package edits: each rule's params carry a hash of the package modules that shape its output
# ---------------------------------------------------------------------------------------------
def _empty_outputs(wf, package, config="config/smoke.yaml"):
    """Create every output of the study as an empty file (the inputs of the jobs under test)."""
    proc = _snakemake(wf, "-n", "figures", "--configfile", config, version=None, package=package)
    for line in _planned_outputs(proc.stdout):
        for f in line.split(", "):
            (wf / f).parent.mkdir(parents=True, exist_ok=True)
            (wf / f).touch()


@pytest.fixture(scope="module")
def touched(tmp_path_factory):
    """The smoke study with every job recorded as done (--touch: no job runs) by a copy of the
    package, which the tests then edit."""
    wf = _copy_workflow(tmp_path_factory.mktemp("touched"))
    package = wf / "package"
    shutil.copytree(REPO / "src" / "rhodsph", package / "rhodsph", ignore=shutil.ignore_patterns("__pycache__"))
    _empty_outputs(wf, package)
    _snakemake(wf, "--touch", "--forceall", "-j1", "figures", "--configfile", "config/smoke.yaml",
               version=None, package=package)
    return wf, package


def _replanned_after_editing(touched, module):
    """{rule: jobs} that a dry run plans after a comment is appended to the package's ``module``."""
    wf, package = touched
    f = package / "rhodsph" / module
    text = f.read_text()
    try:
        f.write_text(text + "\n# an edit\n")
        proc = _snakemake(wf, "-n", "figures", "--configfile", "config/smoke.yaml", version=None, package=package)
    finally:
        f.write_text(text)
    return _job_counts(proc.stdout)


def test_nothing_to_do_when_no_module_changed(touched):
    wf, package = touched
    proc = _snakemake(wf, "-n", "figures", "--configfile", "config/smoke.yaml", version=None, package=package)
    assert "Nothing to be done" in proc.stdout, proc.stdout[-3000:]


def test_drawing_edit_replans_only_the_figures(touched):
    counts = _replanned_after_editing(touched, "figures.py")
    assert counts == {"figure": len(STUDY_FIGURES), "figures": 1}, counts


def test_dataset_edit_replans_the_energy_and_stability_datasets_and_the_figures(touched):
    wf, _ = touched
    cfg = _config(wf, "smoke")
    counts = _replanned_after_editing(touched, "datasets.py")
    n_energy = sum(len(c["variants"]) for c in cfg["cases"].values())
    assert counts == {"energy": n_energy, "stability": 1, "figure": len(STUDY_FIGURES), "figures": 1}, counts


def test_level_set_edit_replans_the_physics(touched):
    wf, _ = touched
    cfg = _config(wf, "smoke")
    counts = _replanned_after_editing(touched, "levelset.py")
    # each variant at its own resolutions where the case lists them (variant_N), else at N
    n_runs = sum(len(c.get("variant_N", {}).get(v, c["N"])) for c in cfg["cases"].values() for v in c["variants"])
    assert counts["run"] == counts["surface"] == n_runs, counts


def test_uncaught_exception_reaches_the_rule_log(tmp_path):
    """A failing script (an energy job fed empty files) writes its traceback to the rule's log."""
    wf = _copy_workflow(tmp_path)
    _empty_outputs(wf, None)
    res = _res(wf, "smoke")
    target = f"{res}/coalescence/rhod/energy.nc"
    (wf / target).unlink()
    proc = _snakemake(wf, "-j1", target, "--configfile", "config/smoke.yaml", check=False)
    assert proc.returncode != 0
    log = (wf / f"{res}/coalescence/rhod/logs/energy.log").read_text()
    assert "Traceback (most recent call last)" in log, log
    assert "InputError" in log and "is not a netCDF dataset" in log, log


def test_every_script_sets_up_its_log_before_importing_the_package():
    """So that even an import error of rhodsph lands in the rule's log."""
    for script in sorted((REPO / "workflow" / "scripts").glob("*.py")):
        if script.name in ("joblog.py", "jobcase.py"):  # helper modules the scripts import
            continue
        lines = script.read_text().splitlines()
        setup = lines.index("log = setup(sm)")
        heavy = [k for k, line in enumerate(lines) if re.match(r"(import|from) (rhodsph|numba|matplotlib|jobcase)\b", line)]
        imports_setup = any(re.fullmatch(r"from joblog import (\w+, )*setup(, \w+)*", line) for line in lines)
        assert imports_setup and heavy and min(heavy) > setup, script.name


def test_a_solver_job_runs_on_the_threads_numba_is_capped_at_and_says_so(tmp_path):
    """NUMBA_NUM_THREADS below the rule's threads: joblog.set_threads gives numba the cap and
    logs a warning naming it (numba.set_num_threads alone raises "The number of threads must be
    between 1 and 1"); every script that runs the solver sets its threads through it."""
    for script in sorted((REPO / "workflow" / "scripts").glob("*.py")):
        text = script.read_text()
        if "simulate" in text and script.name != "jobcase.py":
            assert "threads = set_threads(sm, log)" in text and "numba.set_num_threads" not in text, script.name
    log = tmp_path / "job.log"
    code = (f"import sys; sys.path.insert(0, {str(REPO / 'workflow' / 'scripts')!r})\n"
            "import types, numba, joblog\n"
            f"sm = types.SimpleNamespace(threads=3, log=[{str(log)!r}])\n"
            "print(joblog.set_threads(sm, joblog.setup(sm)), numba.get_num_threads())\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=True,
                         env={**os.environ, "NUMBA_NUM_THREADS": "1"})
    assert out.stdout.split() == ["1", "1"]
    assert "asks for 3 threads; NUMBA_NUM_THREADS=1 caps numba at 1" in log.read_text()


# ---------------------------------------------------------------------------------------------
# the smoke study, end to end (one run of the pipeline shared by the tests below)
# ---------------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def smoke(tmp_path_factory):
    wf = _copy_workflow(tmp_path_factory.mktemp("smoke"))
    proc = _snakemake(wf, "-j2", "figures", "--configfile", "config/smoke.yaml", timeout=1500)
    return wf, proc


RUN_VARS = ("E_K", "E_C", "P_sigma", "P_v", "P_N", "P_diss", "Q_diss", "W_sigma", "E_tot", "dt",
            "x", "y", "u", "v", "rho", "p", "free_surface")
RUN_ATTRS = ("case", "N", "dx", "Re", "We", "sigma", "mu", "c0", "cfl", "scheme", "kernel_ratio", "R_W",
             "t_end", "status", "status_reason", "wall_time_s", "n_steps", "particle_steps_per_s", "threads",
             "rhodsph_version", "config_json", "Conventions", "title", "source", "history")
SURFACE_VARS = ("L_F", "E_sigma", "L_SPH", "n_drops", "W_sigma", "gap")
ENERGY_VARS = ("E_K", "E_C", "Q_diss", "W_sigma", "E_tot", "P_sigma", "P_diss", "L_F", "E_sigma", "gap",
               "n_drops", "W_sigma_snap", "status", "status_reason", "wall_time_s", "closure_error", "gap_end")


@pytest.mark.slow
def test_smoke_pipeline_produces_every_figure_and_dataset(smoke):
    from rhodsph import io

    wf, _ = smoke
    cfg = _config(wf, "smoke")
    res = wf / cfg["results"]
    for name in STUDY_FIGURES:
        for ext in ("png", "pdf"):
            f = res / "figures" / f"{name}.{ext}"
            assert f.exists() and f.stat().st_size > 5000, f
    for label, c in cfg["cases"].items():
        for variant in c["variants"]:
            for N in c["N"]:
                d = res / label / variant / f"N{N}"
                for f in ("case.nc", "run.nc", "surface.nc", "logs/run.log", "logs/surface.log",
                          "benchmarks/run.tsv", "benchmarks/surface.tsv"):
                    assert (d / f).exists(), d / f
                run = io.read(d / "run.nc")
                for v in RUN_VARS:
                    assert v in run, (d, v)
                    assert "units" in run[v].attrs and "long_name" in run[v].attrs, (d, v)
                for a in RUN_ATTRS:
                    assert a in run.attrs, (d, a)
                assert run.attrs["N"] == N and run.attrs["case"] == label
                assert run.attrs["Re"] == pytest.approx(c["Re"]) and run.attrs["We"] == pytest.approx(c["We"])
                assert run.attrs["scheme"] == cfg["variants"][variant]["scheme"]
                assert run.attrs["threads"] == cfg["threads"]
                # a run is complete exactly when it reached t_end, and only an unstable one says why
                reached = float(run["t"][-1]) == pytest.approx(c["t_end"])
                assert run.attrs["status"] == ("complete" if reached else "unstable"), (d, run.attrs["status"])
                assert bool(run.attrs["status_reason"]) != reached, (d, run.attrs["status_reason"])
                assert run.sizes["t_snap"] >= c["snapshots"] + 1 or run.attrs["status"] == "unstable"
                surf = io.read(d / "surface.nc")
                for v in SURFACE_VARS:
                    assert v in surf and "t_snap" in surf[v].dims, (d, v)
            e = io.read(res / label / variant / "energy.nc")
            assert list(e["N"].values) == sorted(c["N"])
            for v in ENERGY_VARS:
                assert v in e and "N" in e[v].dims, v
            assert e["E_K"].dims == ("N", "t") and e["gap"].dims == ("N", "t_snap")
            assert e.attrs["label"] == label and e.attrs["variant"] == variant and "dE" in e.attrs
            assert (e["wall_time_s"] > 0).all()
    st = io.read(res / "stability" / cfg["stability"]["case"] / "stability.nc")
    s = cfg["stability"]
    assert st["stable"].shape == (len(s["schemes"]), len(s["N"]), len(s["c0"]), len(s["cfl"]))
    assert set(st["stable"].values.ravel()) <= {0, 1}  # every point was run
    reasons = st["status_reason"].values[st["stable"].values == 0]
    assert all(r for r in reasons), "an unstable run must say why"
    # CFL = 1 is 0.4 of every scheme's linear RK4 limit, CFL = 2.5 the limit: the map holds where
    # the margin does and breaks past the limit, for the schemes with a cure for the tensile
    # instability; plain has none, and where its pressure goes negative it clumps (the map says so)
    cfl = [float(c) for c in s["cfl"]]
    schemes = [str(x) for x in st["scheme"].values]
    if 1.0 in cfl:
        for sch in set(schemes) - {"plain"}:
            assert (st["stable"].sel(cfl=1.0, scheme=sch) == 1).all(), sch
        if "plain" in schemes:
            plain = st.sel(cfl=1.0, scheme="plain")
            assert (plain["stable"] == 0).all()
            assert all("tensile clumping" in str(r) for r in plain["status_reason"].values.ravel())
    if max(cfl) > 2.5:
        assert (st["stable"].sel(cfl=max(cfl)) == 0).any()


@pytest.mark.slow
def test_nothing_left_to_do_after_the_smoke_run(smoke):
    wf, _ = smoke
    proc = _snakemake(wf, "-n", "figures", "--configfile", "config/smoke.yaml")
    assert "Nothing to be done" in proc.stdout + proc.stderr


@pytest.mark.slow
def test_changing_Re_of_one_case_reruns_only_its_jobs_and_the_figures(smoke, tmp_path):
    wf, _ = smoke
    cfg = _config(wf, "smoke")
    cfg["cases"]["coalescence"]["Re"] = 300.0
    changed = tmp_path / "changed.yaml"
    changed.write_text(yaml.safe_dump(cfg))  # sorted keys: key order must not count as a change
    proc = _snakemake(wf, "-n", "figures", "--configfile", str(changed))
    text = proc.stdout + proc.stderr
    outs = _planned_outputs(text)
    counts = _job_counts(text)
    n = sum(1 for _ in cfg["cases"]["coalescence"]["N"]) * len(cfg["cases"]["coalescence"]["variants"])
    assert counts["run"] == counts["surface"] == n, counts
    assert counts["energy"] == len(cfg["cases"]["coalescence"]["variants"])
    assert "stability_run" not in counts and "stability" not in counts
    res = cfg["results"].rstrip("/")
    for o in outs:
        assert o.startswith(f"{res}/coalescence/") or o.startswith(f"{res}/figures/"), o
    figs = {Path(o.split(",")[0]).stem for o in outs if o.startswith(f"{res}/figures/")}
    assert figs == {"fig1", "fig2", "convergence", "speed-accuracy"}, figs  # not fig4, not stability
    assert re.search(r"params? (have|has) changed|Params have changed", text, re.I), text[-3000:]


@pytest.mark.slow
def test_solver_edit_reruns_the_physics(smoke):
    """Another code version (as after an edit of src/rhodsph) reruns every case, run and surface."""
    wf, _ = smoke
    text = _snakemake(wf, "-n", "figures", "--configfile", "config/smoke.yaml", version="edited").stdout
    counts = _job_counts(text)
    cfg = _config(wf, "smoke")
    # each variant at its own resolutions where the case lists them (variant_N), else at N
    n_runs = sum(len(c.get("variant_N", {}).get(v, c["N"])) for c in cfg["cases"].values() for v in c["variants"])
    assert counts["run"] == counts["surface"] == n_runs, counts


def test_slurm_profile_names_the_plugin_keys():
    prof = yaml.safe_load((REPO / "profiles" / "slurm" / "config.yaml").read_text())
    assert prof["executor"] == "slurm"
    assert isinstance(prof["jobs"], int) and prof["jobs"] > 0
    res = prof["default-resources"]
    for key in ("slurm_partition", "runtime", "mem_mb"):
        assert key in res, key
    assert isinstance(res["runtime"], int) and isinstance(res["mem_mb"], int)
    default = yaml.safe_load((REPO / "profiles" / "default" / "config.yaml").read_text())
    assert "params" in default["rerun-triggers"]


def test_snakemake_reads_the_workflow_profile(wf):
    """profiles/default is where Snakemake looks for a workflow profile (beside the Snakefile):
    the plan says it uses it, and its scheduler is the greedy one (the ILP scheduler would start
    the 2-thread runs last)."""
    default = yaml.safe_load((REPO / "profiles" / "default" / "config.yaml").read_text())
    assert default["scheduler"] == "greedy"
    proc = _snakemake(wf, "-n", "figures")
    assert "Using workflow specific profile profiles/default" in proc.stdout + proc.stderr, proc.stderr[-2000:]


def test_every_rule_has_log_benchmark_threads_resources():
    text = "\n".join(p.read_text() for p in sorted((REPO / "workflow" / "rules").glob("*.smk")))
    rules = re.split(r"^rule ", text, flags=re.M)[1:]
    assert len(rules) >= 8
    for body in rules:
        name = body.split(":")[0]
        for key in ("log:", "benchmark:", "threads:", "resources:", "script:"):
            assert key in body, (name, key)
    run_rule = next(b for b in rules if b.startswith("run:"))
    assert "version=" in run_rule and "mem_mb=" in run_rule and "runtime=" in run_rule
    script = (REPO / "workflow" / "scripts" / "run.py").read_text()
    assert "threads = set_threads(sm, log)" in script  # numba's threads (joblog.set_threads)
    assert "snakemake.config" not in "".join(p.read_text() for p in (REPO / "workflow" / "scripts").glob("*.py"))
