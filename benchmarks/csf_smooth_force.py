"""The surface force spread over each particle's kernel support (the opt-in CSF correction
"spread-force", rhodsph.terms.surface_tension) against the solver's default set, on the drop at
rest, the mode-2 disc and the coalescence: W_sigma against the level set step by step.

``csf_scale_split.py`` finds most of the coalescence's excess CSF work, and most of its growth
with N, in the work of the surface force on the kernel-scale part of the velocity (u minus its
Shepard mean over the support). "spread-force" spreads each particle's CSF force F_j over its
neighbours i with the weights W_ij V_i / D_j, D_j = sum_k W_jk V_k (j itself included): every
piece keeps its total force, and the power is sum_j F_j . ubar_j, ubar_j the Shepard-weighted
velocity seen from j (docs/physics.md, "What we changed").

    python benchmarks/csf_smooth_force.py coalescence --N 20 40 [--smooth]
    python benchmarks/csf_smooth_force.py rest --N 20 40 --t-end 6 [--smooth]

--smooth adds "spread-force" to the corrections (the default set, or those of --set
csf_corrections=...). Quarter domain unless --set symmetry=none. Prints W_sigma against the
level set's E_sigma0 - E_sigma at a few instants, max W_sigma, the excess after --t-from
(contact + 0.5 by default for the coalescence) and the energy closure, in the coalescence's dE;
asserts nothing.
"""
from __future__ import annotations

import argparse
import time

import csf_work_sources as cws
from rhodsph.energy import Budget, kinetic_energy
from rhodsph.eos import compressible_energy
from rhodsph.fields import Y_RHO, Y_U, Y_V
from rhodsph.options import DEFAULT_CSF
from rhodsph.solver import Solver

MARKS = (1.0, 2.0, 4.0, 6.0, 6.1, 10.0, 15.0, 20.0)  # instants printed (R/U_ref)


def run(scene, N, t_end, t_from, smooth, opts):
    case = cws.build(scene, N, opts, 0.2, cws.RE, cws.WE)
    s = Solver(case)
    b = Budget()

    def e_tot():
        Y, m = s.whole_state()
        return (kinetic_energy(m, Y[Y_U], Y[Y_V]) + compressible_energy(m, Y[Y_RHO], s.rho0, s.c0)
                - b.Q_diss - b.W_sigma - b.W_corr)

    de = cws.DE
    E0, Es0 = e_tot(), cws.surface_energy(s, case)
    max_w = max_dev = 0.0
    marks = [m for m in MARKS if m <= t_end + 1e-9]
    wall = time.perf_counter()
    print(f"\n{scene} N = {N}, smooth = {smooth}, {opts}")
    win = cws.Window(s, b, case, t_from)
    for _ in win.steps(t_end):
        t = win.t
        max_w, max_dev = max(max_w, b.W_sigma), max(max_dev, abs(e_tot() - E0))
        if marks and t >= marks[0] - 1e-9:
            marks.pop(0)
            ls = Es0 - cws.surface_energy(s, case)
            print(f"  t = {t:5.2f}: W_sigma {b.W_sigma / de:+.4f}, level set {ls / de:+.4f}, "
                  f"gap {(b.W_sigma - ls) / de:+.4f}, W_corr {b.W_corr / de:+.4f}, Q_diss {b.Q_diss / de:+.4f}")
    dw, _, dls = win.release()
    print(f"  {win.n_steps} steps in {time.perf_counter() - wall:.0f} s, {win.status}; max W_sigma {max_w / de:.4f}, "
          f"excess over [{t_from:g}, {win.t:.2f}] {(dw - dls) / de:+.4f}, max |E_tot - E_tot(0)| {max_dev / de:.1e} (dE)")


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("scene", choices=("rest", "disc", "coalescence"))
    p.add_argument("--N", type=int, nargs="+", default=[20])
    p.add_argument("--t-end", type=float, default=6.1)
    p.add_argument("--t-from", type=float, default=None, help="start of the excess window (coalescence: 0.7)")
    p.add_argument("--smooth", action="store_true", help='add "spread-force" to the CSF corrections')
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="a run option")
    args = p.parse_args(argv)
    opts = {"symmetry": "quarter", **cws.parse_options(args.set)}
    if args.smooth:
        corr = opts.get("csf_corrections", DEFAULT_CSF)
        corr = corr.replace(",", " ").split() if isinstance(corr, str) else list(corr)
        opts["csf_corrections"] = corr + ["spread-force"]
    t_from = args.t_from if args.t_from is not None else (0.7 if args.scene == "coalescence" else 0.0)
    for N in args.N:
        run(args.scene, N, args.t_end, t_from, args.smooth, opts)


if __name__ == "__main__":
    main()
