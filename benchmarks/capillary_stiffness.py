"""Capillary stiffness of the discrete surface force, mode by mode (#12, #13 item 2): what the CSF
force and the pressure's surface term each contribute to the restoring force of a capillary wave.

A drop of radius R = 1 at rest at its Laplace pressure (rhodsph.cases.static_drop, whole domain, the
ring lattice; rhodsph.validation.capillary_stiffness) is displaced by the incompressible potential-flow field of azimuthal mode m,
xi = grad(r^m cos m theta)/(m R^(m-1)), times a small eps, the densities held. The generalised
force of each term along xi, Q(eps) = sum_i m_i a_i(eps).xi_i, gives its stiffness
K_m = -dQ/d eps (central differences): for the continuum, the surface energy sigma L with
L = 2 pi R + pi eps^2 (m^2 - 1)/(2 R) gives K_m = sigma pi (m^2 - 1)/R, all of it from the surface
force, none from a uniform pressure (xi keeps the area). The table prints both terms' K_m over
that value:

- ``csf``: the surface-tension acceleration (rhodsph.fields.PASS_C acc_sigma), Eq. 4 with the run's
  corrections;
- ``pressure``: the scheme's pressure acceleration (PASS_B acc; at rest and at p = sigma/R its
  change is the pair form's surface term -2 p V S, which Eq. 4's delta_F = 2 |S| balances);
- ``total``: their sum, which sets the frequency of the mode (omega_m^2 ~ K_m / modal mass).

The quadratic form xi.K.xi sees the symmetric part of the stiffness only; the circulatory part
(benchmarks/csf_flutter.py) does not show here.

    python benchmarks/capillary_stiffness.py --N 20 40
    python benchmarks/capillary_stiffness.py --N 20 --with spread-force
    python benchmarks/capillary_stiffness.py --N 20 --p-scale 1.12   # the uniform pressure 1.12 sigma/R

Prints figures; asserts nothing. Cost: two right-hand sides per mode (seconds at N = 40).
"""
from __future__ import annotations

import argparse
import math

from rhodsph import cases, eos
from rhodsph.fields import Y_RHO
from rhodsph.options import DEFAULT_CSF
from rhodsph.solver import Solver
from rhodsph.terms.surface_tension import OPT_IN
from rhodsph.validation import capillary_stiffness

WE, RE = 2.0 - math.sqrt(2.0), 242.0  # the coalescence scene's
MODES = (2, 3, 4, 6, 8, 12, 16, 24, 32)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--N", type=int, nargs="+", default=[20])
    p.add_argument("--modes", type=int, nargs="+", default=list(MODES))
    p.add_argument("--with", dest="with_", nargs="+", default=[], choices=OPT_IN,
                   help="opt-in corrections added to the default set")
    p.add_argument("--p-scale", type=float, default=1.0, help="the drop's uniform pressure, in sigma/R")
    args = p.parse_args(argv)
    corr = list(DEFAULT_CSF) + args.with_
    print(f"drop at rest, We = 2 - sqrt 2, whole domain, uniform p = {args.p_scale:g} sigma/R, corrections: "
          f"default{' + ' + ' '.join(args.with_) if args.with_ else ''}; K_m / (sigma pi (m^2 - 1)/R)")
    for N in args.N:
        s = Solver(cases.static_drop(N=N, We=WE, Re=RE, csf_corrections=corr, symmetry="none"))
        s.Y[Y_RHO] = eos.density(args.p_scale * s.sigma, s.rho0, s.c0)
        print(f"N = {N} (n = {s.n}):  {'m':>4} {'csf':>8} {'pressure':>9} {'total':>8}")
        for m in args.modes:
            kc, kp = capillary_stiffness(s, m)
            print(f"{'':>16}{m:>4} {kc:>+8.3f} {kp:>+9.3f} {kc + kp:>+8.3f}", flush=True)


if __name__ == "__main__":
    main()
