"""Where the surface-tension work goes: the CSF work split by correction, by surface row and by
dissipation channel, on the scenes of the W_sigma consistency issue.

Scenes (all at the coalescence's We = 2 - sqrt 2, Re = 242 unless given, so energies read in its
dE = 2 pi sigma R (2 - sqrt 2)):
  rest         the drop at rest, R = 1 (its surface energy cannot change: all W_sigma is spurious)
  disc         a disc of the merged drop's size, R = sqrt 2, with a small mode-2 potential flow
               (amplitude --amplitude R): W_sigma against the level set's E_sigma0 - E_sigma
  coalescence  the paper's two drops
  breakup      the paper's oscillating drop (its own Re = 194, We = 9.375 unless given; energies
               read in its E_K(0)): the level set's drop count is printed with each row, so the
               W_corr split can be read between the pinch-off and the reconnection

Along one run, every --split-every steps the right-hand side is evaluated again on the same state
with each default correction switched off in turn: P_sigma(all) - P_sigma(all but c) is what c
adds to the CSF power at that instant, integrated in time (rectangle rule) as dW[c]. The CSF
power is also split by lambda band of the particles that receive it (the outer rows have
lambda ~ 0.5, the bulk 1), twice: by each particle's lambda at the instant (a particle's band then
moves with its motion, so the split of a to-and-fro motion is biased) and by its lambda at t = 0
(fixed rows, ROW_EDGES: where the net work of a cycle goes), and the dissipation into Q_v (viscous) and Q_N
(the scheme's own).
E_K, W_sigma, the level set's E_sigma0 - E_sigma and drop count, and W_corr with what each
correction has added to it so far (the split above, cumulative) are printed every --every time.

    python benchmarks/csf_work_sources.py rest --N 20 30 40 --t-end 6
    python benchmarks/csf_work_sources.py disc --N 20 30 --t-end 30
    python benchmarks/csf_work_sources.py coalescence --N 20 30 --t-end 6.1
    python benchmarks/csf_work_sources.py breakup --N 40 --t-end 20 --every 0.5 --set symmetry=quarter

Prints figures; asserts nothing.
"""
from __future__ import annotations

import argparse
import contextlib
import math
import time

import numpy as np

from rhodsph import cases, levelset
from rhodsph.energy import Budget, kinetic_energy
from rhodsph.eos import compressible_energy
from rhodsph.fields import A_LAM, C_P_CORR, C_P_SIGMA, Y_RHO, Y_U, Y_V, Y_X, Y_Y
from rhodsph.options import DEFAULT_CSF
from rhodsph.solver import Solver, Unstable
from rhodsph.terms import surface_tension as st

WE, RE = 2.0 - math.sqrt(2.0), 242.0
DE = 2.0 * math.pi  # the coalescence's dE at We = 2 - sqrt 2 (sigma = 1/(2 - sqrt 2))
LAMBDA_BANDS = (0.0, 0.2, 0.5, 0.75, 0.95, 2.0)
# rows of the ring disc at t = 0 by lambda (outer 0.50, second 0.69, third 0.94, bulk 1)
ROW_EDGES = (0.0, 0.6, 0.8, 0.97, 2.0)
ROW_NAMES = ("outer row", "second", "third", "bulk")


def disc_case(N, amplitude, Re, We, **opts):
    """A disc of radius sqrt 2 (the merged drop), N particles per unit length, with the mode-2
    potential flow u = A x, v = -A y of linear amplitude ``amplitude`` (A = amplitude omega_2 / R)."""
    R = math.sqrt(2.0)
    x, y, dx = cases.ring_disc(int(round(N * R)), R=R, mirror_symmetric=opts.get("symmetry", "none") != "none")
    sigma = cases.sigma_from_we(We)
    omega = math.sqrt(6.0 * sigma / R ** 3)
    A = amplitude * omega / R
    u, v = A * x, -A * y
    keep = cases.modelled(opts.get("symmetry", "none"), x, y)
    c = cases.from_particles(x[keep], y[keep], u[keep], v[keep], dx, Re=Re, We=We,
                             volume=math.pi * R * R / x.size, **opts)
    c.attrs.update(E_sigma0=2 * math.pi * R * sigma, period=2 * math.pi / omega, R=R)
    return c


