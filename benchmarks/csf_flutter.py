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

--viscous-split (with --mode) balances the mode's damping by the cycle-mean powers of the
operator's pieces on its eigenvector: the viscous dissipation, the Riemann term and the
circulatory (antisymmetric-stiffness) work of the CSF force and of the pressure (viscous_split).
At N = 20-40, Re = 100, the viscous operator dissipates the discrete mode at 0.90-0.97 of the exact
root's rate (0.94-0.97 at N = 40), and the missing damping is the CSF's circulatory work
(docs/physics.md §9). Cost: 7 n more right-hand sides and a second eigenproblem, ~15 s at
N = 20 quarter, ~7 min at N = 40 quarter (one thread):

    python benchmarks/csf_flutter.py --N 20 30 40 --symmetry quarter --set We=1 --set Re=100 \
        --mode 2 --set limiter=none --viscous-split [--set scheme=delta-plus]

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


def jacobians(solver, rows=tuple(EPS)):
    """(J, J_sigma): d(dY/dt)/dY of the solver's state (rows and columns ordered x, y, u, v, rho,
    each over the modelled particles) and the CSF acceleration's part of it (2n rows: a_x, a_y).
    Only the columns of the state rows ``rows`` are computed (the others are left zero)."""
    n = solver.n
    Y0 = solver.Y.copy()
    J = np.zeros((5 * n, 5 * n))
    Js = np.zeros((2 * n, 5 * n))

    def evaluate(Y):
        K, _ = solver.rhs(Y, 0)
        return K.ravel().copy(), solver.C[:n, [C_ACC_SIGMA_X, C_ACC_SIGMA_Y]].T.ravel().copy()

    for row in rows:
        e = EPS[row]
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


ROWS = 3  # the ring disc's outer rows told apart by viscous_split (the rest is the bulk)


def viscous_split(N, opts, Re, We, mode):
    """Where the resolved mode's viscous damping goes missing. The linear operator is split as
    J = J_0 + J_nu (J_0 at Re = inf; J_nu = J(Re) - J_0, which has only velocity columns: at rest
    the viscous force's derivative in positions and densities is zero), and the damping of the
    mode's eigenvector (position part x, velocity part u, masses M) is read as a balance of cycle-
    mean powers, each over 2 u^H M u (twice the mode's energy, kinetic and potential equal on
    average), so that growth = -visc + riemann + csf_asym + p_asym + remainder:
      visc      -Re(u^H M J_nu u): the discrete viscous dissipation of the mode;
      riemann   Re(u^H M J_0[a, u] u): J_0's velocity columns (rhod's Riemann term; <0 damps);
      csf_asym  Re(u^H M K_a x), K_a the antisymmetric part of the CSF's position stiffness
                d a_sigma/dx: a conservative force's stiffness is symmetric (equal masses) and its
                cycle-mean power is O(gamma) of the exchange; a circulatory one pumps at O(omega);
      p_asym    the same for the rest of J_0's position stiffness (pressure);
    the remainder (density columns, the symmetric parts, the departure from equal kinetic and
    potential energy) is what closes the balance (at Re = inf without visc, which is then the
    dissipation the mode would see at Re).
    Read on the eigenvectors of J_0 + J_nu (the viscous mode, "nu") and of J_0 ("0"), and the
    viscous quotient also on the exact potential flow (cases.mode_flow, "pot": the operator alone,
    the discrete shape aside), to compare with the exact linear root gamma (validation.viscous_mode)
    and Lamb's gamma_n = 2n(n-1) nu/R^2 (the potential flow's dissipation). A circulatory
    stiffness works on a mode only through the phase differences of its displacement (u ~ lambda
    x: Re(u^H K_a x) = 2 omega x_r^T K_a x_i once the global phase is removed); "lag" is the share
    ||x_i||^2 / ||x||^2 of the displacement out of phase, 0 for a standing wave. Each power is
    also split by the ring disc's rings counted from the surface (the outer ROWS and the bulk; for
    the circulatory part the split only says where its pairs' exchange is booked). Returns a dict
    of those numbers (powers as (total, per ring))."""
    case0 = cases.static_drop(N=N, We=We, Re=math.inf, **opts)
    case1 = cases.static_drop(N=N, We=We, Re=Re, **opts)
    s0, s1 = Solver(case0), Solver(case1)
    if not np.array_equal(s0.Y, s1.Y):
        raise RuntimeError("the inviscid and viscous drops differ in their particles")
    n = s0.n
    t0 = time.perf_counter()
    J0, Js = jacobians(s0)
    pos, vel = slice(0, 2 * n), slice(2 * n, 4 * n)
    J1v, _ = jacobians(s1, rows=(Y_U, Y_V))
    Jnu = np.zeros_like(J0)
    Jnu[:, vel] = J1v[:, vel] - J0[:, vel]
    x, y = s0.Y[Y_X], s0.Y[Y_Y]
    m = np.concatenate([s0.m[:n], s0.m[:n]])
    # each particle's ring counted from the surface (0: the outer ring, Delta x/2 inside R = 1)
    ring = np.minimum(np.rint((1.0 - 0.5 * case0.dx - np.hypot(x, y)) / case0.dx), ROWS).astype(int)
    Ks = Js[:, pos]
    Kp = J0[vel, pos] - Ks
    Ka_s, Ka_p = 0.5 * (Ks - Ks.T), 0.5 * (Kp - Kp.T)

    def by_ring(d):
        return [float(s) for s in np.bincount(ring, weights=d[:n] + d[n:], minlength=ROWS + 1)]

    def powers(u, xv=None):
        e = 2.0 * np.sum(m * np.abs(u) ** 2)
        cu = np.conj(u) * m
        out = {"visc": -(cu * (Jnu[vel, vel] @ u)).real / e}
        if xv is not None:
            out["riemann"] = (cu * (J0[vel, vel] @ u)).real / e
            out["csf_asym"] = (cu * (Ka_s @ xv)).real / e
            out["p_asym"] = (cu * (Ka_p @ xv)).real / e
        return {k: (float(d.sum()), by_ring(d)) for k, d in out.items()}

    res = {"N": N, "n": n, "opts": opts, "Re": Re, "We": We, "mode": mode}
    for key, J in (("0", J0), ("nu", J0 + Jnu)):
        w, V = np.linalg.eig(J)
        lam, c2 = mode_eigenvalues(w, V, x, y, n, mode, count=1)[0]
        vec = V[:, int(np.argmin(np.abs(w - lam)))]
        xv = vec[pos] * np.exp(-0.5j * np.angle(np.sum(vec[pos] ** 2)))  # the global phase removed
        res[key] = {"growth": float(lam.real), "omega": float(lam.imag), "cos2": float(c2),
                    "lag": float(np.sum(xv.imag ** 2) / np.sum(np.abs(xv) ** 2)),
                    **powers(vec[vel], vec[pos])}
    res["pot"] = powers(np.concatenate(cases.mode_flow(x, y, mode)).astype(complex))
    nu = case1.mu / case1.options["rho0"]
    res["gamma"], res["omega"] = validation.viscous_mode(mode, nu, case1.sigma)
    res["gamma_n"] = 2.0 * mode * (mode - 1) * nu
    res["wall"] = time.perf_counter() - t0
    return res


