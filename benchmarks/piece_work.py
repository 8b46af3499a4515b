"""Where the coalescence's CSF work goes, piece by piece: the W_sigma gap split between the merged
drop and the spray, and within the merged drop between its outer row and the rows under it.

The CSF power of every particle is taken from each Runge-Kutta stage (pass C's per-particle
F_sigma.u, the budget's own numbers) and combined with the stage weights, so the per-particle
work of a step sums to the budget's dW_sigma to round-off (printed: "split error"). A step's work
goes to the piece the particle belongs to at the last neighbour-list rebuild (the labels
"zero-net-force" uses): the largest piece is the merged drop (before contact: the modelled drop,
one of the two), the rest is spray and strands. Within the merged drop the work is split by the
particle's lambda at the step's last stage (outer row lambda < OUTER_LAMBDA).

The level set is split the same way: sigma L_F of the merged drop's particles alone (with their
mirror images), and the rest of the whole cloud's sigma L_F. So the gap
((E_sigma0 - E_sigma) - W_sigma)/dE = gap(drop) + gap(spray) with

    gap(drop)  = (E_sigma0 - sigma L_F(drop) - W_sigma(drop)) / dE
    gap(spray) = (- sigma (L_F - L_F(drop)) - W_sigma(spray)) / dE

(the spray's surface was created from the drop's, so its share is what the drop lost without
CSF work on the spray). A gap that drifts in gap(drop) is CSF work on the merged drop's own
surface that its level set does not see; one that drifts in gap(spray) is surface created or
destroyed where the CSF does not act.

Two more readings of the merged drop: "rel sph", the release of the CSF's own surface length
sigma sum V delta_F over its forced particles, next to the level set's "rel ls" (a CSF whose work
follows its own surface measure has W_sigma(drop) = rel sph); and the work done on particles whose
curvature is beyond any the resolved drop has (|kappa| R >= SPIKE_KAPPA, convex and concave apart).
--window T1 T2 also reports how the CSF work of [T1, T2) is spread over the particles (how much of
it the 1 / 5 / 20 % with the most carry), split by |kappa| band (KAPPA_BANDS), and --map draws it.

    python benchmarks/piece_work.py --N 40 60 --t-end 6.1
    python benchmarks/piece_work.py --N 40 --set riemann_beta=c0
    python benchmarks/piece_work.py --N 40 --t-end 5 --window 3.75 5 --map work.png

Prints figures; asserts nothing.
"""
from __future__ import annotations

import argparse
import math
import time

import numpy as np

from rhodsph import cases, levelset
from rhodsph.energy import Budget
from rhodsph.fields import A_LAM, C_DELTA_F, C_FORCED, C_KAPPA, C_P_CORR, C_P_SIGMA, Y_RHO, Y_X, Y_Y
from rhodsph.solver import Solver, Unstable
from rhodsph.terms import surface_tension as st

from csf_work_sources import parse_options, probing

OUTER_LAMBDA = 0.6  # the outer row's lambda (0.50 on a flat lattice row, the second row 0.69)
KAPPA_BANDS = (0.0, 1.0, 2.0, 4.0, 8.0, np.inf)  # |kappa| R bands of the window's split (the merged drop's
# circle has 1/sqrt 2; its elongated shapes reach about 3 at their tips)
SPIKE_KAPPA = 4.0  # |kappa| R above any curvature of the resolved merged drop: the rows' "spike" columns


class PieceSolver(Solver):
    """A Solver that keeps each stage's per-particle CSF and correction power."""

    def rhs(self, Y, stage):
        K, pw = super().rhs(Y, stage)
        n = self.n
        if stage == 0:
            self.stage_p = []
        self.stage_p.append((self.C[:n, C_P_SIGMA] * self.multiplicity, self.C[:n, C_P_CORR] * self.multiplicity))
        return K, pw

    def step(self, dt, accept=None):
        powers = super().step(dt, accept)
        b = self.rk.b
        self.dw_sigma = dt * sum(bk * p[0] for bk, p in zip(b, self.stage_p))
        self.dw_corr = dt * sum(bk * p[1] for bk, p in zip(b, self.stage_p))
        return powers


def main_piece(solver):
    """Mask (solver order) of the modelled particles in the largest piece."""
    counts = np.bincount(solver.label, minlength=solver.n_pieces)
    return solver.label == int(np.argmax(counts))


