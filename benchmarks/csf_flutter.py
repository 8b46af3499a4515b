"""Linear stability of a drop at rest: why the CSF force does spurious work (issue: W_sigma
consistency).

A drop at rest at its Laplace pressure is an equilibrium of the continuum equations and, with an
exact surface force, a stable one: E_K + E_C + E_sigma can only fall. This takes the Jacobian of
the solver's whole right-hand side, d(dY/dt)/dY (positions, velocities and densities of every
modelled particle; central differences of Solver.rhs on the ring disc at rest, the neighbour list
held fixed) and prints its eigenvalues with the largest real part: a positive real part is a mode
that grows from round-off. It also prints how far the CSF force is from a conservative one: for
a force that is minus the gradient of some energy, the stiffness K = d a_sigma/d x (equal masses)
is a symmetric matrix; its antisymmetric part (a circulatory force) does net work round every
closed orbit, and an oscillatory unstable pair (flutter) is the signature of such a force.

    python benchmarks/csf_flutter.py --N 10                      # the default model, whole drop
    python benchmarks/csf_flutter.py --N 20 30 --symmetry quarter
    python benchmarks/csf_flutter.py --N 10 --set Re=24.2 --set csf_corrections=none
    python benchmarks/csf_flutter.py --N 20 --symmetry quarter --set We=1 --set Re=100 --mode 2 \
        --set riemann_beta=c0-band --set csf_corrections=band,renormalise,...,balanced

--mode M also finds the eigenvalues of the capillary mode M: those whose eigenvector's velocity is
closest to the mode's potential flow u - i v = c z^(M-1) (cases.mode_flow), printed beside the
exact linear viscous root -gamma + i omega (validation.viscous_mode): a real part above -gamma is
a negative damping that the discrete operator adds to the resolved mode (Re=inf: the inviscid
part alone). Linearise with ``--set limiter=none``: at rest every slope is zero, where rhod's
MUSCL limiters are not differentiable, and with van Leer the closest eigenvalue (cos^2 0.44-0.87)
lies 15-35 % below the frequency the runs give; with no limiter it has cos^2 0.99 and omega 2.430
at N = 20 (runs: 2.423), so its real part is the resolved mode's damping (docs/physics.md §9).
rhod's default beta = min(3 max(U_L - U_R, 0), c0) has a kink at rest too, but it does not spoil
the mode: with limiter=none the closest eigenvalue has cos^2 0.98-0.99 under every riemann_beta
(N = 20, Re = 100: real part - (-gamma) +0.016 default, +0.009 c0, +0.014 c0-band + balanced).

    python benchmarks/csf_flutter.py --N 20 30 --symmetry quarter --set We=1 --set Re=inf --mode 2 \
        --set limiter=none --set riemann_beta=c0-band --set csf_corrections=band,...,balanced

The linearisation holds the neighbour list, the pieces and shifting fixed (Michel's shifting
velocity is |du|-proportional and has no linear part at rest). Prints figures; asserts nothing.
Cost: 2 x 5 n right-hand sides and a dense eigenproblem of size 5 n (n = modelled particles):
~1 min at n = 314 (N = 10 whole, or N = 20 quarter), ~10 min at n = 1257.
"""
from __future__ import annotations

import argparse
import math
import time

import numpy as np

from rhodsph import cases
from rhodsph import validation
from rhodsph.fields import A_LAM, C_ACC_SIGMA_X, C_ACC_SIGMA_Y, Y_RHO, Y_U, Y_V, Y_X, Y_Y
from rhodsph.solver import Solver

WE, RE = 2.0 - math.sqrt(2.0), 242.0  # the coalescence scene's
# central-difference steps: positions and velocities in R and U_ref, density in rho0
EPS = {Y_X: 1e-6, Y_Y: 1e-6, Y_U: 1e-6, Y_V: 1e-6, Y_RHO: 1e-8}


def jacobians(solver):
    """(J, J_sigma): d(dY/dt)/dY of the solver's state (rows and columns ordered x, y, u, v, rho,
    each over the modelled particles) and the CSF acceleration's part of it (2n rows: a_x, a_y)."""
    n = solver.n
    Y0 = solver.Y.copy()
    J = np.empty((5 * n, 5 * n))
    Js = np.empty((2 * n, 5 * n))

    def evaluate(Y):
        K, _ = solver.rhs(Y, 0)
        return K.ravel().copy(), solver.C[:n, [C_ACC_SIGMA_X, C_ACC_SIGMA_Y]].T.ravel().copy()

    for row, e in EPS.items():
        for i in range(n):
            Y = Y0.copy()
            Y[row, i] += e
            fp, sp = evaluate(Y)
            Y[row, i] -= 2.0 * e
            fm, sm = evaluate(Y)
            J[:, row * n + i] = (fp - fm) / (2.0 * e)
            Js[:, row * n + i] = (sp - sm) / (2.0 * e)
    solver.rhs(Y0, 0)
    return J, Js