def report_viscous_split(res):
    g, gn = res["gamma"], res["gamma_n"]
    print(f"\nN = {res['N']}, {res['opts'] or 'defaults'}, Re = {res['Re']:g}, We = {res['We']:g}, "
          f"mode {res['mode']}: n = {res['n']}, {res['wall']:.0f} s")
    print(f"  exact root gamma {g:.5f} ({g / gn:.3f} gamma_n), omega {res['omega']:.4f}; Lamb gamma_n {gn:.5f}")
    print(f"  the viscous operator on the potential flow: {res['pot']['visc'][0] / g:.3f} gamma, by ring "
          + " ".join(f"{p / g:.3f}" for p in res["pot"]["visc"][1]) + "  (rings: outer, second, third, bulk)")
    for key, what in (("nu", "J_0 + J_nu"), ("0", "J_0 (Re = inf)")):
        r = res[key]
        close = (-r["visc"][0] if key == "nu" else 0.0) + r["riemann"][0] + r["csf_asym"][0] + r["p_asym"][0]
        print(f"  mode of {what}: growth {r['growth']:+.5f} = {-r['growth'] / g:.3f} gamma of damping, "
              f"omega {r['omega']:.4f}, cos^2 {r['cos2']:.3f}, lag {r['lag']:.4f}; in gamma: visc {r['visc'][0] / g:.3f}"
              f"{'' if key == 'nu' else ' (not in this balance)'}, "
              f"riemann {r['riemann'][0] / g:+.3f}, csf_asym {r['csf_asym'][0] / g:+.3f}, "
              f"p_asym {r['p_asym'][0] / g:+.3f}, remainder {(r['growth'] - close) / g:+.3f}")
        for k in ("visc", "csf_asym"):
            print(f"      {k} by ring " + " ".join(f"{p / g:+.3f}" for p in r[k][1]))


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
    p.add_argument("--viscous-split", action="store_true",
                   help="with --mode: balance the mode's damping by the powers of the operator's pieces (viscous_split)")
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
    if args.viscous_split and args.mode is None:
        p.error("--viscous-split needs --mode")
    if args.symmetry == "none":
        opts.pop("symmetry")
    for N in args.N:
        if args.viscous_split:
            report_viscous_split(viscous_split(N, opts, Re, We, args.mode))
        else:
            analyse(N, opts, Re, args.top, We, args.mode, args.relax)


if __name__ == "__main__":
    main()
