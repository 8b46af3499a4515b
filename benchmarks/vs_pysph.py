"""Side by side with PySPH 1.0b2: Monaghan's elliptical drop run by both codes at four matched
resolutions in one invocation, error of the semi-major axis against wall time.

    pip install -e '.[bench]'   # PySPH 1.0b2 builds from source (about 3 min on 2 cores)
    python benchmarks/vs_pysph.py [--nx 20 40 60 80] [--threads 2] [--out benchmarks/out]

PySPH runs its own example as shipped (``pysph.examples.elliptical_drop``, the WCSPH scheme:
Tait EOS with c0 = 14 A0 R, Monaghan viscosity alpha = 0.1, Gaussian kernel, EPEC integrator,
adaptive time step, its own output files) at nx = 1/dx; rhodsph runs the same scene, its
``rhodsph.validation.elliptical_drop`` case (scheme rhod, inviscid, the exact initial pressure)
with c0 and t_end taken from PySPH's run (c0/(A0 R), A0 t_end), at the N whose particle count is
nearest PySPH's. Both are measured the same way against Monaghan's ODE
(``rhodsph.validation.elliptical_drop_axes``): the semi-major axis from the largest particle
coordinate along it (PySPH's own measure, ``max(pa.y)``), that plus dx/2 (the outer particles sit
about dx/2 inside the surface) and from the second moments (rhodsph's validation measure);
errors are signed, (a - a_exact)/a_exact.

Every run is a fresh process with the same thread count (numba threads; OpenMP for PySPH, its
``--openmp`` when threads > 1) and compile caches that start empty (a temporary HOME for PySPH's
~/.pysph, NUMBA_CACHE_DIR for rhodsph). Compile time is reported apart: the smallest scene
(nx = N = 10) is run before the timed runs with cold caches, then again until a run compiles
nothing; compile time is the excess of the runs that compiled over that last one. The timed runs
then find every module compiled (the table says if one did not).
Wall time is the setup (scene, neighbour search, loading the compiled code) plus the run.

Writes to --out (default benchmarks/out/, not committed): vs_pysph.json (the results, read by the
pipeline's speed-accuracy figure: config figures.speed_accuracy.pysph_results), vs_pysph.csv (one
row per run) and speed_accuracy_vs_pysph.png (error against wall time, one curve per code and
measure); prints the table. Asserts nothing: the machine is shared, so compare only numbers taken
in one invocation.
"""
from __future__ import annotations

import argparse
import csv
import datetime as dt
import importlib.util
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

PYSPH_VERSION = "1.0b2"  # the version pyproject.toml's `bench` extra pins
WARMUP = 10  # nx and N of the compile warm-up runs
FIGURE_TOLERANCE = 0.005  # the figure's "cheapest within": 0.5 % of the semi-major axis
WARM_TRIES = 3  # warm-up runs after the cold one, until one compiles nothing
PYSPH_MODULES = {".so", ".pyx", ".cpp"}  # what PySPH's compiler leaves in ~/.pysph
NUMBA_MODULES = {".nbi", ".nbc"}  # numba's cache index and compiled code
OUT = Path(__file__).resolve().parent / "out"
CSV_KEYS = ("code", "resolution_name", "resolution", "n_particles", "dx", "threads", "t_end", "n_steps",
            "particle_steps", "setup_s", "run_s", "wall_time_s", "compiled_in_run", "status",
            "a_exact", "a_max", "a_max_half", "a_moment", "error_max", "error_max_half", "error_moment")


# ---------------------------------------------------------------------------------------------
# the measures, the same for both codes
# ---------------------------------------------------------------------------------------------
def semi_major_errors(x, y, m, dx, t, A0):
    """Semi-major axis of the drop at time t three ways, and their signed relative errors against
    Monaghan's ODE for a unit disc with initial strain rate A0: the largest coordinate along the
    axis it stretches along (PySPH's measure), that plus dx/2, and the second moments."""
    from rhodsph import validation

    x, y, m = (np.asarray(v, float) for v in (x, y, m))
    major = x if np.max(np.abs(x)) >= np.max(np.abs(y)) else y
    a_exact = float(validation.elliptical_drop_axes([t], A0=A0)[1, 0])
    a = {"a_max": float(np.max(major))}
    a["a_max_half"] = a["a_max"] + 0.5 * dx
    a["a_moment"] = float(validation.moment_semi_axes(x, y, m)[0])
    errs = {"error" + k[1:]: (v - a_exact) / a_exact for k, v in a.items()}
    return {"a_exact": a_exact, **a, **errs}


def _cache_state(root, suffixes):
    """(name, size, mtime) of the compiled modules under root: a run that compiles anything
    (a new module or a new entry in a numba index) changes it."""
    root = Path(root)
    if not root.exists():
        return ()
    return tuple(sorted((str(p), p.stat().st_size, p.stat().st_mtime_ns) for p in root.rglob("*")
                        if p.suffix in suffixes))