def build(scene, N, opts, amplitude, Re, We):
    if scene == "rest":
        return cases.static_drop(N=N, We=We, Re=Re, **opts)
    if scene == "disc":
        return disc_case(N, amplitude, Re, We, **opts)
    if scene == "breakup":
        own = {} if Re is None else {"Re": Re, "We": We}  # None: the scene's Re = 194, We = 9.375
        return cases.oscillating_drop(N=N, **own, **opts)
    return cases.coalescence(N=N, We=We, Re=Re, **opts)


@contextlib.contextmanager
def probing(solver):
    """Extra right-hand-side evaluations on the current state that leave the run as it was: rhs
    sets the shifting speed the next neighbour-list check reads (and Sun's displacement), so
    those, and the correction mask, are put back."""
    keep = (solver.corr, solver.vmax_shift, solver.sun_shift)
    try:
        yield solver
    finally:
        solver.corr, solver.vmax_shift, solver.sun_shift = keep


def split_powers(solver, corrections):
    """P_sigma + P_corr of the current state with all corrections, and without each in turn."""
    out = {}
    with probing(solver):
        for label, corr in [("all", corrections)] + [(c, [d for d in corrections if d != c]) for c in corrections]:
            solver.corr = st.mask(corr)
            _, pw = solver.rhs(solver.Y, 0)
            out[label] = (pw.P_sigma, pw.P_corr)
    return out


def band_of(lam, edges):
    return np.clip(np.searchsorted(edges, lam, side="right") - 1, 0, len(edges) - 2)


def band_powers(solver, row0):
    """CSF power of the current state (the last rhs evaluation) summed by lambda band of the
    instant, and by row at t = 0 (row0: each particle's ROW_EDGES band at t = 0, by particle id)."""
    n = solver.n
    p = solver.C[:n, C_P_SIGMA] * solver.multiplicity
    return (np.bincount(band_of(solver.A[:n, A_LAM], LAMBDA_BANDS), weights=p, minlength=len(LAMBDA_BANDS) - 1),
            np.bincount(row0[solver.pid], weights=p, minlength=len(ROW_NAMES)))


def advance(solver, budget, t, t_end):
    """One step of ``solver`` (at most to t_end) with ``budget`` advanced over it: (dt, None), or
    (0, the reason) when a guard trips (the state is left as it was)."""
    dt = min(solver.dt(), t_end - t)
    try:
        powers = solver.step(dt)
    except Unstable as exc:
        return 0.0, f"unstable at t = {t:.4g}: {exc}"
    budget.advance(dt, solver.rk.b, powers)
    return dt, None


class Window:
    """Steps a solver to t_end (``steps`` yields each step's dt) and records, at the first step
    boundary at or after t_from, the level set's surface energy and the budget's W_sigma and
    W_corr, so that a script can compare the CSF work over the window [t_from, t] with the level
    set's release (``release``). ``status`` is "complete" or the reason a guard tripped; ``t`` and
    ``n_steps`` where the run stopped."""

    def __init__(self, solver, budget, case, t_from):
        self.solver, self.budget, self.case, self.t_from = solver, budget, case, t_from
        self.t, self.n_steps, self.status = 0.0, 0, "complete"
        self.start = None  # (E_sigma, W_sigma, W_corr) at the window's start

    @property
    def open(self):
        return self.start is not None

    def steps(self, t_end):
        while self.t < t_end - 1e-12:
            if self.start is None and self.t >= self.t_from - 1e-12:
                self.start = (surface_energy(self.solver, self.case), self.budget.W_sigma, self.budget.W_corr)
            dt, failed = advance(self.solver, self.budget, self.t, t_end)
            if failed:
                self.status = failed
                return
            self.t += dt
            self.n_steps += 1
            yield dt

    def release(self):
        """(W_sigma, W_corr, E_sigma(t_from) - E_sigma(t)) over the window; NaN if it never opened."""
        if self.start is None:
            return float("nan"), float("nan"), float("nan")
        e0, w0, c0 = self.start
        return self.budget.W_sigma - w0, self.budget.W_corr - c0, e0 - surface_energy(self.solver, self.case)


