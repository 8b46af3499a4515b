"""Which flow does the surface force's work go into: the resolved flow or the kernel-scale
velocity noise? The CSF work split by the scale of the velocity it acts on.

Each particle's surface-force power F_i.u_i (F_i = m_i a_sigma,i, CSF with every correction,
the budget's P_sigma + P_corr) is split into F_i.ubar_i, the work on the kernel-smoothed
velocity ubar_i = sum_j W_ij V_j u_j / sum_j W_ij V_j (the Shepard mean over i's support, i
included), and F_i.(u_i - ubar_i), the work on the velocity's kernel-scale part. The level set
sees the resolved surface only, so a CSF whose power matches the surface energy it releases
puts that power into the resolved flow; work on the kernel-scale part moves no resolved
surface and is dissipated. The split is taken on the state at the end of every step (a probe
evaluation of the right-hand side that leaves the run as it was) and integrated with the step,
from --t-from to --t-end, next to the budget's W_sigma, W_corr and the level set's
E_sigma(t_from) - E_sigma(t_end).

    python benchmarks/csf_scale_split.py coalescence --N 20 40 --set symmetry=quarter
    python benchmarks/csf_scale_split.py rest --N 20 40 --t-from 0 --t-end 6 --set symmetry=quarter

Prints figures; asserts nothing.
"""
from __future__ import annotations

import argparse

import numpy as np

import csf_work_sources as cws
from rhodsph.energy import Budget
from rhodsph.fields import C_ACC_SIGMA_X, C_ACC_SIGMA_Y, Y_RHO, Y_U, Y_V, Y_X, Y_Y
from rhodsph.kernel import w_np
from rhodsph.solver import Solver


def smoothed_velocity(s):
    """The Shepard mean of u over each modelled particle's support (ghosts included as
    neighbours), and the modelled particles' u."""
    n = s.n
    Ye = s._extend(s.Y)
    vol = s.m_ext / Ye[Y_RHO]
    counts = np.diff(s.start[: n + 1])
    rows = np.repeat(np.arange(n), counts)
    cols = s.nbr[s.start[0]: s.start[n]].astype(np.int64)
    r = np.hypot(Ye[Y_X][rows] - Ye[Y_X][cols], Ye[Y_Y][rows] - Ye[Y_Y][cols])
    w = w_np(r, s.h) * vol[cols]  # zero beyond the support (the list's skin)
    w0 = w_np(0.0, s.h) * vol[:n]
    den = np.bincount(rows, weights=w, minlength=n) + w0
    ub = (np.bincount(rows, weights=w * Ye[Y_U][cols], minlength=n) + w0 * Ye[Y_U][:n]) / den
    vb = (np.bincount(rows, weights=w * Ye[Y_V][cols], minlength=n) + w0 * Ye[Y_V][:n]) / den
    return ub, vb, Ye[Y_U][:n], Ye[Y_V][:n]


def split_power(s):
    """(total, on the smoothed velocity) surface-force power of the whole scene at the current
    state."""
    with cws.probing(s):
        s.rhs(s.Y, 0)
        fx = s.m[: s.n] * s.C[: s.n, C_ACC_SIGMA_X]
        fy = s.m[: s.n] * s.C[: s.n, C_ACC_SIGMA_Y]
        ub, vb, u, v = smoothed_velocity(s)
    k = s.multiplicity
    return k * float(np.sum(fx * u + fy * v)), k * float(np.sum(fx * ub + fy * vb))


def run(scene, N, t_from, t_end, opts, amplitude):
    case = cws.build(scene, N, opts, amplitude, cws.RE, cws.WE)
    s = Solver(case)
    budget = Budget()
    W_tot = W_smooth = 0.0
    win = cws.Window(s, budget, case, t_from)
    for dt in win.steps(t_end):
        if win.open:
            p_tot, p_smooth = split_power(s)
            W_tot += dt * p_tot
            W_smooth += dt * p_smooth
    dw, dc, dls = win.release()
    return dict(t=win.t, steps=win.n_steps, status=win.status, W_tot=W_tot, W_smooth=W_smooth,
                dW_sigma=dw, dW_corr=dc, dls=dls)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("scene", choices=("rest", "disc", "coalescence"))
    p.add_argument("--N", type=int, nargs="+", default=[20])
    p.add_argument("--t-from", type=float, default=0.7, help="start of the window (coalescence: contact + 0.5)")
    p.add_argument("--t-end", type=float, default=6.1)
    p.add_argument("--amplitude", type=float, default=0.2, help="disc: the mode-2 amplitude (R)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="a run option (symmetry=quarter, riemann_beta=c0, csf_corrections=...)")
    args = p.parse_args(argv)
    opts = cws.parse_options(args.set)
    de = cws.DE
    for N in args.N:
        r = run(args.scene, N, args.t_from, args.t_end, opts, args.amplitude)
        print(f"\n{args.scene} N = {N} {opts}: {r['steps']} steps, {r['status']}; window [{args.t_from:g}, {r['t']:.3f}], in dE")
        print(f"  budget: W_sigma {r['dW_sigma'] / de:+.4f}, W_corr {r['dW_corr'] / de:+.4f}; level set "
              f"E_sigma(t_from) - E_sigma {r['dls'] / de:+.4f}; W_sigma - level set {(r['dW_sigma'] - r['dls']) / de:+.4f}")
        print(f"  probe: surface-force work {r['W_tot'] / de:+.4f} (budget W_sigma + W_corr "
              f"{(r['dW_sigma'] + r['dW_corr']) / de:+.4f}) = on the smoothed velocity {r['W_smooth'] / de:+.4f} "
              f"+ on its kernel-scale part {(r['W_tot'] - r['W_smooth']) / de:+.4f}")
        print(f"  smoothed-velocity work - level set {(r['W_smooth'] - r['dls']) / de:+.4f}")


if __name__ == "__main__":
    main()