# ---------------------------------------------------------------------------------------------
# one run of each code (in a worker process)
# ---------------------------------------------------------------------------------------------
def run_pysph(nx, threads, workdir):
    """PySPH's elliptical-drop example at nx = 1/dx, as shipped; returns the measures and the
    scene it ran (A0 from the initial velocity v = A0 y, c0, t_end)."""
    from pysph.examples.elliptical_drop import EllipticalDrop

    cache = Path(os.path.expanduser("~")) / ".pysph"  # HOME is the worker's cache folder
    before = _cache_state(cache, PYSPH_MODULES)
    app = EllipticalDrop(fname="elliptical_drop", output_dir=str(workdir))
    argv = ["--nx", str(nx), "-q"] + (["--openmp"] if threads > 1 else [])
    t0 = time.perf_counter()
    app.setup(argv)
    t1 = time.perf_counter()
    pa = app.particles[0]
    x0, y0, u0, v0 = (np.array(a, float) for a in pa.get("x", "y", "u", "v"))
    A0 = float(np.sum(v0 * y0) / np.sum(y0 * y0))  # the example's u = -A0 x, v = A0 y
    if not np.allclose(u0, -A0 * x0, atol=1e-9 * A0) or not np.allclose(v0, A0 * y0, atol=1e-9 * A0):
        raise RuntimeError("PySPH's elliptical drop does not start from u = -A0 x, v = A0 y")
    R = 1.0  # the example keeps the grid points with r <= 1; its exact solution starts from a = 1
    app.solve()
    t2 = time.perf_counter()
    t, tf = float(app.solver.t), float(app.solver.tf)
    x, y, m = (np.array(a, float) for a in pa.get("x", "y", "m"))
    n_steps = int(app.solver.count)
    out = {"code": "pysph", "resolution_name": "nx", "resolution": int(nx), "n_particles": int(x.size),
           "dx": float(app.dx), "threads": int(threads), "t_end": t, "n_steps": n_steps,
           "particle_steps": n_steps * int(x.size), "setup_s": t1 - t0, "run_s": t2 - t1,
           "wall_time_s": t2 - t0, "compiled_in_run": _cache_state(cache, PYSPH_MODULES) != before,
           "status": "complete" if t >= tf * (1 - 1e-9) else f"stopped at t = {t:.6g} of {tf:.6g}"}
    out.update(semi_major_errors(x, y, m, float(app.dx), t, A0))
    out["scene"] = {"A0": A0, "R": R, "t_end": tf, "c0": float(app.co), "rho0": float(app.ro),
                    "hdx": float(app.hdx), "alpha": float(app.alpha), "A0_t_end": A0 * tf,
                    "c0_over_A0R": float(app.co) / (A0 * R)}
    return out


def run_rhodsph(N, threads, c0, t_end):
    """rhodsph's elliptical drop (rhodsph.validation) at N = R/dx through simulate, in units of
    R and 1/A0 (A0 = 1)."""
    import rhodsph
    from rhodsph import validation

    cache = os.environ.get("NUMBA_CACHE_DIR", "")
    before = _cache_state(cache, NUMBA_MODULES) if cache else ()
    t0 = time.perf_counter()
    case = validation.elliptical_drop(int(N), c0=float(c0))
    t1 = time.perf_counter()
    run = rhodsph.simulate(case, t_end=float(t_end), snapshots=validation.ELLIPSE_SNAPSHOTS, threads=int(threads),
                           progress=False)
    t2 = time.perf_counter()
    a = run.attrs
    t = float(run["t_snap"].values[-1])
    x, y = np.asarray(run["x"].values[-1], float), np.asarray(run["y"].values[-1], float)
    out = {"code": "rhodsph", "resolution_name": "N", "resolution": int(N), "n_particles": int(a["n_particles"]),
           "dx": float(case.dx), "threads": int(a["threads"]), "t_end": t, "n_steps": int(a["n_steps"]),
           "particle_steps": int(a["n_steps"]) * int(a["n_particles"]), "setup_s": t1 - t0, "run_s": t2 - t1,
           "wall_time_s": t2 - t0,
           "compiled_in_run": bool(cache) and _cache_state(cache, NUMBA_MODULES) != before,
           "status": str(a["status"]) if a["status"] == "complete" else f"{a['status']}: {a['status_reason']}",
           "code_version": str(a.get("code_version", ""))}
    out.update(semi_major_errors(x, y, run["m"].values, float(case.dx), t, float(case.attrs["A0"])))
    return out