def surface_state(solver, case):
    """(sigma L_F, n_drops) of the level set of the whole cloud (mirror images included)."""
    Y, m = solver.whole_state()
    vol = m / Y[Y_RHO]
    ls = levelset.measure(Y[Y_X], Y[Y_Y], vol, case.dx, case.options["kernel_ratio"])
    return case.sigma * ls["L_F"], int(ls["n_drops"])


def surface_energy(solver, case):
    return surface_state(solver, case)[0]


def run(scene, N, t_end, every, split_every, opts, amplitude, Re, We):
    case = build(scene, N, opts, amplitude, Re, We)
    corrections = list(case.options["csf_corrections"])
    solver = Solver(case)
    w = solver.multiplicity
    budget = Budget()
    Qv = Qn = 0.0
    dW = {c: 0.0 for c in corrections}
    dWcorr = {c: 0.0 for c in corrections}
    Wband = np.zeros(len(LAMBDA_BANDS) - 1)
    Wrow0 = np.zeros(len(ROW_NAMES))
    with probing(solver):  # lambda at t = 0
        solver.rhs(solver.Y, 0)
    row0 = np.empty(solver.n, dtype=np.int64)
    row0[solver.pid] = band_of(solver.A[:solver.n, A_LAM], ROW_EDGES)
    E0 = surface_energy(solver, case)
    Y = solver.Y
    etot0 = w * (kinetic_energy(solver.m, Y[Y_U], Y[Y_V]) + compressible_energy(solver.m, Y[Y_RHO], solver.rho0, solver.c0))
    t, steps, status = 0.0, 0, "complete"
    next_print = 0.0
    rows = []
    wall0 = time.perf_counter()
    while t < t_end - 1e-12:
        dt = min(solver.dt(), t_end - t)
        if steps % split_every == 0 and corrections:
            sp = split_powers(solver, corrections)
            for c in corrections:
                dW[c] += split_every * dt * (sp["all"][0] - sp[c][0])
                dWcorr[c] += split_every * dt * (sp["all"][1] - sp[c][1])
        if t >= next_print - 1e-12:
            Y = solver.Y
            ek = w * kinetic_energy(solver.m, Y[Y_U], Y[Y_V])
            es, nd = surface_state(solver, case)
            rows.append((t, ek, budget.W_sigma, budget.W_corr, E0 - es, Qv, Qn, nd, dict(dWcorr)))
            next_print += every
        try:
            powers = solver.step(dt)
        except Unstable as exc:
            status = f"unstable at t = {t:.4g}: {exc}"
            break
        budget.advance(dt, solver.rk.b, powers)
        Qv += dt * sum(b * p.P_v for b, p in zip(solver.rk.b, powers))
        Qn += dt * sum(b * p.P_N for b, p in zip(solver.rk.b, powers))
        now, fixed = band_powers(solver, row0)  # the last stage's split, weighted as the step: a diagnostic
        Wband += dt * now
        Wrow0 += dt * fixed
        t += dt
        steps += 1
    Y = solver.Y
    ek = w * kinetic_energy(solver.m, Y[Y_U], Y[Y_V])
    ec = w * compressible_energy(solver.m, Y[Y_RHO], solver.rho0, solver.c0)
    es, nd = surface_state(solver, case)
    rows.append((t, ek, budget.W_sigma, budget.W_corr, E0 - es, Qv, Qn, nd, dict(dWcorr)))
    wall = time.perf_counter() - wall0
    return {"case": case, "rows": rows, "dW": dW, "dWcorr": dWcorr, "Wband": Wband, "Wrow0": Wrow0, "status": status,
            "steps": steps, "wall": wall, "E_tot_err": ek + ec - etot0 - budget.Q_diss - budget.W_sigma - budget.W_corr}


