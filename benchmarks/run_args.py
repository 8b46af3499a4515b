"""The run options on the command line of the scene benchmarks (scene_gaps.py, thread_neck.py,
thread_flags.py, rest_drop_work.py): one definition of the flags and of how they become the
options of cases.build, so that a run named in docs/reproduction.md by one script's flags is the
same run under another's."""
from __future__ import annotations

from rhodsph.cli import set_items
from rhodsph.options import BETAS, DEFAULT_CSF, DEFAULTS, SYMMETRIES
from rhodsph.terms.surface_tension import OPT_IN


def add(p, symmetry="none", with_default=(), with_help="opt-in corrections added to the default set"):
    """Add --threads, --symmetry, --riemann-beta, --cfl, --with and --set to the parser ``p``."""
    p.add_argument("--threads", type=int, default=2, help="numba threads")
    p.add_argument("--symmetry", default=symmetry, choices=SYMMETRIES)
    p.add_argument("--riemann-beta", default=DEFAULTS["riemann_beta"], choices=BETAS, help="rhod's Riemann dissipation")
    p.add_argument("--cfl", type=float, default=DEFAULTS["cfl"],
                   help="the step's CFL number: 0.99, 0.98 give other rounding trajectories of the same scheme")
    p.add_argument("--with", dest="with_", nargs="+", default=list(with_default), choices=OPT_IN, help=with_help)
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="any other run option for every run (kernel_ratio=5, c0=40)")


def options(args, corrections=True):
    """The run options these flags give: riemann_beta, cfl, symmetry (where not "none"), the
    default CSF set with --with's added (unless ``corrections`` is False: the caller sets its
    own), and --set's items last, so that they override."""
    opts = {"riemann_beta": args.riemann_beta, "cfl": args.cfl}
    if args.symmetry != "none":
        opts["symmetry"] = args.symmetry
    if corrections:
        opts["csf_corrections"] = list(DEFAULT_CSF) + args.with_
    return opts | dict(set_items(args.set))