def _worker(args):
    if args.worker == "pysph":
        res = run_pysph(args.resolution, args.threads, args.workdir)
    else:
        res = run_rhodsph(args.resolution, args.threads, args.c0, args.t_end)
    Path(args.worker_out).write_text(json.dumps(res))


def spawn(code, resolution, threads, cache, c0=None, t_end=None):
    """One run in a fresh process: PySPH with HOME = cache/home (its ~/.pysph compile cache),
    rhodsph with NUMBA_CACHE_DIR = cache/numba; OpenMP and numba on ``threads`` threads."""
    cache = Path(cache)
    env = dict(os.environ, OMP_NUM_THREADS=str(threads), NUMBA_NUM_THREADS=str(threads))
    if code == "pysph":
        env["HOME"] = str(cache / "home")
    else:
        env["NUMBA_CACHE_DIR"] = str(cache / "numba")
    with tempfile.TemporaryDirectory(dir=cache) as work:
        res_file = Path(work) / "result.json"
        cmd = [sys.executable, str(Path(__file__).resolve()), "--worker", code, "--resolution", str(resolution),
               "--threads", str(threads), "--workdir", work, "--worker-out", str(res_file)]
        if code == "rhodsph":
            cmd += ["--c0", repr(float(c0)), "--t-end", repr(float(t_end))]
        proc = subprocess.run(cmd, env=env, capture_output=True, text=True)
        if proc.returncode != 0 or not res_file.exists():
            tail = "\n".join((proc.stdout + proc.stderr).strip().splitlines()[-25:])
            raise RuntimeError(f"the {code} run at {resolution} failed (exit {proc.returncode}):\n{tail}")
        return json.loads(res_file.read_text())


def warm_up(code, threads, cache, c0=None, t_end=None):
    """The smallest scene with cold caches, then again until a run compiles nothing (numba may
    still add entries to its index on the first warm run): compile time is the excess of the
    runs that compiled over the last one."""
    runs = [spawn(code, WARMUP, threads, cache, c0, t_end)]
    while runs[-1]["compiled_in_run"] and len(runs) <= WARM_TRIES:
        runs.append(spawn(code, WARMUP, threads, cache, c0, t_end))
    return runs


def matched_N(n_particles, near):
    """The rhodsph N (rhodsph.cases.ring_disc) whose particle count is nearest n_particles."""
    from rhodsph import cases

    Ns = range(max(5, near - 4), near + 5)
    return min(Ns, key=lambda N: (abs(cases.ring_disc(N)[0].size - n_particles), abs(N - near)))


# ---------------------------------------------------------------------------------------------
# the table, the files
# ---------------------------------------------------------------------------------------------
def table(runs, compile_s):
    lines = [f"{'code':>8} {'res':>7} {'particles':>9} {'steps':>6} {'wall s':>8} {'setup s':>7} "
             f"{'err max':>8} {'err max+dx/2':>12} {'err moments':>11}  status"]
    for r in runs:
        flag = " (compiled in the run)" if r["compiled_in_run"] else ""
        lines.append(f"{r['code']:>8} {r['resolution_name'] + ' = ' + str(r['resolution']):>7} {r['n_particles']:>9} "
                     f"{r['n_steps']:>6} {r['wall_time_s']:>8.2f} {r['setup_s']:>7.2f} {100 * r['error_max']:>7.2f}% "
                     f"{100 * r['error_max_half']:>11.2f}% {100 * r['error_moment']:>10.2f}%  {r['status']}{flag}")
    lines.append("compile time (cold minus warm cache, nx = N = %d): %s" % (
        WARMUP, ", ".join(f"{c} {s:.1f} s" for c, s in compile_s.items())))
    return "\n".join(lines)