def report(res, scale, label):
    case = res["case"]
    print(f"\n{label}: n = {case.n}, {res['steps']} steps, {res['wall']:.0f} s, {res['status']}; values / {scale[0]}")
    s = scale[1]
    # the corrections that add to W_corr (what the others add is round-off), by their last value
    split = [c for c in res["dWcorr"] if abs(res["dWcorr"][c]) > 1e-4 * s]
    print(f"{'t':>7} {'E_K':>9} {'W_sigma':>9} {'dE_sig_ls':>9} {'gap':>9} {'W_corr':>9} {'Q_v':>9} {'Q_N':>9} {'drops':>5}"
          + "".join(f" {c[:12]:>12}" for c in split))
    for t, ek, ws, wc, dls, qv, qn, nd, dwc in res["rows"]:
        print(f"{t:>7.3f} {ek / s:>9.4f} {ws / s:>+9.4f} {dls / s:>+9.4f} {(ws - dls) / s:>+9.4f} {wc / s:>+9.4f} {qv / s:>+9.4f} {qn / s:>+9.4f} {nd:>5}"
              + "".join(f" {dwc[c] / s:>+12.4f}" for c in split))
    print("  what each correction adds to W_sigma (and W_corr) along this run:")
    for c in res["dW"]:
        print(f"    {c:>15}: {res['dW'][c] / s:>+9.4f} ({res['dWcorr'][c] / s:>+9.4f})")
    names = [f"[{a:g},{b:g})" for a, b in zip(LAMBDA_BANDS[:-1], LAMBDA_BANDS[1:])]
    print("  W_sigma by lambda band: " + ", ".join(f"{n} {w / s:+.4f}" for n, w in zip(names, res["Wband"])))
    print("  ... by row at t = 0 (lambda " + "/".join(f"{e:g}" for e in ROW_EDGES[1:-1]) + "): "
          + ", ".join(f"{n} {w / s:+.4f}" for n, w in zip(ROW_NAMES, res["Wrow0"])))
    print(f"  E_tot - E_tot(0): {res['E_tot_err'] / s:+.2e}")


def parse_options(pairs):
    """Run options from KEY=VALUE strings (true/false as booleans, the numeric options as floats)."""
    opts = {}
    for kv in pairs:
        k, v = kv.split("=", 1)
        opts[k] = {"true": True, "false": False}.get(v, v)
        if k in ("c0", "cfl", "delta", "kernel_ratio"):
            opts[k] = float(v)
    return opts


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("scene", choices=("rest", "disc", "coalescence", "breakup"))
    p.add_argument("--N", type=int, nargs="+", default=[20])
    p.add_argument("--t-end", type=float, default=6.0)
    p.add_argument("--every", type=float, default=1.0, help="print interval in R/U_ref")
    p.add_argument("--split-every", type=int, default=10, help="steps between correction splits")
    p.add_argument("--amplitude", type=float, default=0.05, help="disc: mode-2 amplitude in R")
    p.add_argument("--Re", type=float, default=None, help="default: 242 (breakup: the scene's 194)")
    p.add_argument("--We", type=float, default=None, help="default: 2 - sqrt 2 (breakup: the scene's 9.375)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="a run option (symmetry=quarter, shifting=false, csf_corrections=band,renormalise)")
    args = p.parse_args(argv)
    opts = parse_options(args.set)
    if args.scene == "breakup":
        if (args.Re is None) != (args.We is None):
            p.error("breakup: give both --Re and --We, or neither (the scene's own)")
        Re, We = args.Re, args.We
    else:
        Re = RE if args.Re is None else args.Re
        We = WE if args.We is None else args.We
    for N in args.N:
        res = run(args.scene, N, args.t_end, args.every, args.split_every, opts, args.amplitude, Re, We)
        if args.scene in ("disc", "breakup"):
            ek0 = res["rows"][0][1]
            head = f"disc R = sqrt 2, mode 2, a = {args.amplitude}" if args.scene == "disc" else f"breakup, {opts}"
            report(res, ("E_K(0)", ek0), f"{head}, N = {N}")
        else:
            report(res, ("dE = 2 pi", DE * (2.0 - math.sqrt(2.0)) / We), f"{args.scene}, N = {N}, {opts}")


if __name__ == "__main__":
    main()
