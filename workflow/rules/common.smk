# Validation of the configuration, wildcard constraints, resource estimates and the helpers that
# list targets. Everything the rules need from the config goes through these helpers, so that
# physics values reach the scripts as params (a script never reads snakemake.config).
import json
import math
import os
import re
import sys
from pathlib import Path

from rhodsph import options as rhodsph_options
from rhodsph.cases import mu_from_re, sigma_from_we
from rhodsph.figures import NAMES as FIGURES, STUDY as STUDY_FIGURES
from rhodsph.integrate import acoustic_limit, time_step

# ---------------------------------------------------------------------------------------------
# validation (workflow/configcheck.py): every message names the key, and it happens while the
# Snakefile is read, before any job starts
# ---------------------------------------------------------------------------------------------
sys.path.insert(0, str(Path(workflow.basedir) / "workflow"))
import configcheck  # noqa: E402
from configcheck import SCENE_ARGS, SCHEMES, expand_ablation, validate_config  # noqa: E402


def scene_of(label, cfg=None):
    return configcheck.scene_of(label, cfg or config)


expand_ablation(config)  # config/ablation.yaml: the variants come from rhodsph.ablation
validate_config(config)

# Snakemake's scheduler adds a self-renewing re-evaluation timer at every job end while jobs wait
# for cores, and loops once a second per timer: keep one (workflow/scheduling.py)
from scheduling import coalesce_reevaluation_timers  # noqa: E402

coalesce_reevaluation_timers()


# ---------------------------------------------------------------------------------------------
# paths and targets
# ---------------------------------------------------------------------------------------------
RESULTS = config["results"].rstrip("/")
RUN = "{case}/{variant}/N{N}"  # one production run
STAB = "stability/{case}/{scheme}/N{N}/c0_{c0}-cfl_{cfl}"  # one short run of the stability map
STAB_BATCH = "stability/{case}/{scheme}/N{N}"  # the short runs of one scene, scheme and N: one job
VAL = "validation/{reference}/{scheme}/N{N}"  # one run of the validation study (validation.smk)
VAL_BATCH = "validation/{reference}/{scheme}"  # the runs of one reference and scheme: one job


def out(*parts):
    """A path under the results folder: out(RUN, "run.nc") -> <results>/{case}/{variant}/N{N}/run.nc
    (config key ``results``: results/default, results/smoke, results/paper)."""
    return "/".join((RESULTS,) + parts)


def fmt(x):
    """A number as it appears in a path: 10.0 -> '10', 0.5 -> '0.5'."""
    return f"{float(x):g}"


def case_N(label, variant):
    """The resolutions a variant of a case runs at: its entry in the case's `variant_N`, else N."""
    c = config["cases"][label]
    return list(c.get("variant_N", {}).get(variant, c["N"]))


def run_keys():
    """(case, variant, N) of every production run."""
    return [(label, v, n) for label, c in config["cases"].items() for v in c["variants"] for n in case_N(label, v)]


def run_files(name):
    return [out(RUN.format(case=c, variant=v, N=n), name) for c, v, n in run_keys()]


def energy_files():
    return [out(c, v, "energy.nc") for c, cc in config["cases"].items() for v in cc["variants"]]


def stability_scenes():
    """{case label: t_end} of the stability map: `case` is one label or a list of them, `t_end`
    one time for all or a mapping label -> time (each scene run long enough for its events)."""
    s = config["stability"]
    labels = [s["case"]] if isinstance(s["case"], str) else list(s["case"])
    t = s["t_end"]
    return {c: float(t[c] if isinstance(t, dict) else t) for c in labels}


def stability_keys():
    s = config["stability"]
    return [(case, sch, n, c0, cfl) for case in stability_scenes() for sch in s["schemes"]
            for n in s["N"] for c0, cfl in stability_c0_cfl()]


def stability_c0_cfl():
    """Every (c0, cfl) of the map, as the paths write them."""
    s = config["stability"]
    return [(fmt(c0), fmt(cfl)) for c0 in s["c0"] for cfl in s["cfl"]]