def lengths(solver, case, main):
    """sigma L_F of the whole cloud and of the merged drop's particles alone (with their images)."""
    Y, m = solver.whole_state()
    vol = m / Y[Y_RHO]
    keep = np.tile(main[solver._inverse()], solver.multiplicity)
    kr = case.options["kernel_ratio"]
    whole = levelset.measure(Y[Y_X], Y[Y_Y], vol, case.dx, kr)
    drop = levelset.measure(Y[Y_X][keep], Y[Y_Y][keep], vol[keep], case.dx, kr)
    return case.sigma * whole["L_F"], case.sigma * drop["L_F"], whole["n_fragments"] + whole["n_drops"] - 1


def csf_length(solver, main):
    """sigma sum V delta_F over the merged drop's forced particles (with their images), as the last
    stage evaluated left it: the surface length the CSF force integrates over."""
    n = solver.n
    vol = solver.m / solver.Y[Y_RHO]
    forced = main & (solver.C[:n, C_FORCED] > 0)
    return solver.sigma * solver.multiplicity * float(np.sum((vol * solver.C[:n, C_DELTA_F])[forced]))


def spikes(solver, main):
    """How many of the merged drop's forced particles (modelled part) have |kappa| R >= SPIKE_KAPPA."""
    n = solver.n
    forced = main & (solver.C[:n, C_FORCED] > 0)
    spiky = forced & (np.abs(solver.C[:n, C_KAPPA]) >= SPIKE_KAPPA)
    return int(np.count_nonzero(spiky)), int(np.count_nonzero(forced))


def run(N, t_end, every, opts, window=None, map_file=None):
    opts = dict(opts)
    opts.setdefault("symmetry", "quarter")
    case = cases.coalescence(N=N, **opts)
    if not st.needs_pieces(st.mask(case.options["csf_corrections"])):
        raise SystemExit("the solver labels pieces only for corrections that need them (zero-net-force, "
                         "strand-tension): keep one of them on")
    solver = PieceSolver(case)
    with probing(solver):  # the t = 0 fields of pass C
        solver.rhs(solver.Y, 0)
    budget = Budget()
    dE, es0 = case.attrs["dE"], case.attrs["E_sigma0"]
    W = {"drop outer": 0.0, "drop inner": 0.0, "spray": 0.0, "convex spike": 0.0, "concave spike": 0.0}
    Wc = {"drop": 0.0, "spray": 0.0}
    split_err = 0.0
    rows = []
    w_win = np.zeros(solver.n)  # per-particle CSF work over the window, by particle id
    w_kappa = np.zeros(len(KAPPA_BANDS) - 1)  # the window's CSF work by |kappa| of the step's last stage
    t, steps, status, next_print = 0.0, 0, "complete", 0.0
    wall0 = time.perf_counter()
    while True:
        if t >= next_print - 1e-12 or t >= t_end - 1e-12:
            main = main_piece(solver)
            es, es_drop, pieces = lengths(solver, case, main)
            rows.append((t, budget.W_sigma, dict(W), dict(Wc), budget.W_corr, es, es_drop, pieces,
                         csf_length(solver, main), spikes(solver, main)))
            next_print += every
        if t >= t_end - 1e-12:
            break
        dt = min(solver.dt(), t_end - t)
        try:
            powers = solver.step(dt)
        except Unstable as exc:
            status = f"unstable at t = {t:.4g}: {exc}"
            break
        w_before = budget.W_sigma
        budget.advance(dt, solver.rk.b, powers)
        main = main_piece(solver)
        outer = solver.A[:solver.n, A_LAM] < OUTER_LAMBDA
        dws = solver.dw_sigma
        W["drop outer"] += float(np.sum(dws[main & outer]))
        W["drop inner"] += float(np.sum(dws[main & ~outer]))
        W["spray"] += float(np.sum(dws[~main]))
        kap = solver.C[:solver.n, C_KAPPA]
        W["convex spike"] += float(np.sum(dws[main & (kap <= -SPIKE_KAPPA)]))
        W["concave spike"] += float(np.sum(dws[main & (kap >= SPIKE_KAPPA)]))
        Wc["drop"] += float(np.sum(solver.dw_corr[main]))
        Wc["spray"] += float(np.sum(solver.dw_corr[~main]))
        split_err = max(split_err, abs(float(np.sum(dws)) - (budget.W_sigma - w_before)))
        if window is not None and window[0] <= t < window[1]:
            w_win[solver.pid] += dws
            band = np.clip(np.searchsorted(KAPPA_BANDS, np.abs(solver.C[:solver.n, C_KAPPA]), side="right") - 1,
                           0, len(KAPPA_BANDS) - 2)
            w_kappa += np.bincount(band, weights=dws, minlength=len(KAPPA_BANDS) - 1)
        t += dt
        steps += 1
    wall = time.perf_counter() - wall0
    if window is not None:
        report_window(solver, w_win, window, dE, N, map_file)
        print("  ... by |kappa| R of the step's last stage: " + ", ".join(
            f"[{a:g},{b:g}) {w / dE:+.4f}" for a, b, w in zip(KAPPA_BANDS[:-1], KAPPA_BANDS[1:], w_kappa)))
    print(f"\ncoalescence N = {N}, {opts}: n = {case.n}, {steps} steps, {wall:.0f} s, {status}; split error "
          f"{split_err / dE:.1e} dE per step; values / dE")
    k = format(SPIKE_KAPPA, "g")
    names = ("t", "W_sigma", "gap", "gap drop", "gap spr", "W outer", "W inner", "W spray", "s L spr", "Wc drop",
             "Wc spr", "pieces", "Lsph/LF", "rel sph", "rel ls", "W k<-" + k, "W k>" + k, "spikes")
    print(" ".join(f"{name:>8}" for name in names))
    sph0 = rows[0][-2]
    for t, ws, w, wc, wcorr, es, es_drop, pieces, sph, (n_spike, n_forced) in rows:
        w_drop = w["drop outer"] + w["drop inner"]
        signed = (ws, es0 - es - ws, es0 - es_drop - w_drop, -(es - es_drop) - w["spray"], w["drop outer"],
                  w["drop inner"], w["spray"], es - es_drop, wc["drop"], wc["spray"])
        tail = (sph0 - sph, es0 - es_drop, w["convex spike"], w["concave spike"])
        print(f"{t:>8.2f} " + " ".join(f"{v / dE:>+8.4f}" for v in signed) + f" {pieces:>8d} {sph / es_drop:>8.4f} "
              + " ".join(f"{v / dE:>+8.4f}" for v in tail) + f" {n_spike:>4d} of {n_forced:<4d}")


