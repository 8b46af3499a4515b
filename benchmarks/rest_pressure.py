"""Pressure of a drop released at rest (#13 item 3): does the mean interior pressure settle to the
Laplace pressure sigma/R, which mode carries its oscillation, and what damps it?

A static drop (rhodsph.cases.static_drop, quarter) starts at p = 0 (initial_pressure="zero"), so
surface tension must first compress it by sigma/(rho0 c0^2). This prints the mean pressure of the
interior particles (r < INTERIOR R) over sigma, averaged over the last 40 % of the run; the period
of its oscillation (the spectral peak) beside the breathing mode's 2 pi R/(j01 c0); the
oscillation's amplitude early (t = 0.5-2.5) and late (the last 2 R/U_ref) and the decay rate
between them, beside nu k^2/2 (k = j01/R), what shear viscosity alone gives a 2D sound wave with
no bulk viscosity. Snapshots must be dense (--dt-snap well under the breathing period): sampled
every 0.25 R/U_ref the breathing mode aliases into a slow swing of period ~3 R/U_ref.

    python benchmarks/rest_pressure.py --schemes rhod delta-plus --N 20 30 --Re 100 1000
    python benchmarks/rest_pressure.py --schemes rhod --N 20 30 --Re 1000 --set riemann_beta=c0

Prints figures; asserts nothing.
"""
from __future__ import annotations

import argparse
import math

import numpy as np

import rhodsph
from rhodsph import cases
from rhodsph.cli import set_items

INTERIOR = 0.5  # interior particles: r < INTERIOR R, outside the surface band (as validation.STATIC_INTERIOR)
BREATHING_J01 = 2.404825557695773  # first zero of J0: the breathing mode of a disc has omega = j01 c0/R


def interior_pressure(run, c0, rho0):
    """Mean pressure of the interior particles at each snapshot."""
    x, y, rho = run.x.values, run.y.values, run.rho.values
    inner = x * x + y * y < INTERIOR ** 2
    p = c0 * c0 * (rho - rho0)
    return np.array([p[k][inner[k]].mean() for k in range(p.shape[0])])


def oscillation(t, pm, t_end):
    """(period of the spectral peak after t = 0.5, amplitude early, amplitude late, decay rate)."""
    m = t > 0.5
    y = pm[m] - pm[m].mean()
    f = np.fft.rfftfreq(y.size, float(t[1] - t[0]))
    a = np.abs(np.fft.rfft(y * np.hanning(y.size)))
    period = 1.0 / f[1 + int(np.argmax(a[1:]))]
    early = (t >= 0.5) & (t <= 2.5)
    late = t >= t_end - 2.0
    a_early, a_late = 0.5 * np.ptp(pm[early]), 0.5 * np.ptp(pm[late])
    rate = math.log(a_early / a_late) / (0.5 * (t_end - 2.0 + t_end) - 1.5) if a_late > 0 else float("inf")
    return float(period), float(a_early), float(a_late), float(rate)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--schemes", nargs="+", default=["rhod", "delta-plus"])
    p.add_argument("--N", type=int, nargs="+", default=[20, 30])
    p.add_argument("--c0", type=float, nargs="+", default=[20.0])
    p.add_argument("--Re", type=float, nargs="+", default=[100.0])
    p.add_argument("--We", type=float, default=1.0)
    p.add_argument("--t-end", type=float, default=10.0)
    p.add_argument("--dt-snap", type=float, default=0.01)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--initial-pressure", default="zero", choices=("zero", "laplace"))
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="a run option for every run (riemann_beta=c0, shifting=false)")
    args = p.parse_args(argv)
    options = dict(set_items(args.set))
    print(f"static drop We = {args.We:g}, released at p = {args.initial_pressure}, to t = {args.t_end:g}; "
          f"mean interior pressure (r < {INTERIOR} R) / sigma; options {options or 'default'}")
    print(f"{'scheme':>10} {'N':>4} {'c0':>5} {'Re':>6} {'mean':>7} {'period':>7} {'breathing':>9} "
          f"{'amp early':>9} {'amp late':>8} {'decay':>7} {'nu k^2/2':>8}  status")
    for scheme in args.schemes:
        for N in args.N:
            for c0 in args.c0:
                for Re in args.Re:
                    case = cases.static_drop(N=N, We=args.We, Re=Re, scheme=scheme, c0=c0, symmetry="quarter",
                                             initial_pressure=args.initial_pressure, **options)
                    run = rhodsph.simulate(case, t_end=args.t_end, snapshots=int(round(args.t_end / args.dt_snap)),
                                           progress=False, threads=args.threads)
                    t = run.t_snap.values
                    if run.attrs["status"] != "complete" or t.size < 4 or t[-1] < 0.5 * args.t_end:
                        # no statistics from a run that stopped: its status and time say why
                        print(f"{scheme:>10} {N:>4} {c0:>5g} {Re:>6g} {'—':>7}  stopped at t = {float(t[-1]):.4g}: "
                              f"{run.attrs['status']} ({run.attrs.get('status_reason', '')})", flush=True)
                        continue
                    pm = interior_pressure(run, c0, case.options["rho0"]) / case.sigma
                    mean = float(pm[t >= 0.6 * t[-1]].mean())
                    period, a0, a1, rate = oscillation(t, pm, float(t[-1]))
                    nu = case.mu / case.options["rho0"]
                    print(f"{scheme:>10} {N:>4} {c0:>5g} {Re:>6g} {mean:>7.4f} {period:>7.4f} "
                          f"{2 * math.pi / (BREATHING_J01 * c0):>9.4f} {a0:>9.3f} {a1:>8.3f} {rate:>7.3f} "
                          f"{0.5 * nu * BREATHING_J01 ** 2:>8.4f}  {run.attrs['status']}", flush=True)


if __name__ == "__main__":
    main()