def stability_batch_runs():
    """The run.nc files one stability_run job writes (its {case}, {scheme} and {N} left open)."""
    return [out(STAB.format(case="{case}", scheme="{scheme}", N="{N}", c0=c0, cfl=cfl), "run.nc")
            for c0, cfl in stability_c0_cfl()]


def stability_runs(wildcards=None):
    """The short runs of the map: of one scene (a rule's {case} wildcard), or of all."""
    only = getattr(wildcards, "case", None)
    return [out(STAB.format(case=c, scheme=s, N=n, c0=c0, cfl=cfl), "run.nc")
            for c, s, n, c0, cfl in stability_keys() if only is None or c == only]


def stability_files():
    return [out("stability", c, "stability.nc") for c in stability_scenes()]


def figure_formats():
    return config["figures"].get("formats", ["png", "pdf"])


def figure_files(name):
    return [out("figures", f"{name}.{ext}") for ext in figure_formats()]


def ablation_inputs():
    """The ablation's figure and table: every variant's energies, and the break-up runs at the
    finest N (their snapshots give the thread before break-up)."""
    runs = [out(RUN.format(case=c, variant=v, N=max(case_N(c, v))), "run.nc")
            for c, cc in config["cases"].items() if scene_of(c) == "oscillating-drop" for v in cc["variants"]]
    return energy_files() + runs


# the inputs and options of each figure (figures.smk)
def figure_inputs(w):
    f = config["figures"]
    if w.name in ("fig2", "fig4"):
        sel = f[w.name]
        inputs = [out(sel["case"], sel["variant"], "energy.nc")]
        if w.name == "fig4":  # the particle snapshots
            inputs.append(out(RUN.format(case=sel["case"], variant=sel["variant"], N=sel["N"]), "run.nc"))
        return inputs
    if w.name == "fig1":  # the coalescence snapshots
        sel = f["fig1"]
        return [out(RUN.format(case=sel["case"], variant=sel["variant"], N=sel["N"]), "run.nc")]
    if w.name == "convergence":
        return energy_files()
    if w.name == "ablation":
        return ablation_inputs()
    if w.name == "speed-accuracy":  # the analytic references, then the paper scenes' budgets
        sa = f.get("speed_accuracy", {})
        with_scenes = sa.get("paper_scenes", True)
        # the side-by-side benchmark against PySPH (benchmarks/vs_pysph.py), where it has been run
        pysph = [sa["pysph_results"]] if sa.get("pysph_results") and Path(sa["pysph_results"]).is_file() else []
        return validation_files() + pysph + (energy_files() if with_scenes else [])
    return stability_files()


def figure_options(w):
    f = config["figures"]
    if w.name in ("fig2", "fig4"):
        return {"N": int(f[w.name]["N"])}
    if w.name == "convergence":
        return {"instants": {k: [float(t) for t in v] for k, v in f.get("convergence", {}).get("instants", {}).items()}}
    if w.name == "speed-accuracy":
        sa = f.get("speed_accuracy", {})
        return {"tolerance": float(sa.get("tolerance", 0.05)), "cost": str(sa.get("cost", "particle_steps"))}
    return {}


# the validation study (validation.smk): config.validation {N, schemes, references, options}
def validation_files():
    return [out("validation", r, "validation.nc") for r in config["validation"]["references"]]


def validation_runs(reference):
    v = config["validation"]
    return [out(VAL.format(reference=reference, scheme=s, N=n), "run.nc") for s in v["schemes"] for n in v["N"]]


def validation_batch_runs():
    """The run.nc files one validation_run job writes (its {reference} and {scheme} left open)."""
    return [out(VAL.format(reference="{reference}", scheme="{scheme}", N=n), "run.nc")
            for n in config["validation"]["N"]]


def validation_options():
    """Run options common to every validation run (config.validation.options), keys sorted."""
    return dict(sorted(config["validation"].get("options", {}).items()))


