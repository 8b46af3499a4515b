"""The von Neumann analysis of rhodsph.linear_stability: its symbols are those of the solver's
own right-hand side (checked on a lattice patch with a small Fourier mode), the centred pair is
energy-neutral and the added terms dissipate, sound travels at c0 for long waves, and the RK4
limits of the three schemes."""
import math

import numpy as np
import pytest

from rhodsph import cases, integrate
from rhodsph import linear_stability as ls
from rhodsph.fields import Y_RHO, Y_U, Y_V, Y_X, Y_Y
from rhodsph.options import SCHEMES
from rhodsph.solver import Solver


def test_rk4_limits_on_the_axes():
    assert ls.rk4_limit([1j]) == pytest.approx(2.0 * math.sqrt(2.0), rel=1e-3)
    assert ls.rk4_limit([-1.0]) == pytest.approx(2.785, rel=1e-3)


# every scheme, and rhod with the Riemann betas (rhodsph.terms.riemann.BETAS) whose bulk the
# symbol describes: c0-band is the limiter away from the band, i.e. at the patch's interior
VARIANTS = [(s, "zhang-hu-adams") for s in SCHEMES] + [("rhod", "c0"), ("rhod", "c0-band")]


@pytest.mark.parametrize("scheme,beta", VARIANTS)
def test_long_waves_travel_at_c0_and_no_mode_grows(scheme, beta):
    K, lam = ls.eigenvalues(scheme, samples=16, beta=beta)
    assert lam.real.max() < 1e-12  # dissipative or neutral, never growing
    for k in (0.02, 0.05):
        ev = np.linalg.eigvals(ls.symbol((k, 0.0), scheme, beta=beta))
        speed = np.max(ev.imag) / k
        assert speed == pytest.approx(1.0, abs=5e-3)  # c0 = 1: SPH's kernel error is 0.2 % here


def test_the_centred_pair_is_energy_neutral_and_the_added_terms_damp_the_grid_scale():
    _, lam = ls.eigenvalues("plain", samples=16)
    assert np.abs(lam.real).max() < 1e-12
    for scheme in ("delta-plus", "rhod"):
        ev = np.linalg.eigvals(ls.symbol((math.pi, 0.0), scheme))
        assert ev.real.min() < -0.01


def test_the_linear_riemann_beta_damps_the_velocity_at_the_grid_scale():
    # beta = c0 dissipates a velocity jump to first order; the low-dissipation limiter does not
    # (its beta is itself the jump), so under it the shortest waves keep a neutral velocity mode
    # (a shear of the lattice that no term of rhod damps but viscosity). With beta = c0 every
    # mode of the shortest waves decays at a rate of order c0/dx, and a long wave is hardly
    # touched (MUSCL is exact on a linear field)
    for k in ((math.pi, 0.0), (math.pi, math.pi)):
        zha = np.linalg.eigvals(ls.symbol(k, "rhod"))
        lin = np.linalg.eigvals(ls.symbol(k, "rhod", beta="c0"))
        assert abs(zha.real.max()) < 1e-12
        assert lin.real.max() < -0.4
    long_ = np.linalg.eigvals(ls.symbol((0.05, 0.0), "rhod", beta="c0"))
    assert long_.real.min() > -1e-3
    with pytest.raises(ValueError, match="beta"):
        ls.symbol((1.0, 0.0), "rhod", beta="roe")


def test_limits():
    lim = {s: ls.c0_dt_over_h_limit(s, samples=24) for s in SCHEMES}
    assert ls.c0_dt_over_h_limit("rhod", samples=24, beta="c0") == pytest.approx(1.13, abs=0.02)
    assert lim["rhod"] == pytest.approx(1.12, abs=0.02)
    assert lim["plain"] == pytest.approx(2.49, abs=0.03)
    assert lim["delta-plus"] == pytest.approx(2.57, abs=0.03)


@pytest.mark.parametrize("kernel_ratio", [3.0, 4.0])
def test_time_step_gives_every_scheme_the_same_share_of_its_own_limit(kernel_ratio):
    # a drop at rest without surface tension or viscosity: only the acoustic rule is left, and at
    # any CFL every scheme's c0 dt/h is the same share (CFL x STABILITY_MARGIN) of its own limit
    shares = []
    for scheme in SCHEMES:
        s = Solver(cases.static_drop(N=10, We=math.inf, Re=math.inf, scheme=scheme, cfl=1.5,
                                     kernel_ratio=kernel_ratio))
        c0_dt_h = s.c0 * s.dt() / s.h
        shares.append(c0_dt_h / ls.c0_dt_over_h_limit(scheme, kernel_ratio=kernel_ratio))
    assert shares == pytest.approx([1.5 * integrate.STABILITY_MARGIN] * len(SCHEMES), rel=1e-12)


def test_capillary_step_keeps_the_same_margin_to_the_measured_capillary_limit():
    # at a large sigma the capillary rule binds, at STABILITY_MARGIN of the measured limit
    s = Solver(cases.static_drop(N=20, We=0.01, Re=math.inf))
    kappa = s.dt() / math.sqrt(s.rho0 * s.h ** 3 / (2.0 * math.pi * s.sigma))
    assert kappa == pytest.approx(integrate.STABILITY_MARGIN * integrate.CAPILLARY_LIMIT, rel=1e-12)


def _patch(n=32, dx=0.1):
    g = (np.arange(n) + 0.5) * dx
    X, Y = np.meshgrid(g, g)
    return X.ravel(), Y.ravel(), dx


@pytest.mark.parametrize("scheme,beta", VARIANTS)
@pytest.mark.parametrize("field", ["rho", "u"])
def test_symbol_is_the_solvers_linearised_rhs(scheme, beta, field):
    """A mode of amplitude 1e-7 on a lattice patch: the solver's dY/dt at interior particles
    (farther than 1.5 R_W from the edge) equals the real part of M(k) applied to the mode."""
    x, y, dx = _patch()
    case = cases.from_particles(x, y, 0 * x, 0 * y, dx, scheme=scheme, limiter="none", c0=20.0,
                                riemann_beta=beta)
    s = Solver(case)
    k = np.array([0.9, 0.4]) / dx  # a short wave: all terms of the symbol matter
    X, Y = s.Y[Y_X], s.Y[Y_Y]
    wave = np.exp(1j * (k[0] * X + k[1] * Y))
    eps = 1e-7
    if field == "rho":
        s.Y[Y_RHO] = 1.0 + eps * wave.real
        col = 0
    else:
        s.Y[Y_U] = eps * wave.real
        col = 1
    s._neighbours(s.Y)
    s._umax = s.u_max()
    K, _ = s.rhs(s.Y, 0)
    M = ls.symbol(k * dx, scheme, c0=20.0, beta=beta) / dx  # the symbol is for dx = 1: rates scale with 1/dx
    rw = 4.0 * dx
    lo, hi = 1.5 * rw, x.max() - 1.5 * rw
    inner = (X > lo) & (X < hi) & (Y > lo) & (Y < hi)
    scale = np.abs(M[:, col]).max() * eps
    for row, name in ((0, Y_RHO), (1, Y_U), (2, Y_V)):
        expected = (M[row, col] * eps * wave).real[inner]
        assert np.max(np.abs(K[name][inner] - expected)) < 1e-4 * scale, (scheme, field, row)