def report_window(solver, w_win, window, dE, N, map_file):
    """How concentrated the CSF work of the window is, and (optionally) a map of it on the
    particles' positions at the window's end (or where the run stopped)."""
    total = float(np.sum(w_win))
    order = np.sort(w_win)[::-1]
    n = w_win.size
    share = {f: float(np.sum(order[:max(1, int(f * n))])) for f in (0.01, 0.05, 0.2)}
    print(f"  window t = {window[0]:g} ... {window[1]:g}: CSF work {total / dE:+.4f} dE on {n} particles (modelled "
          f"part); the largest 1 / 5 / 20 % of particles carry {share[0.01] / dE:+.4f} / {share[0.05] / dE:+.4f} / "
          f"{share[0.2] / dE:+.4f} dE, the negative ones {float(np.sum(w_win[w_win < 0])) / dE:+.4f}")
    if map_file:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        Y, _ = solver.state()
        x, y = Y[Y_X], Y[Y_Y]
        lim = float(np.max(np.abs(w_win))) / dE
        fig, ax = plt.subplots(figsize=(7, 5))
        main = main_piece(solver)[solver._inverse()]
        top = np.argsort(w_win)[::-1][:max(1, int(0.01 * w_win.size))]
        sc = ax.scatter(x[main], y[main], c=w_win[main] / dE, s=6, cmap="RdBu_r", vmin=-0.05 * lim, vmax=0.05 * lim)
        ax.scatter(x[top], y[top], s=30, facecolors="none", edgecolors="k", linewidths=0.6,
                   label="the 1 % of particles with the most work")
        ax.legend(loc="upper right", fontsize=8)
        fig.colorbar(sc, label=f"CSF work over t = {window[0]:g}-{window[1]:g} / dE (colour clipped at 5 % of max)")
        ax.set_aspect("equal")
        ax.set_title(f"coalescence N = {N}, modelled quarter, positions at the window's end")
        fig.savefig(map_file, dpi=130, bbox_inches="tight")
        print(f"  map: {map_file}")


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--N", type=int, nargs="+", default=[20])
    p.add_argument("--t-end", type=float, default=6.1)
    p.add_argument("--every", type=float, default=0.25, help="print interval in R/U_ref")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="a run option (symmetry defaults to quarter; riemann_beta=c0, c0=40, ...)")
    p.add_argument("--window", type=float, nargs=2, metavar=("T1", "T2"),
                   help="also report how the CSF work of [T1, T2) is spread over the particles")
    p.add_argument("--map", help="with --window: a PNG of each particle's work over the window")
    args = p.parse_args(argv)
    for N in args.N:
        run(N, args.t_end, args.every, parse_options(args.set), args.window, args.map)


if __name__ == "__main__":
    main()