def validation_runtime(reference, N):
    """Minutes for one validation run: its steps at the solver's time step, as run_runtime does."""
    from rhodsph import validation as V

    t_end, _ = V.run_length(reference)
    o = {**rhodsph_options.DEFAULTS, **validation_options()}
    h = 0.5 * o["kernel_ratio"] / int(N)
    nu = mu_from_re(min(V.CAP_RE, V.STATIC_RE)) / o["rho0"]
    sigma = sigma_from_we(min(V.CAP_WE, V.STATIC_WE))
    # the scheme whose step is the smallest sets the estimate
    dt = min(estimated_dt({**o, "scheme": s}, h, nu, sigma) for s in config["validation"]["schemes"])
    seconds = math.pi * int(N) ** 2 * t_end / dt / RATE_PER_THREAD
    return max(5, int(math.ceil(2.0 * seconds / 60.0 + 2)))


# the animations: one per paper-scene run at the highest N of its case (movies rule, Snakefile)
def movie_files():
    return [out(RUN.format(case=c, variant=v, N=max(case_N(c, v))), "movie.gif")
            for c, cc in config["cases"].items() for v in cc["variants"]]


# ---------------------------------------------------------------------------------------------
# what reaches the scripts: the case parameters (scene, Re, We, scene arguments, run options)
# ---------------------------------------------------------------------------------------------
def case_params(label, variant=None, overrides=None):
    c = config["cases"][label]
    options = dict(c.get("options", {}))
    if variant is not None:
        options.update(config["variants"][variant])
    options.update(overrides or {})
    args = {k: c[k] for k in SCENE_ARGS[scene_of(label)] if k in c}
    # keys sorted: Snakemake compares params as text, so the order of keys in the YAML file
    # must not look like a change
    return {"scene": scene_of(label), "Re": float(c["Re"]), "We": float(c["We"]),
            "scene_args": dict(sorted(args.items())), "options": dict(sorted(options.items()))}


# ---------------------------------------------------------------------------------------------
# code versions: Snakemake reruns a rule when its code changes, not when the package code it
# calls does, so each rule's params carry a hash of the package modules that shape its output
# ---------------------------------------------------------------------------------------------
from rhodsph.provenance import source_hash  # noqa: E402 (one definition, in the package)

PHYSICS_MODULES = ("cases.py", "simulate.py", "levelset.py")  # what the case, run and surface scripts call
DATASET_MODULES = ("datasets.py",)  # the energy and stability scripts
FIGURE_MODULES = ("figures.py",)  # the figure script
VALIDATION_MODULES = ("validation.py", "simulate.py")  # the validation scripts
MOVIE_MODULES = ("movie.py",)  # the movie script


def _version(modules):
    """The package version and the hash of ``modules`` and their imports. RHODSPH_CODE_VERSION,
    when set, replaces it for every rule (to keep results across cosmetic edits, or to pin the
    code in tests while others edit the tree)."""
    from importlib.metadata import version

    pinned = os.environ.get("RHODSPH_CODE_VERSION")
    return pinned if pinned else f"{version('rhodsph')}+src.{source_hash(modules)}"


def package_version():
    """The version in the params of the physics rules (case, run, surface): the solver and the
    level set, through what the case, run and surface scripts call."""
    return _version(PHYSICS_MODULES)


def datasets_version():
    """The version in the params of the energy and stability rules: rhodsph.datasets and what it imports."""
    return _version(DATASET_MODULES)


def validation_version():
    """The version in the params of the validation rules: rhodsph.validation, the scenes and the solver."""
    return _version(VALIDATION_MODULES)


def movie_version():
    """The version in the params of the movie rule."""
    return _version(MOVIE_MODULES)


def figures_version():
    """The version in the params of the figure rule: rhodsph.figures, the datasets module and the
    drawing helpers it imports."""
    return _version(FIGURE_MODULES)


# ---------------------------------------------------------------------------------------------
# resources, from the particle count and the time-step estimate of physics.md §6
# ---------------------------------------------------------------------------------------------
RATE_PER_THREAD = 5.0e4     # particle-steps/s per thread: measured 2.4e4-1.1e5 (shared vs idle 2-core machine)


