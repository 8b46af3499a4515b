"""Frequency and viscous damping of small capillary oscillations against the linear 2D theory
(#13 item 2): omega and gamma against the exact linear viscous mode (rhodsph.validation.viscous_mode; the weak-damping gamma_n = 2 n (n - 1) nu/R^2
is 4.6 % (mode 2) and 6.5 % (mode 3) too high at Re = 100, 18-24 % at Re = 10, and the root's
frequency is below Lamb's omega_n^2 = n (n^2 - 1) sigma/(rho0 R^3) by 2.6 % (mode 2) at Re = 10).
The table gives gamma over both.

Each run is rhodsph.validation's capillary-oscillation scene (a = --amplitude, We = 1, Re =
--Re) at mode n, quarter-symmetric (even modes keep both mirror symmetries; an odd mode, turned
by cases.mode_phase to be symmetric about x = 0, needs --symmetry half or none), for --periods Lamb periods with CAP_SNAPSHOTS_PER_PERIOD snapshots each; omega
and gamma are fitted to the deformation the validation module measures (I_xx - I_yy over I_xx +
I_yy for mode 2; validation.mode_amplitude for mode n).

    python benchmarks/capillary_damping.py --schemes rhod delta-plus --N 20 30 40
    python benchmarks/capillary_damping.py --schemes rhod --N 20 30 40 --set riemann_beta=c0
    python benchmarks/capillary_damping.py --schemes rhod delta-plus --N 20 40 80 --Re 100 --plot docs/capillary_mode2_Re100.png

Prints figures (--plot also draws the deformation of every run against the exact mode's decay,
one panel per scheme and mode); asserts nothing.
"""
from __future__ import annotations

import argparse
import math
import time

import numpy as np

import rhodsph
from rhodsph import cases
from rhodsph import validation as V
from rhodsph.cli import set_items
from rhodsph.options import DEFAULT_CSF


def measure(scheme, N, n, args):
    opts = dict(scheme=scheme, symmetry=args.symmetry, **args.options)
    case = cases.oscillating_drop(N=N, a=args.amplitude, Re=args.Re, We=V.CAP_WE, mode=n, **opts)
    sigma, nu = case.sigma, case.mu / case.options["rho0"]
    g_ref, w_ref = V.viscous_mode(n, nu, sigma)  # the exact root's decay rate and frequency
    period = 2 * math.pi / V.lamb_frequency(n, sigma)  # run length and snapshots in Lamb periods
    t0 = time.perf_counter()
    run = rhodsph.simulate(case, t_end=args.periods * period,
                           snapshots=int(round(args.periods * V.CAP_SNAPSHOTS_PER_PERIOD)), progress=False,
                           threads=args.threads)
    wall = time.perf_counter() - t0
    ts, m = run.t_snap.values, run.m.values
    d = np.array([V.mode_amplitude(run.x.values[k], run.y.values[k], m, n) for k in range(ts.size)])
    late = ts >= args.skip * period  # the start is the potential flow, not the viscous mode: its
    w, g = V.fit_damped_oscillation(ts[late], d[late], w_ref, g_ref)  # vortical transient is left out
    return (w_ref, g_ref, w, g, wall, run.attrs["status"], budget(run, g_ref), V.viscous_damping(n, nu),
            (ts / period, d, g_ref * period))


