"""Command-line interface (interface.md): case, run, levelset, figure, info.

Bad input (``rhodsph.errors.InputError``, raised by the package's checks and by the CLI's own)
gives one sentence on stderr and exit status 2; a failed (unstable) run exits 1; any other
exception is a fault of the code: its traceback goes to stderr and the exit status is 1.
"""
from __future__ import annotations

import argparse
import json
import logging
import math
import sys
import traceback

from . import __version__
from .errors import InputError
from .figures import NAMES as FIGURES

log = logging.getLogger("rhodsph")


class UsageError(InputError):
    """A mistake on the command line itself (arguments, --set items)."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        raise UsageError(message)


def _float(text):
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}")


def _value(text):
    """--set values: JSON where it parses (numbers, true/false, lists), else the string."""
    low = text.strip().lower()
    if low in ("inf", "+inf", "infinity"):
        return math.inf
    try:
        return json.loads(text)
    except json.JSONDecodeError:
        return text


def set_items(items):
    """The (key, value) pairs of ``--set KEY=VALUE`` items, both stripped, the value parsed by
    :func:`_value`; UsageError names an item without "=". The caller checks the keys."""
    pairs = []
    for item in items:
        if "=" not in item:
            raise UsageError(f"--set takes KEY=VALUE, got {item!r}")
        key, val = (part.strip() for part in item.split("=", 1))
        pairs.append((key, _value(val)))
    return pairs


# the datasets each figure is drawn from (`rhodsph figure --help`); <r> is the study's results folder
FIGURE_INPUTS = {
    "fig1": "the coalescence run dataset with snapshots (<r>/coalescence/rhod/N40/run.nc)",
    "fig2": "a coalescence energy dataset (<r>/coalescence/rhod/energy.nc), or one run and its surface dataset",
    "fig4": "an oscillating-drop energy dataset (<r>/oscillating-drop/rhod/energy.nc) and the run dataset "
            "of the N drawn, for the particle panels",
    "convergence": "energy datasets, one per case and scheme (<r>/*/*/energy.nc)",
    "speed-accuracy": "validation datasets (<r>/validation/*/validation.nc) and/or energy datasets, and/or the "
                      "results of benchmarks/vs_pysph.py (benchmarks/out/vs_pysph.json)",
    "stability": "the stability dataset (<r>/stability/oscillating-drop/stability.nc)",
    "ablation": "the ablation's energy datasets (results/ablation/*/*/energy.nc) and its break-up runs "
                "(results/ablation/oscillating-drop/*/N20/run.nc)",
}


def _parser():
    p = _Parser(prog="rhodsph", description="2D SPH drops with surface tension: cases, runs, level sets, figures.")
    p.add_argument("--version", action="version", version=f"rhodsph {__version__}")
    p.add_argument("-v", "--verbose", action="store_true", help="log at INFO level")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)

    c = sub.add_parser("case", help="build a scene and write it to a case file",
                       description="Build a scene (particles, scene constants, run options) and write it as a "
                                   "case file for `rhodsph run`. Units: R = rho0 = U_ref = 1.")
    c.add_argument("name", help="coalescence, oscillating-drop or static-drop")
    c.add_argument("--N", type=int, required=True, help="resolution R/dx, particles per drop radius (required)")
    c.add_argument("--Re", type=_float, default=None,
                   help="Reynolds number rho0 U_ref R/mu, inf for inviscid (default: the scene's, "
                        "242 coalescence, 194 oscillating drop, 100 static drop)")
    c.add_argument("--We", type=_float, default=None,
                   help="Weber number rho0 U_ref^2 R/sigma, inf for no surface tension (default: the scene's, "
                        "2 - sqrt(2) coalescence, 9.375 oscillating drop, 1 static drop)")
    c.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="a scene parameter or run option, repeatable, e.g. scheme=delta-plus, c0=15, a=1.0 "
                        "(default: none; an unknown key is refused with the list of valid ones)")
    c.add_argument("-o", "--output", required=True, help="the case file (netCDF) to write (required)")

    r = sub.add_parser("run", help="run a case file",
                       description="Run a case file to --t-end and write the run dataset. Checkpoints go to "
                                   "OUTPUT.ckpt/ while it runs and are removed when it completes. Exit status: "
                                   "0 complete, 1 unstable (last good state kept), 2 bad input, 3 suspended "
                                   "at --max-wall with a checkpoint (run again with --resume).")
    r.add_argument("case", help="a case file written by `rhodsph case`")
    r.add_argument("--t-end", type=_float, required=True, help="end time, in R/U_ref")
    r.add_argument("--snapshots", type=int, default=50,
                   help="number of snapshot intervals: snapshots at t_end k/SNAPSHOTS, k = 0..SNAPSHOTS (default 50)")
    r.add_argument("--threads", type=int, default=None,
                   help="numba threads (default: numba's, all cores); results do not depend on it")
    r.add_argument("--no-progress", action="store_true", help="no progress bar")
    r.add_argument("--resume", action="store_true",
                   help="continue from the newest valid checkpoint in OUTPUT.ckpt/ (start from t = 0 if none)")
    r.add_argument("--checkpoint-every", type=int, default=None, metavar="STEPS",
                   help="write a checkpoint every STEPS steps (default: by wall time only)")
    r.add_argument("--checkpoint-minutes", type=_float, default=None, metavar="MIN",
                   help="write a checkpoint every MIN minutes of wall time (default 10)")
    r.add_argument("--max-wall", type=_float, default=None, metavar="SECONDS",
                   help="stop after SECONDS of wall time with a checkpoint and exit 3 (a queue's time limit)")
    r.add_argument("-o", "--output", required=True, help="the run dataset (netCDF) to write")

    ls = sub.add_parser("levelset", help="free-surface length and E_sigma of every snapshot")
    ls.add_argument("run", help="a run dataset written by `rhodsph run` (or the workflow)")
    ls.add_argument("-o", "--output", required=True, help="the surface dataset (netCDF) to write (required)")

    f = sub.add_parser("figure", help="draw a figure from run/energy datasets",
                       formatter_class=argparse.RawDescriptionHelpFormatter,
                       description="Draw one figure from datasets (the kinds are told apart by their content, "
                                   "in any order). The datasets each figure needs:\n\n"
                                   + "\n".join(f"  {n:<15} {FIGURE_INPUTS.get(n, '(see rhodsph.figures)')}" for n in FIGURES)
                                   + "\n\nExample (the default study's results):\n"
                                     "  rhodsph figure fig4 results/default/oscillating-drop/rhod/energy.nc \\\n"
                                     "      results/default/oscillating-drop/rhod/N40/run.nc -o fig4.png")
    f.add_argument("name", help=", ".join(FIGURES))
    f.add_argument("inputs", nargs="+", help="the datasets the figure needs (see above)")
    f.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="a drawing option, repeatable, e.g. N=32 (fig2, fig4; default: the finest complete run), "
                        "tolerance=0.05 (speed-accuracy) (default: none)")
    f.add_argument("-o", "--output", required=True,
                   help="the image to write; its suffix picks the format (.png, .pdf, .svg) (required)")

    mv = sub.add_parser("movie", help="animate a run: particles beside the energy curves (MP4, or GIF without ffmpeg)",
                        description="One frame per snapshot of the run dataset: particles coloured by pressure or "
                                    "speed, the energy curves beside them with the frame's time marked. MP4 through "
                                    "ffmpeg where it is on PATH; otherwise (or for a .gif name) a GIF.")
    mv.add_argument("run", help="a run dataset written by `rhodsph run` (or the workflow)")
    mv.add_argument("-o", "--output", required=True, help="the animation, .mp4 or .gif (.mp4 without ffmpeg: the .gif beside it)")
    mv.add_argument("--colour", default="pressure", choices=("pressure", "speed"),
                    help="colour the particles by pressure or by |u| (default pressure)")
    mv.add_argument("--fps", type=_float, default=8, help="frames per second (default 8)")
    mv.add_argument("--max-frames", type=int, default=None,
                    help="at most this many frames, evenly spread over the snapshots (default: all)")
    mv.add_argument("--no-progress", action="store_true", help="no progress bar")

    i = sub.add_parser("info", help="one screen on a run: parameters, status, cost, energy closure")
    i.add_argument("run", help="a run dataset written by `rhodsph run` (or the workflow)")
    return p


def _case_kwargs(args):
    from . import cases

    if args.name not in cases.KNOWN:
        raise UsageError(f"unknown case {args.name!r}; known cases: {', '.join(cases.KNOWN)}")
    kw = {"N": args.N}
    if args.Re is not None:
        kw["Re"] = args.Re
    if args.We is not None:
        kw["We"] = args.We
    builder = cases.BUILDERS[args.name]
    import inspect

    from .options import DEFAULTS

    scene_keys = [k for k in inspect.signature(builder).parameters if k not in ("N", "opts")]
    valid = sorted(set(scene_keys) | set(DEFAULTS))
    for key, val in set_items(args.set):
        if key not in valid:
            raise UsageError(f"unknown --set key {key!r}; valid keys for {args.name}: {', '.join(valid)}")
        kw[key] = val
    return kw


def cmd_case(args):
    from . import cases

    kw = _case_kwargs(args)
    case = cases.build(args.name, **kw)
    case.write(args.output)
    log.info("wrote %s (%d particles)", args.output, case.n)
    return 0


def cmd_run(args):
    from . import io
    from .cases import Case
    from .simulate import simulate

    try:
        ds = io.read(args.case)
        case = Case.from_dataset(ds)
    except (OSError, KeyError) as exc:
        raise UsageError(f"cannot read case file {args.case!r}: {exc}")
    from .checkpoint import Suspended

    try:
        run = simulate(case, t_end=args.t_end, snapshots=args.snapshots, path=args.output,
                       threads=args.threads, progress=not args.no_progress, resume=args.resume,
                       checkpoint_every=args.checkpoint_every, checkpoint_minutes=args.checkpoint_minutes,
                       max_wall_s=args.max_wall)
    except Suspended as exc:
        print(f"rhodsph: {exc} (rhodsph run ... --resume)", file=sys.stderr)
        return 3
    if run.attrs["status"] != "complete":
        print(f"rhodsph: run unstable: {run.attrs['status_reason']} (last good state kept in {args.output})",
              file=sys.stderr)
        return 1
    return 0


def cmd_levelset(args):
    from . import levelset

    levelset.main_levelset(args.run, args.output)
    return 0


def cmd_figure(args):
    if args.name not in FIGURES:
        raise UsageError(f"unknown figure {args.name!r}; known figures: {', '.join(FIGURES)}")
    import inspect

    from . import figures

    allowed = [k for k in inspect.signature(figures.DRAW[args.name]).parameters if k not in ("inputs", "output")]
    opts = {}
    for key, val in set_items(args.set):
        if key not in allowed:
            raise UsageError(f"unknown option {key!r} for figure {args.name}; valid: {', '.join(allowed) or 'none'}")
        opts[key] = val
    figures.draw(args.name, args.inputs, args.output, **opts)
    return 0


def cmd_info(args):
    from . import io

    try:
        ds = io.read(args.run)
    except OSError as exc:
        raise UsageError(f"cannot read run {args.run!r}: {exc}")
    if "E_tot" not in ds:
        raise UsageError(f"{args.run!r} is not a run dataset (no E_tot)")
    a = ds.attrs
    e = ds["E_tot"].values
    ek0 = float(ds["E_K"].values[0])
    scale = max(abs(ek0), float(a.get("dE", 0.0)) or 0.0, 1e-300)
    lines = [
        f"{args.run}: {a.get('case')} N={a.get('N')} scheme={a.get('scheme')} ({ds.sizes.get('particle', 0)} particles)",
        f"  Re={a.get('Re')} We={a.get('We')} c0={a.get('c0')} cfl={a.get('cfl')} kernel_ratio={a.get('kernel_ratio')}"
        f" shifting={a.get('shifting')} csf={a.get('csf_corrections')}",
        f"  status: {a.get('status')} {a.get('status_reason', '')}".rstrip(),
        f"  t_end={a.get('t_end')} reached t={float(ds['t'].values[-1]):.6g} in {a.get('n_steps')} steps,"
        f" wall {float(a.get('wall_time_s', 0)):.1f} s, {float(a.get('particle_steps_per_s', 0)):.3g} particle-steps/s"
        f" on {a.get('threads')} threads",
        f"  E_K: {ek0:.6g} -> {float(ds['E_K'].values[-1]):.6g};  E_C: {float(ds['E_C'].values[0]):.3g} -> {float(ds['E_C'].values[-1]):.3g}",
        f"  Q_diss={float(ds['Q_diss'].values[-1]):.6g}  W_sigma={float(ds['W_sigma'].values[-1]):.6g}",
        f"  energy closure max|E_tot - E_tot(0)| = {float(abs(e - e[0]).max()):.3e}"
        f" ({float(abs(e - e[0]).max()) / scale:.2e} of max(E_K(0), dE))",
        f"  rhodsph {a.get('rhodsph_version')}, code {a.get('code_version', 'unrecorded')}",
        f"  options: {a.get('config_json', '')}",
        "  model constants: " + ", ".join(f"{k}={v:g}" for k, v in json.loads(a.get("model_constants_json", "{}")).items()),
    ]
    print("\n".join(lines))
    return 0


def cmd_movie(args):
    from .movie import movie

    info = movie(args.run, args.output, colour=args.colour, fps=args.fps, max_frames=args.max_frames,
                 progress=not args.no_progress)
    if info["output"] != str(args.output):
        print(f"rhodsph: no ffmpeg on PATH: wrote {info['output']} (GIF, {info['frames']} frames)", file=sys.stderr)
    return 0


COMMANDS = {"case": cmd_case, "run": cmd_run, "levelset": cmd_levelset, "figure": cmd_figure, "info": cmd_info,
            "movie": cmd_movie}


def main(argv=None):
    parser = _parser()
    try:
        args = parser.parse_args(argv)
    except UsageError as exc:
        print(f"rhodsph: {exc}", file=sys.stderr)
        return 2
    logging.basicConfig(level=logging.INFO if args.verbose else logging.WARNING,
                        format="%(levelname)s %(name)s: %(message)s")
    try:
        return COMMANDS[args.command](args)
    except InputError as exc:
        msg = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        print(f"rhodsph: {msg}", file=sys.stderr)
        return 2
    except Exception:  # a fault of the code, not of the input: keep the traceback
        traceback.print_exc()
        print("rhodsph: internal error (the traceback above); please report it", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