def n_particles(label, N):
    """Particles of the whole scene (what snapshots, level sets and figures hold)."""
    return (2 if scene_of(label) == "coalescence" else 1) * math.pi * int(N) ** 2


def n_modelled(label, N, options):
    """Particles a run computes: the whole scene over its mirror images (option symmetry,
    rhodsph.options.IMAGES), plus the mirror ghosts within R_W (1 + skin) of each mirror."""
    o = {**rhodsph_options.DEFAULTS, **options}
    images = rhodsph_options.IMAGES[o["symmetry"]]
    if not images:
        return n_particles(label, N)
    # ghost band: one strip R_W (1 + skin) deep along each mirror, over the scene's extent
    extent = (4 if scene_of(label) == "coalescence" else 2) * int(N)
    mirrors = sum(any(img[k] for img in images) for k in (0, 1))
    ghosts = mirrors * o["kernel_ratio"] * 1.15 * extent / 2
    return n_particles(label, N) / (1 + len(images)) + ghosts


U_MAX_ESTIMATE = 2.0  # U_ref: the largest flow speed a run is expected to reach, for its runtime


def n_steps(label, N, t_end, options):
    """Time steps of a run: t_end over the solver's time step (rhodsph.integrate.time_step) at
    the run options (defaults from rhodsph.options.DEFAULTS) and a flow speed U_MAX_ESTIMATE."""
    c = config["cases"][label]
    o = {**rhodsph_options.DEFAULTS, **options}
    h = 0.5 * o["kernel_ratio"] / int(N)
    nu = mu_from_re(c["Re"]) / o["rho0"]
    return t_end / estimated_dt(o, h, nu, sigma_from_we(c["We"]))


def estimated_dt(o, h, nu, sigma):
    """The solver's time step (rhodsph.integrate.time_step) for run options ``o`` at U_MAX_ESTIMATE."""
    limit = acoustic_limit(o["scheme"], o["kernel_ratio"], o["delta"], o["riemann_beta"])
    return time_step(h, o["c0"], U_MAX_ESTIMATE, o["cfl"], nu, sigma, o["rho0"], limit)


def run_estimate(label, N, t_end, options, threads):
    """Minutes a run is expected to take in all: twice the estimate, at least 5."""
    seconds = n_modelled(label, N, options) * n_steps(label, N, t_end, options) / (RATE_PER_THREAD * threads)
    return max(5, int(math.ceil(2.0 * seconds / 60.0 + 2)))


WALL_MARGIN = 0.05  # a segment stops (with a checkpoint) this share of the job's time limit early, at least 5 min


def wall_limit():
    """The longest job the queue takes, in minutes (config.wall_limit_minutes)."""
    return int(config.get("wall_limit_minutes", 1440))


def segment_wall_s():
    """Wall time of one segment of a long run: the job limit less the margin, in seconds."""
    lim = wall_limit()
    return 60.0 * (lim - max(5.0, WALL_MARGIN * lim))


def run_runtime(label, N, t_end, options, threads):
    """Minutes to ask for one job of a run: its estimate, at most the queue's limit."""
    return min(run_estimate(label, N, t_end, options, threads), wall_limit())


def run_segments(label, N, t_end, options, threads):
    """Jobs a run takes: it checkpoints and stops before the limit, and is resubmitted."""
    return max(1, math.ceil(60.0 * run_estimate(label, N, t_end, options, threads) / segment_wall_s()))


def max_segments():
    """The most jobs any production run takes: the run rule's retries (a suspended segment
    exits 3, Snakemake resubmits it, and the next job resumes from the checkpoint)."""
    return max([1] + [run_segments(c, n, config["cases"][c]["t_end"], case_params(c, v)["options"],
                                   threads_for(c, n, v)) for c, v, n in run_keys()])