def budget(run, g_ref):
    """Where the mode's energy went over the run, in units of E_K(0) (the mode's energy: it starts
    circular, all kinetic): W_sigma against the surface-energy change of two geometric measures,
    the level set's L_F and the Shepard contour's L_shepard (their difference from W_sigma is CSF
    work the geometry does not pay for; at these amplitudes the mode's energy is ~0.1-0.3 % of
    E_sigma, and L_F can drift from L_shepard over a few periods: physics.md §9), the viscous and
    the numerical dissipation apart, and the loss linear theory gives, 1 - exp(-2 gamma t)."""
    t = run.t.values
    ek0 = float(run.E_K.values[0])
    q_v = float(np.sum(0.5 * (run.P_v.values[1:] + run.P_v.values[:-1]) * np.diff(t)))
    q_n = float(np.sum(0.5 * (run.P_N.values[1:] + run.P_N.values[:-1]) * np.diff(t)))
    surf = rhodsph.levelset.surface(run.isel(t_snap=[0, run.t_snap.size - 1]))
    e_sig = surf.E_sigma.values
    l_shep = surf.L_shepard.values
    return {"W_sigma": float(run.W_sigma.values[-1]) / ek0, "dE_sigma": float(e_sig[0] - e_sig[-1]) / ek0,
            "dE_shepard": run.attrs["sigma"] * float(l_shep[0] - l_shep[-1]) / ek0,
            "Q_v": -q_v / ek0, "Q_N": -q_n / ek0, "linear": 1.0 - math.exp(-2.0 * g_ref * t[-1]),
            "E_tot": float(run.E_tot.values[-1] - run.E_tot.values[0]) / ek0}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--schemes", nargs="+", default=["rhod", "delta-plus"])
    p.add_argument("--N", type=int, nargs="+", default=[20, 30, 40])
    p.add_argument("--modes", type=int, nargs="+", default=[2])
    p.add_argument("--amplitude", type=float, default=V.CAP_AMPLITUDE)
    p.add_argument("--Re", type=float, default=V.CAP_RE)
    p.add_argument("--periods", type=float, default=V.CAP_PERIODS)
    p.add_argument("--symmetry", default="quarter", choices=("none", "half", "quarter"))
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--skip", type=float, default=0.0, metavar="PERIODS",
                   help="fit D(t) from this many periods on (the initial transient left out)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="a run option for every run (riemann_beta=c0, ale=true, csf_corrections=[])")
    p.add_argument("--plot", metavar="PNG", help="draw each run's deformation against the exact mode's decay")
    args = p.parse_args(argv)
    args.options = dict(set_items(args.set))
    print(f"capillary oscillation a = {args.amplitude:g} R, We = {V.CAP_WE:g}, Re = {args.Re:g}, "
          f"{args.periods:g} periods (fit from {args.skip:g}), symmetry {args.symmetry}, options {args.options or 'default'}")
    print(f"{'scheme':>10} {'mode':>4} {'N':>4} {'omega':>8} {'exact':>8} {'err':>7} {'gamma':>8} {'exact':>8} "
          f"{'gamma/exact':>11} {'/weak':>6} {'wall s':>7}  status")
    budgets = []
    curves = []
    for scheme in args.schemes:
        for n in args.modes:
            for N in args.N:
                w_ref, g_ref, w, g, wall, status, b, g_weak, curve = measure(scheme, N, n, args)
                curves.append((scheme, n, N, curve, g / g_ref, w / w_ref - 1.0, b["W_sigma"]))
                print(f"{scheme:>10} {n:>4} {N:>4} {w:>8.4f} {w_ref:>8.4f} {(w - w_ref) / w_ref:>+7.2%} "
                      f"{g:>8.4f} {g_ref:>8.4f} {g / g_ref:>11.3f} {g / g_weak:>6.3f} {wall:>7.1f}  {status}", flush=True)
                budgets.append((scheme, n, N, b))
    print("\nbudget over the run, in E_K(0): W_sigma, E_sigma(0) - E_sigma(end) of the level set (L_F) and of "
          "the Shepard contour, viscous and numerical dissipation, the linear theory's loss 1 - exp(-2 gamma t), "
          "E_tot drift")
    print(f"{'scheme':>10} {'mode':>4} {'N':>4} {'W_sigma':>8} {'dE_L_F':>8} {'dE_shep':>8} {'Q_v':>8} {'Q_N':>8} "
          f"{'linear':>8} {'E_tot':>9}")
    for scheme, n, N, b in budgets:
        print(f"{scheme:>10} {n:>4} {N:>4} {b['W_sigma']:>8.3f} {b['dE_sigma']:>8.3f} {b['dE_shepard']:>8.3f} "
              f"{b['Q_v']:>8.3f} {b['Q_N']:>8.3f} {b['linear']:>8.3f} {b['E_tot']:>+9.1e}")
    if args.plot:
        plot(curves, args)


def corrections_label(options):
    """The run's CSF corrections as changes to the default set ("default corrections", "+spread-force")."""
    given = options.get("csf_corrections")
    if given is None:
        return "default corrections"
    if isinstance(given, str):
        given = [] if given in ("none", "") else given.replace(",", " ").split()
    given = list(given)
    changes = [f"+{c}" for c in given if c not in DEFAULT_CSF] + [f"-{c}" for c in DEFAULT_CSF if c not in given]
    return "default corrections " + " ".join(changes) if changes else "default corrections"


def plot(curves, args):
    """One panel per (scheme, mode): the deformation D(t) of each N over its largest value, and the
    envelope +-exp(-gamma t) of the exact viscous mode, t in Lamb periods (every run of a panel has
    the same root, so the last run's decay per period draws it)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    panels = sorted({(c[0], c[1]) for c in curves}, key=lambda k: (args.schemes.index(k[0]), k[1]))
    fig, axes = plt.subplots(1, len(panels), figsize=(6.0 * len(panels), 3.8), squeeze=False)
    for ax, (scheme, n) in zip(axes[0], panels):
        for _, _, N, (tp, d, g_per_period), g_ratio, w_err, ws in [c for c in curves if c[:2] == (scheme, n)]:
            ax.plot(tp, d / np.max(np.abs(d)), lw=1.1,
                    label=f"N = {N}: gamma/exact {g_ratio:.2f}, omega {w_err:+.1%}, W_sigma {ws:.2f} E_K(0)")
        tt = np.linspace(0.0, args.periods, 200)
        env = np.exp(-g_per_period * (tt - 0.25))  # from the first extremum, a quarter period in
        ax.plot(tt, env, "k--", lw=0.9, label="exact viscous mode, envelope")
        ax.plot(tt, -env, "k--", lw=0.9)
        ax.set_xlabel("t / Lamb period")
        ax.set_ylabel("deformation / its largest value")
        ax.set_title(f"{scheme}, mode {n}, Re = {args.Re:g}, We = {V.CAP_WE:g}, a = {args.amplitude:g} R; "
                     f"{corrections_label(args.options)}", fontsize=8)
        ax.legend(fontsize=7, loc="lower left")
        ax.set_ylim(-1.6, 1.15)
    fig.tight_layout()
    fig.savefig(args.plot, dpi=120)
    print(f"wrote {args.plot}")


if __name__ == "__main__":
    main()