def mode_eigenvalues(w, V, x, y, n, mode, count=3):
    """The ``count`` eigenvalues (Im > 0) whose eigenvectors' velocity part (u, v rows) is closest to
    the mode-``mode`` potential flow (cases.mode_flow), with that closeness: the squared
    cosine between the two velocity fields (equal masses), 1 for the mode's own flow."""
    ref = np.concatenate(cases.mode_flow(x, y, mode))
    ref /= np.linalg.norm(ref)
    vel = V[2 * n:4 * n, :]
    cos2 = np.abs(ref @ vel) ** 2 / np.sum(np.abs(vel) ** 2, axis=0)
    cos2[w.imag <= 0] = 0.0
    order = np.argsort(-cos2)[:count]
    return [(w[q], cos2[q]) for q in order]


def analyse(N, opts, Re, top=4, We=WE, mode=None, relax=0):
    case = cases.static_drop(N=N, We=We, Re=Re, **opts)
    solver = Solver(case)
    if relax:  # linearise about the discrete equilibrium the ring disc relaxes to, not the ring disc
        from csf_balance import relax as relax_drop
        relax_drop(solver, relax)
    n = solver.n
    t0 = time.perf_counter()
    J, Js = jacobians(solver)
    w, V = np.linalg.eig(J)
    wall = time.perf_counter() - t0
    K = Js[:, :2 * n]
    asym = np.linalg.norm(K - K.T) / np.linalg.norm(K + K.T)
    x, y = solver.Y[Y_X], solver.Y[Y_Y]
    r = np.hypot(x, y)
    lam = solver.A[:n, A_LAM]
    unstable = w.real > 1e-6
    osc = unstable & (np.abs(w.imag) > 1e-3)
    print(f"\nN = {N}, {opts or 'defaults'}, Re = {Re:g}, We = {We:g}: n = {n}, {wall:.0f} s")
    print(f"  CSF stiffness d a_sigma/dx: antisymmetric share |K - K^T|/|K + K^T| = {asym:.3f}")
    print(f"  unstable modes: {int(unstable.sum())} ({int(osc.sum())} oscillatory); largest real parts "
          f"(per R/U_ref), where the mode's displacement sits:")
    for q in np.argsort(-w.real)[:top]:
        v = V[:, q]
        amp = np.abs(v[:n]) ** 2 + np.abs(v[n:2 * n]) ** 2
        amp = amp / amp.sum()
        rows = [amp[(lam >= a) & (lam < b)].sum() for a, b in ((0, 0.5), (0.5, 0.75), (0.75, 0.95), (0.95, 2.0))]
        print(f"    {w[q].real:+8.3f} {w[q].imag:+8.3f}i   mean r {np.sum(amp * r):.3f}, share by lambda "
              f"[0,.5) {rows[0]:.2f} [.5,.75) {rows[1]:.2f} [.75,.95) {rows[2]:.2f} bulk {rows[3]:.2f}")
    if mode is not None:
        nu = case.mu / case.options["rho0"]
        # inviscid (Re=inf): no damping, Lamb's frequency
        g, om = validation.viscous_mode(mode, nu, case.sigma) if nu > 0 else (0.0, validation.lamb_frequency(mode, case.sigma))
        print(f"  mode {mode}: the exact linear root {-g:+.4f} {om:+.4f}i; the eigenvalues closest to its flow:")
        for lam_q, c2 in mode_eigenvalues(w, V, x, y, n, mode):
            print(f"    {lam_q.real:+8.4f} {lam_q.imag:+8.4f}i   cos^2 {c2:.3f}   real part - (-gamma) {lam_q.real + g:+.4f}")
    return w


def _value(v):
    if v in ("true", "false"):
        return v == "true"
    try:
        return float(v)
    except ValueError:
        return v.split(",") if "," in v else v


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--N", type=int, nargs="+", default=[10])
    p.add_argument("--symmetry", default="none", choices=("none", "half", "quarter"))
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="a run option, Re or We (Re=24.2, We=1, scheme=delta-plus, csf_corrections=none, c0=40)")
    p.add_argument("--top", type=int, default=4)
    p.add_argument("--mode", type=int, help="also the eigenvalues of capillary mode M (even M on a quarter)")
    p.add_argument("--relax", type=int, default=0, metavar="STEPS",
                   help="first relax the ring disc with damped velocities (csf_balance.relax), then linearise")
    args = p.parse_args(argv)
    opts = {"symmetry": args.symmetry}
    Re, We = RE, WE
    for kv in args.set:
        k, v = kv.split("=", 1)
        if k == "Re":
            Re = float(v)  # "inf" too: no viscosity
        elif k == "We":
            We = float(v)
        else:
            opts[k] = _value(v)
    if opts.get("csf_corrections") == "none":
        opts["csf_corrections"] = []
    for N in args.N:
        analyse(N, opts if args.symmetry != "none" else {k: v for k, v in opts.items() if k != "symmetry"}, Re, args.top,
                We, args.mode, args.relax)


if __name__ == "__main__":
    main()