def report_segments():
    """One line per run that needs more than one job (shown by every plan, the dry run too)."""
    from snakemake.logging import logger

    long = [(c, v, n, run_segments(c, n, config["cases"][c]["t_end"], case_params(c, v)["options"],
                                   threads_for(c, n, v))) for c, v, n in run_keys()]
    long = [x for x in long if x[3] > 1]
    for c, v, n, k in long:
        est = run_estimate(c, n, config["cases"][c]["t_end"], case_params(c, v)["options"], threads_for(c, n, v))
        logger.info(f"run {c}/{v}/N{n}: about {est / 60:.0f} h in {k} jobs of at most "
                    f"{wall_limit() / 60:g} h (checkpointed, resubmitted, resumed)")


def run_mem_mb(label, N, snapshots):
    """Neighbour lists and solver state (~2 kB a particle) plus the snapshots kept in memory."""
    n = n_particles(label, N)
    return int(1000 + n * 2.0e-3 + 2 * n * (int(snapshots) + 1) * 7 * 8 / 1e6)


def surface_mem_mb(label, N):
    """Level-set mesh of spacing dx/2 over the cloud, one snapshot at a time, plus the run."""
    return int(1000 + n_particles(label, N) * 4.0e-3)


def surface_runtime(label, N, snapshots):
    return max(5, int(math.ceil(2.0 * (int(snapshots) + 1) * n_particles(label, N) / 2.0e5 / 60.0 + 2)))


# job order: Snakemake's greedy scheduler (profiles/default) starts, among the ready jobs that fit
# the free cores, the one of highest priority. A production run has no job before it (it builds
# its own case), so every run is ready at the start. A run on two threads can start only when
# both cores are free at once, and 1-thread jobs free them one at a time: so every 2-thread run
# comes before every 1-thread job (RUN_PRIORITY_PER_THREAD per thread past the first: far above
# the summed priority of any pair of 1-thread jobs, which is what Snakemake's ILP scheduler
# weighs a 2-thread job against), and among runs of one thread count the longest first (their
# estimated particle-steps). The 1-thread jobs (the small runs, then the
# stability map's and the validation's batches, the level sets, datasets and figures, priority 0)
# pair up on the two cores at the end (docs/performance.md, "The default study's jobs"). A
# priority that depends on the wildcards needs a Snakemake that evaluates a callable one (9.x:
# Rule.expand_priority); an older one gives every run the same priority, above the 1-thread jobs.
RUN_PRIORITY_PER_THREAD = 1e15  # above any run's particle-steps (the paper's N = 800: ~1e13)


def run_priority():
    """The run rule's priority where Snakemake takes a callable one: (threads - 1) x
    RUN_PRIORITY_PER_THREAD + estimated particle-steps; else 1."""
    from snakemake.rules import Rule

    if not hasattr(Rule, "expand_priority"):
        return 1

    def priority(wildcards):
        c, v, N = wildcards.case, wildcards.variant, wildcards.N
        o = case_params(c, v)["options"]
        steps = n_modelled(c, N, o) * n_steps(c, N, config["cases"][c]["t_end"], o)
        return float((threads_for(c, N, v) - 1) * RUN_PRIORITY_PER_THREAD + steps)

    return priority


def threads_for(label, N, variant=None):
    """No more threads than a small case can use (counting the particles it computes)."""
    n = n_particles(label, N) if variant is None else n_modelled(label, N, case_params(label, variant)["options"])
    return max(1, min(int(config["threads"]), int(n // 500) or 1))


# ---------------------------------------------------------------------------------------------
# the end-of-pipeline summary (Snakefile onsuccess/onerror)
# ---------------------------------------------------------------------------------------------
def report_unstable_runs():
    """Print, at the end of every pipeline run, the runs that went unstable (time and reason):
    an unstable run is a valid output, so Snakemake itself would finish without a word."""
    from snakemake.logging import logger

    from rhodsph.report import summary

    for line in summary(run_files("run.nc"), stability_runs()):
        logger.warning(line) if "UNSTABLE" in line or "UNREADABLE" in line else logger.info(line)