def write_results(out, results):
    out.mkdir(parents=True, exist_ok=True)
    (out / "vs_pysph.json").write_text(json.dumps(results, indent=1) + "\n")
    with open(out / "vs_pysph.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=CSV_KEYS, extrasaction="ignore")
        w.writeheader()
        w.writerows(results["runs"])
    from rhodsph import figures

    figures.draw("speed-accuracy", [out / "vs_pysph.json"], out / "speed_accuracy_vs_pysph.png",
                 tolerance=FIGURE_TOLERANCE)
    return [out / n for n in ("vs_pysph.json", "vs_pysph.csv", "speed_accuracy_vs_pysph.png")]


def _versions():
    import numba

    import rhodsph

    v = {"python": platform.python_version(), "numpy": np.__version__, "numba": numba.__version__,
         "rhodsph": rhodsph.__version__}
    src = Path(rhodsph.__file__).resolve().parent  # the rhodsph the runs import, and its git state
    git = subprocess.run(["git", "-C", str(src), "rev-parse", "HEAD"], capture_output=True, text=True)
    if git.returncode == 0:
        dirty = subprocess.run(["git", "-C", str(src), "status", "--porcelain", "--", "."], capture_output=True, text=True)
        v["rhodsph_git"] = {"commit": git.stdout.strip(), "uncommitted_changes": bool(dirty.stdout.strip()),
                            "package": str(src)}
    try:
        from importlib.metadata import version

        v["pysph"] = version("pysph")
        v["compyle"] = version("compyle")
        v["cython"] = version("cython")
    except Exception:  # noqa: BLE001 (metadata only)
        pass
    return v


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--nx", type=int, nargs="+", default=[20, 40, 60, 80],
                   help="PySPH resolutions nx = 1/dx; rhodsph runs the N of the nearest particle count")
    p.add_argument("--threads", type=int, default=2, help="threads of every run, both codes (default 2)")
    p.add_argument("--out", type=Path, default=OUT, help=f"folder of the results (default {OUT})")
    p.add_argument("--worker", choices=("pysph", "rhodsph"), help=argparse.SUPPRESS)
    for name, typ in (("--resolution", int), ("--workdir", str), ("--worker-out", str), ("--c0", float),
                      ("--t-end", float)):
        p.add_argument(name, type=typ, help=argparse.SUPPRESS)
    args = p.parse_args(argv)
    if args.worker:
        return _worker(args)
    if any(n < 5 for n in args.nx) or args.threads < 1:
        p.error("--nx values must be >= 5 and --threads >= 1")
    if importlib.util.find_spec("pysph") is None:
        sys.exit(f"benchmarks/vs_pysph.py needs PySPH {PYSPH_VERSION}, which is not installed: "
                 "pip install -e '.[bench]' (builds from source, about 3 min; needs a C++ compiler)")
    from importlib.metadata import version

    if version("pysph") != PYSPH_VERSION:
        print(f"note: PySPH {version('pysph')} is installed; the benchmark pins {PYSPH_VERSION}")

    load0 = os.getloadavg()
    started = dt.datetime.now(dt.timezone.utc)
    with tempfile.TemporaryDirectory(prefix="vs_pysph_cache_") as cache:
        t0 = time.perf_counter()
        warmups = warm_up("pysph", args.threads, cache)
        scene = warmups[0]["scene"]
        c0, t_end = scene["c0_over_A0R"], scene["A0_t_end"]
        warmups += warm_up("rhodsph", args.threads, cache, c0, t_end)
        for w in warmups:
            w.pop("scene", None)
        compile_s = {}
        for code in ("pysph", "rhodsph"):
            ws = [w for w in warmups if w["code"] == code]
            if ws[-1]["compiled_in_run"]:
                raise RuntimeError(f"{code} still compiled in its warm-up run {len(ws)}: compile time cannot be "
                                   "told apart")
            compile_s[code] = sum(w["wall_time_s"] for w in ws[:-1]) - (len(ws) - 1) * ws[-1]["wall_time_s"]
        print(f"scene (from PySPH's example): A0 t_end = {t_end:.4g}, c0 = {c0:.4g} A0 R; "
              f"compile: PySPH {compile_s['pysph']:.1f} s, rhodsph {compile_s['rhodsph']:.1f} s "
              f"(warm-ups took {time.perf_counter() - t0:.0f} s)", flush=True)
        runs = []
        for nx in args.nx:
            r = spawn("pysph", nx, args.threads, cache)
            r.pop("scene")
            runs.append(r)
            N = matched_N(r["n_particles"], nx)
            runs.append(spawn("rhodsph", N, args.threads, cache, c0, t_end))
            for q in runs[-2:]:
                print(f"  {q['code']:>7} {q['resolution_name']} = {q['resolution']}: {q['n_particles']} particles, "
                      f"{q['wall_time_s']:.1f} s, error {100 * q['error_max_half']:+.2f} % (max + dx/2)", flush=True)
    load1 = os.getloadavg()
    versions = _versions()
    results = {
        "benchmark": "vs_pysph",
        "date": started.isoformat(timespec="seconds"),
        "host": {"machine": platform.machine(), "cpus": os.cpu_count(), "threads": args.threads,
                 "load_1_5_15_before": list(load0), "load_1_5_15_after": list(load1)},
        "versions": versions,
        "codes": {"pysph": f"PySPH {versions.get('pysph', '?')} (WCSPH example)", "rhodsph": "rhodsph (rhod)"},
        "scene": scene,
        "compile_s": compile_s,
        "warmup_runs": warmups,
        "runs": runs,
    }
    print(table(runs, compile_s))
    print(f"load average (1, 5, 15 min) before {load0[0]:.2f} {load0[1]:.2f} {load0[2]:.2f}, "
          f"after {load1[0]:.2f} {load1[1]:.2f} {load1[2]:.2f}")
    for f in write_results(args.out, results):
        print(f"wrote {f}")


if __name__ == "__main__":
    main()
