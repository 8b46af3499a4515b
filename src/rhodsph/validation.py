"""Analytic references of the validation study and their error measures [physics.md §9].

Three scenes with a known answer, each built from :mod:`rhodsph.cases`, run with
:func:`rhodsph.simulate` and measured here (pure functions of arrays or run datasets):

- ``elliptical-drop``: an inviscid disc without surface tension in the strain flow u = A x,
  v = -A y stretches into an ellipse whose semi-axes a(t), b(t) obey Monaghan's ODE
  [Monaghan 1994, J. Comput. Phys. 110:399; Colagrossi & Landrini 2003]:
  dA/dt = A^2 (b^2 - a^2)/(a^2 + b^2), da/dt = A a, db/dt = -A b
  (ab = R^2 and the kinetic energy pi rho0 ab A^2 (a^2 + b^2)/8 are conserved). The pressure is
  p = P(t) (1 - x^2/a^2 - y^2/b^2) with P = rho0 a^2 (dA/dt + A^2)/2; at t = 0, P = rho0 A0^2 R^2/2.
  Error: the semi-axis a at t_end, from the second moments (a = 2 sqrt(<x'^2>) for a uniform
  ellipse) and from the extreme coordinate (max - min)/2 + dx/2 (the outer particles sit dx/2
  inside the surface).
- ``capillary-oscillation``: the mode-2 oscillation of small amplitude; 2D Lamb frequency
  omega_n^2 = n (n^2 - 1) sigma/(rho0 R^3) and the decay rate of the exact linear viscous mode
  (viscous_mode: the root of the free-surface stress conditions with the vortical boundary layer;
  at the values below 0.954 of the weak-damping limit gamma_n = 2 n (n - 1) nu/R^2, its frequency
  0.08 % below Lamb's). Error: of omega and gamma fitted to the deformation
  D(t) = (I_xx - I_yy)/(I_xx + I_yy) of the snapshots.
- ``static-drop``: a drop at rest holds the Laplace pressure sigma/R (2D). Error: of the mean
  pressure of the interior particles (r < STATIC_INTERIOR R), averaged over the last
  STATIC_AVERAGE_FRACTION of the snapshots.

``validation_dataset(runs)`` turns the runs of one reference (any schemes and N) into the
dataset of errors against wall time and particle-steps, dims (scheme, N).
"""
from __future__ import annotations

import json
import math
from numbers import Integral

import numpy as np

from . import cases, io
from . import options as _options
from .eos import density
from .errors import InputError
from .fields import B_ACC_X, B_ACC_Y, C_ACC_SIGMA_X, C_ACC_SIGMA_Y, Y_X, Y_Y

REFERENCES = ("elliptical-drop", "capillary-oscillation", "static-drop")

# --- elliptical drop ------------------------------------------------------------------------
ELLIPSE_A0 = 1.0      # initial strain rate (U_ref/R): the peak speed A0 R is U_ref, Mach 1/c0
ELLIPSE_T_END = 1.0   # R/U_ref: a grows to 2.28 R (aspect ratio 5.2, b = 0.44 R: still four
                      # particles across the minor semi-axis at N = 10)
ELLIPSE_SNAPSHOTS = 10
# --- capillary oscillation ------------------------------------------------------------------
CAP_AMPLITUDE = 0.1   # linear amplitude a/R: the nonlinear frequency shift is O(a^2) ~ 1 %
CAP_WE = 1.0          # sigma = 1: omega_2 = sqrt(6), period 2.57 R/U_ref
CAP_RE = 100.0        # nu = 0.01: gamma = 0.038 (exact linear; 0.04 weak-damping), ~25 % amplitude loss over the run
CAP_MODE = 2
CAP_PERIODS = 3.0     # run length in periods of the Lamb frequency
CAP_SNAPSHOTS_PER_PERIOD = 20  # samples of D(t) per period for the fit
# --- static drop ----------------------------------------------------------------------------
STATIC_WE = 1.0       # sigma = 1: the Laplace pressure is 1 rho0 U_ref^2
STATIC_RE = 100.0     # damps the acoustic transient and the spurious currents
STATIC_T_END = 2.0    # R/U_ref: ~15 periods of the breathing (acoustic) mode at c0 = 20
STATIC_SNAPSHOTS = 20
STATIC_INTERIOR = 0.5          # interior particles: r < 0.5 R, outside the surface band
STATIC_AVERAGE_FRACTION = 0.5  # average over the last half of the snapshots (acoustic ringing)


def _check_reference(reference):
    if reference not in REFERENCES:
        raise InputError(f"reference must be one of {', '.join(REFERENCES)}, got {reference!r}")
    return reference


# ---------------------------------------------------------------------------------------------
# reference solutions
# ---------------------------------------------------------------------------------------------
def ellipse_rhs(t, s):
    """Right-hand side of Monaghan's ODE for s = (A, a, b)."""
    A, a, b = s
    return np.array([A * A * (b * b - a * a) / (a * a + b * b), A * a, -A * b])


def elliptical_drop_axes(t, A0=ELLIPSE_A0, R=1.0):
    """(A, a, b) of the inviscid elliptical drop at the times ``t`` (array), from a disc of radius R
    with strain rate A0 at t = 0 (scipy's DOP853, rtol 1e-11)."""
    from scipy.integrate import solve_ivp

    t = np.atleast_1d(np.asarray(t, float))
    if t.size == 0 or not np.all(np.isfinite(t)) or np.any(t < 0):
        raise InputError("t must be finite times >= 0")
    out = np.empty((3, t.size))
    out[:, t == 0.0] = np.array([[A0], [R], [R]])  # the initial state (an empty interval for the ODE solver)
    later = t > 0.0
    if np.any(later):
        tl = t[later]
        order = np.argsort(tl)
        sol = solve_ivp(ellipse_rhs, (0.0, float(tl.max())), [A0, R, R], method="DOP853", t_eval=tl[order],
                        rtol=1e-11, atol=1e-13)
        if not sol.success:
            raise RuntimeError(f"elliptical-drop ODE failed: {sol.message}")
        res = np.empty((3, tl.size))
        res[:, order] = sol.y
        out[:, later] = res
    return out


def lamb_frequency(n, sigma, rho0=1.0, R=1.0):
    """2D Lamb frequency omega_n = sqrt(n (n^2 - 1) sigma/(rho0 R^3))."""
    return math.sqrt(n * (n * n - 1) * sigma / (rho0 * R ** 3))


def viscous_damping(n, nu, R=1.0):
    """Linear viscous decay rate of the amplitude of mode n in 2D, gamma_n = 2 n (n - 1) nu/R^2:
    the weak-damping limit (Lamb's dissipation method). The exact linear rate is lower by a
    boundary-layer term ~ (gamma/omega)^(1/2): viscous_mode."""
    return 2.0 * n * (n - 1) * nu / (R * R)


def _vortical_part(s, n, nu):
    """(q, B, I_n, I_n') of viscous_mode_profiles' flow: q^2 = s/nu, and B from the zero tangential
    stress at r = 1, U_theta' - U_theta - n U_r = 0, which is linear in (A, B) = (1, B)."""
    from scipy.special import iv

    q = np.sqrt(complex(s) / nu)
    i_n, i_np = iv(n, q), 0.5 * (iv(n - 1, q) + iv(n + 1, q))
    i_npp = 0.25 * (iv(n - 2, q) + 2.0 * i_n + iv(n + 2, q))
    t_a = -n * (n - 1) + n - n * n
    t_b = -q * q * i_npp + q * i_np - n * n * i_n
    return q, -t_a / t_b, i_n, i_np


def viscous_mode_profiles(r, s, n, nu):
    """Radial profiles (U_r, U_theta) of the linear mode-n flow of a viscous 2D drop (R = rho0 = 1)
    with time factor e^(s t): u_r = U_r(r) cos(n theta) e^(st), u_theta = U_theta(r) sin(n theta) e^(st),
    the potential part phi = r^n cos(n theta) (A = 1) and the vortical part psi = B I_n(q r) sin(n theta),
    q^2 = s/nu (so nu lap psi = s psi: the vorticity diffuses; the pressure is -rho0 s phi), with B
    from the zero tangential stress at r = 1. Complex arrays of r's shape."""
    from scipy.special import iv

    q, b, _, _ = _vortical_part(s, n, nu)
    r = np.asarray(r, dtype=float)
    qr = q * r
    return (n * r ** (n - 1) + b * n * iv(n, qr) / r,
            -n * r ** (n - 1) - b * q * 0.5 * (iv(n - 1, qr) + iv(n + 1, qr)))


def _viscous_mode_residual(s, n, nu):
    """Normal-stress balance at r = 1 of viscous_mode_profiles' flow (zero at a mode):
    -p' + 2 nu dU_r/dr = -sigma (n^2 - 1) eta with eta = U_r(1)/s, in units sigma = R = rho0 = 1."""
    q, b, i_n, i_np = _vortical_part(s, n, nu)
    ur = n + b * n * i_n
    durdr = n * (n - 1) + b * n * (q * i_np - i_n)
    return s + 2.0 * nu * durdr + (n * n - 1) * ur / s


def viscous_mode(n, nu, sigma, rho0=1.0, R=1.0):
    """(gamma, omega) of the exact linear mode n of a viscous 2D drop with a free surface (no outer
    fluid): the root s = -gamma + i omega of the normal-stress condition of viscous_mode_profiles'
    flow, continued from the inviscid (gamma_n weak-damping, omega_n Lamb) guess. Scales: s in
    sqrt(sigma/(rho0 R^3)), nu by the Ohnesorge number nu sqrt(rho0/(sigma R)). At mode 2: gamma =
    0.954 gamma_n and omega = 0.9992 omega_n at Re = 100, We = 1 (physics.md §9)."""
    from scipy.optimize import fsolve

    scale = math.sqrt(sigma / (rho0 * R ** 3))
    oh = nu * math.sqrt(rho0 / (sigma * R))
    g0, w0 = viscous_damping(n, oh), lamb_frequency(n, 1.0)

    def f(z):
        res = _viscous_mode_residual(complex(z[0], z[1]), n, oh)
        return [res.real, res.imag]

    z, _, ok, msg = fsolve(f, [-g0, math.sqrt(max(w0 * w0 - g0 * g0, 1e-6 * w0 * w0))], xtol=1e-13, full_output=True)
    if ok != 1 or not z[1] > 0:
        raise InputError(f"no oscillatory viscous mode {n} found at Ohnesorge number {oh:g} ({msg})")
    return -float(z[0]) * scale, float(z[1]) * scale


# ---------------------------------------------------------------------------------------------
# the scenes
# ---------------------------------------------------------------------------------------------
def _check_N(N):
    if isinstance(N, bool) or not isinstance(N, Integral) or N < 5:
        raise InputError(f"N (= R/dx) must be an integer >= 5, got {N!r}")
    return int(N)


def elliptical_drop(N, A0=ELLIPSE_A0, **opts):
    """A disc of radius 1, no surface tension, inviscid, u = A0 x, v = -A0 y, at the exact
    pressure rho0 A0^2 (1 - r^2)/2 (density from the EOS, masses so that m/rho is the volume)."""
    N = _check_N(N)
    if isinstance(A0, bool) or not isinstance(A0, (int, float)) or not (A0 > 0 and math.isfinite(A0)):
        raise InputError(f"A0 (the initial strain rate) must be a positive finite number, got {A0!r}")
    o = _options.validate(opts)
    x, y, dx = cases.ring_disc(N)
    vol = math.pi / x.size
    case = cases.from_particles(x, y, A0 * x, -A0 * y, dx, volume=vol, **o)
    if o["initial_pressure"] == "laplace":  # the exact pressure (no acoustic transient)
        p = 0.5 * o["rho0"] * A0 * A0 * (1.0 - (x * x + y * y))
        rho = density(p, o["rho0"], o["c0"])
        case.m = case.m * rho / case.rho
        case.rho = rho
    case.name = "elliptical-drop"
    case.N = N
    case.attrs = {"A0": float(A0), "validation_reference": "elliptical-drop"}
    return case


def build(reference, N, scheme="rhod", **opts):
    """The scene of ``reference`` at resolution N and ``scheme`` (run options as in rhodsph.cases)."""
    _check_reference(reference)
    opts = dict(opts, scheme=scheme)
    if reference == "elliptical-drop":
        return elliptical_drop(N, **opts)
    if reference == "capillary-oscillation":
        case = cases.oscillating_drop(N=N, a=CAP_AMPLITUDE, Re=CAP_RE, We=CAP_WE, mode=CAP_MODE, **opts)
    else:
        case = cases.static_drop(N=N, We=STATIC_WE, Re=STATIC_RE, **opts)
    case.attrs = dict(case.attrs, validation_reference=reference)
    return case


def run_length(reference):
    """(t_end, snapshots) of the reference's runs."""
    _check_reference(reference)
    if reference == "elliptical-drop":
        return ELLIPSE_T_END, ELLIPSE_SNAPSHOTS
    if reference == "capillary-oscillation":
        period = 2 * math.pi / lamb_frequency(CAP_MODE, cases.sigma_from_we(CAP_WE))
        return CAP_PERIODS * period, int(round(CAP_PERIODS * CAP_SNAPSHOTS_PER_PERIOD))
    return STATIC_T_END, STATIC_SNAPSHOTS


# ---------------------------------------------------------------------------------------------
# error measures (numpy, vectorised over particles)
# ---------------------------------------------------------------------------------------------
def _finite(*arrays):
    ok = np.ones(np.shape(arrays[0]), bool)
    for a in arrays:
        ok &= np.isfinite(a)
    return [np.asarray(a, float)[ok] for a in arrays]


def moment_semi_axes(x, y, w):
    """(a, b): semi-axes of the uniform ellipse with the same second moments as the weighted
    points, a = 2 sqrt(lambda_max), b = 2 sqrt(lambda_min) of the centred moment tensor."""
    x, y, w = _finite(x, y, w)
    W = w.sum()
    xc, yc = (w * x).sum() / W, (w * y).sum() / W
    dx, dy = x - xc, y - yc
    ixx, iyy, ixy = (w * dx * dx).sum() / W, (w * dy * dy).sum() / W, (w * dx * dy).sum() / W
    lam = np.linalg.eigvalsh(np.array([[ixx, ixy], [ixy, iyy]]))
    return 2.0 * math.sqrt(max(lam[1], 0.0)), 2.0 * math.sqrt(max(lam[0], 0.0))


def extent_semi_axes(x, y, dx):
    """(a, b) from the extreme coordinates along x and y, plus dx/2 (the outer particles sit
    dx/2 inside the free surface)."""
    x, y = _finite(x, y)
    return 0.5 * (x.max() - x.min()) + 0.5 * dx, 0.5 * (y.max() - y.min()) + 0.5 * dx


def mode_amplitude(x, y, w, n):
    """The mode-n deformation <Re(c z^n)> / <|z|^n> of the weighted points, z about their
    centroid and c = cases.mode_phase(n), the mode's orientation: (n + 2) eps/(2R) for the shape
    r = R + eps Re(c exp(i n theta)). Mode 2 is D = (I_xx - I_yy)/(I_xx + I_yy)."""
    x, y, w = _finite(x, y, w)
    W = w.sum()
    z = (x - (w * x).sum() / W) + 1j * (y - (w * y).sum() / W)
    zn = z ** n
    return float((w * (cases.mode_phase(n) * zn).real).sum() / (w * np.abs(zn)).sum())


def deformation(x, y, w):
    """D = (I_xx - I_yy)/(I_xx + I_yy) about the centroid: 2 eps/R for r = R + eps cos 2 theta."""
    return mode_amplitude(x, y, w, 2)


def fit_damped_oscillation(t, d, omega_guess, gamma_guess):
    """(omega, gamma) of d(t) = C exp(-gamma t) sin(omega t + phi) + c0 by least squares
    (scipy's curve_fit from the guesses); NaN if it does not converge."""
    from scipy.optimize import curve_fit

    t, d = _finite(t, d)
    if t.size < 6:
        return math.nan, math.nan

    def model(tt, C, g, w, phi, c):
        return C * np.exp(-g * tt) * np.sin(w * tt + phi) + c

    C0 = float(np.max(np.abs(d - d.mean()))) or 1e-3
    try:
        p, _ = curve_fit(model, t, d, p0=[C0, gamma_guess, omega_guess, 0.0, 0.0], maxfev=20000)
    except (RuntimeError, ValueError):
        return math.nan, math.nan
    return abs(float(p[2])), float(p[1])


def _snap(run, name, k):
    return np.asarray(run[name].values[k], float)


def row_forces(solver, rows):
    """Where a drop at rest's surface force is balanced: the radial (inward > 0) surface force and
    pressure force of a Solver whose right-hand side has just been evaluated, summed over each
    row of particles of a drop of radius 1 centred at 0 (row k: depth k dx ... (k + 1) dx, the
    rows from ``rows`` on summed as one) and over the whole drop (mirror images included), per
    2 pi sigma; and p_moment = (1/2 pi) sum F_r / r over sigma, the centre pressure a continuum
    pressure balancing that body force would have. At rest the pass-b acceleration is the
    pressure's alone. Eq. 4's delta_F = 2 |S| is the uniform pressure's lattice term -2 p V S, so
    at p = sigma/R the two cancel row by row (docs/physics.md §9)."""
    n, k = solver.n, solver.multiplicity
    x, y, m = solver.Y[Y_X, :n], solver.Y[Y_Y, :n], solver.m[:n]
    r = np.hypot(x, y)

    def inward(ax, ay):
        return -m * (ax * x + ay * y) / r

    f_st = inward(solver.C[:n, C_ACC_SIGMA_X], solver.C[:n, C_ACC_SIGMA_Y])
    f_p = inward(solver.B[:n, B_ACC_X], solver.B[:n, B_ACC_Y])
    row = np.minimum(np.floor((1.0 - r) / solver.dx).astype(int), rows)
    norm = 2.0 * math.pi * solver.sigma / k
    p_moment = k * float(np.sum(f_st / r)) / (2.0 * math.pi * solver.sigma)
    return np.bincount(row, f_st, rows + 1) / norm, np.bincount(row, f_p, rows + 1) / norm, p_moment


CAPILLARY_EPS = 1e-5  # capillary_stiffness's displacement amplitude in R: linear, far above round-off


def capillary_mode_field(x, y, m):
    """The incompressible potential-flow displacement of azimuthal mode m at (x, y) on a drop of
    radius 1 centred at 0: xi = grad(r^m cos m theta)/(m R^(m-1)), radial part r^(m-1) cos m theta."""
    r, th = np.hypot(x, y), np.arctan2(y, x)
    xr, xt = r ** (m - 1) * np.cos(m * th), -(r ** (m - 1)) * np.sin(m * th)
    return xr * np.cos(th) - xt * np.sin(th), xr * np.sin(th) + xt * np.cos(th)


def capillary_stiffness(solver, m):
    """(K_csf, K_pressure): the stiffness of mode m of a drop of radius 1 at rest (a Solver of the
    whole drop, centred at 0), of the surface force and of the scheme's pressure force, over the
    continuum's sigma pi (m^2 - 1)/R. Each is K_m = -dQ/d eps, Q = sum_i m_i a_i.xi_i along the
    mode's displacement eps xi (capillary_mode_field; the densities held, central differences):
    the continuum's surface energy sigma L, L = 2 pi R + pi eps^2 (m^2 - 1)/(2R), puts all of it
    in the surface force and none in a uniform pressure (xi keeps the area). Solver.rhs reads the
    displaced states it is given, so the solver's own state is not touched."""
    n = solver.n
    Y0 = solver.Y.copy()
    xi_x, xi_y = capillary_mode_field(Y0[Y_X, :n], Y0[Y_Y, :n], m)
    mass = solver.m[:n]
    q = []
    for sign in (1.0, -1.0):
        Y = Y0.copy()
        Y[Y_X, :n] += sign * CAPILLARY_EPS * xi_x
        Y[Y_Y, :n] += sign * CAPILLARY_EPS * xi_y
        solver.rhs(Y, 0)
        q.append((float(np.sum(mass * (solver.C[:n, C_ACC_SIGMA_X] * xi_x + solver.C[:n, C_ACC_SIGMA_Y] * xi_y))),
                  float(np.sum(mass * (solver.B[:n, B_ACC_X] * xi_x + solver.B[:n, B_ACC_Y] * xi_y)))))
    k0 = solver.sigma * math.pi * (m * m - 1)
    return tuple(-(q[0][k] - q[1][k]) / (2.0 * CAPILLARY_EPS) / k0 for k in range(2))


def measure(run):
    """The error measures of one validation run dataset: {name: value}, relative errors (1)."""
    ref = _reference_of(run)
    a = run.attrs
    ts = np.asarray(run["t_snap"].values, float)
    m = np.asarray(run["m"].values, float)
    out = {}
    if ref == "elliptical-drop":
        k = ts.size - 1
        A, ar, br = elliptical_drop_axes([ts[k]], A0=float(a.get("A0", ELLIPSE_A0)))[:, 0]
        x, y = _snap(run, "x", k), _snap(run, "y", k)
        am, bm = moment_semi_axes(x, y, m)
        ae, be = extent_semi_axes(x, y, float(a["dx"]))
        out.update(t_measured=ts[k], a_exact=ar, a_moment=am, a_extent=ae,
                   error=abs(am - ar) / ar, error_extent=abs(ae - ar) / ar)
    elif ref == "capillary-oscillation":
        sigma, nu = float(a["sigma"]), float(a["mu"]) / float(a["rho0"])
        n = int(a.get("mode", CAP_MODE))
        # the exact linear decay rate (4.6 % below the weak-damping 2n(n - 1)nu at Re = 100); the
        # frequency stays Lamb's: the viscous root is 0.08 % below it there
        w_ref, g_ref = lamb_frequency(n, sigma, float(a["rho0"])), viscous_mode(n, nu, sigma, float(a["rho0"]))[0]
        d = np.array([deformation(_snap(run, "x", k), _snap(run, "y", k), m) for k in range(ts.size)])
        w, g = fit_damped_oscillation(ts, d, w_ref, g_ref)
        out.update(omega_exact=w_ref, gamma_exact=g_ref, omega=w, gamma=g,
                   error=abs(w - w_ref) / w_ref, error_gamma=abs(g - g_ref) / g_ref)
    else:
        sigma = float(a["sigma"])
        k0 = int(math.floor((1.0 - STATIC_AVERAGE_FRACTION) * (ts.size - 1)))
        ps = []
        for k in range(k0, ts.size):
            x, y, p = _snap(run, "x", k), _snap(run, "y", k), _snap(run, "p", k)
            w = m / np.asarray(run["rho"].values[k], float)
            x, y, p, w = _finite(x, y, p, w)
            xc, yc = (w * x).sum() / w.sum(), (w * y).sum() / w.sum()
            inner = (x - xc) ** 2 + (y - yc) ** 2 < STATIC_INTERIOR ** 2
            ps.append((w[inner] * p[inner]).sum() / w[inner].sum() if inner.any() else math.nan)
        pm = float(np.mean(ps))
        out.update(p_exact=sigma, p_interior=pm, error=abs(pm - sigma) / sigma)
    return out


def _reference_of(run):
    ref = run.attrs.get("validation_reference")
    if ref is None:
        scene = json.loads(run.attrs.get("scene_json", "{}"))
        ref = scene.get("validation_reference")
    if ref not in REFERENCES:
        raise InputError(f"not a validation run (no validation_reference among its attributes; "
                         f"known references: {', '.join(REFERENCES)})")
    return ref


# ---------------------------------------------------------------------------------------------
# the dataset of one reference
# ---------------------------------------------------------------------------------------------
MEASURES = {  # per reference: (variable, long_name) of what measure() returns, errors first
    "elliptical-drop": (("error", "relative error of the semi-axis a at t_end (second moments)"),
                        ("error_extent", "relative error of the semi-axis a at t_end (extreme coordinate + dx/2)"),
                        ("a_moment", "semi-axis a from the second moments"),
                        ("a_extent", "semi-axis a from the extreme coordinate + dx/2"),
                        ("a_exact", "semi-axis a of Monaghan's ODE"), ("t_measured", "time of the measurement")),
    "capillary-oscillation": (("error", "relative error of the mode-2 angular frequency"),
                              ("error_gamma", "relative error of the mode-2 viscous decay rate"),
                              ("omega", "fitted angular frequency"), ("gamma", "fitted decay rate"),
                              ("omega_exact", "2D Lamb frequency"), ("gamma_exact", "decay rate of the exact linear viscous mode")),
    "static-drop": (("error", "relative error of the mean interior pressure"),
                    ("p_interior", "mean pressure of the interior particles"),
                    ("p_exact", "Laplace pressure sigma/R")),
}
SCALES = {"a_moment": "R", "a_extent": "R", "a_exact": "R", "t_measured": "R/U_ref", "omega": "U_ref/R",
         "gamma": "U_ref/R", "omega_exact": "U_ref/R", "gamma_exact": "U_ref/R", "p_interior": "rho0 U_ref^2",
         "p_exact": "rho0 U_ref^2"}


def validation_dataset(runs):
    """Errors of the runs of one reference against their cost, dims (scheme, N): the measures of
    :func:`measure`, wall_time_s, n_steps, n_particles, particle_steps, status. Missing (scheme, N)
    pairs are NaN; an unstable run is measured at its last good state and says so in status."""
    import xarray as xr

    runs = list(runs)
    if not runs:
        raise InputError("validation_dataset needs at least one run")
    refs = {_reference_of(r) for r in runs}
    if len(refs) != 1:
        raise InputError(f"validation_dataset takes the runs of one reference, got {', '.join(sorted(refs))}")
    ref = refs.pop()
    schemes = [s for s in _options.SCHEMES if any(r.attrs["scheme"] == s for r in runs)]
    Ns = sorted({int(r.attrs["N"]) for r in runs})
    shape = (len(schemes), len(Ns))
    names = [n for n, _ in MEASURES[ref]]
    vals = {n: np.full(shape, np.nan) for n in names + ["wall_time_s"]}
    counts = {n: np.zeros(shape, np.int64) for n in ("n_steps", "n_particles", "particle_steps")}
    status = np.full(shape, "not run", dtype=object)
    reason = np.full(shape, "", dtype=object)
    for r in runs:
        i, j = schemes.index(r.attrs["scheme"]), Ns.index(int(r.attrs["N"]))
        for n, v in measure(r).items():
            vals[n][i, j] = v
        vals["wall_time_s"][i, j] = float(r.attrs["wall_time_s"])
        counts["n_steps"][i, j] = int(r.attrs["n_steps"])
        counts["n_particles"][i, j] = int(r.attrs["n_particles"])
        counts["particle_steps"][i, j] = int(r.attrs["n_steps"]) * int(r.attrs["n_particles"])
        status[i, j] = str(r.attrs["status"])
        reason[i, j] = str(r.attrs.get("status_reason", ""))
    dims = ("scheme", "N")
    # UDUNITS "1" with the reference scale as attribute (io.nondim, the project's convention)
    data = {n: (dims, vals[n], io.nondim(ln, SCALES.get(n, "1"))) for n, ln in MEASURES[ref]}
    data["wall_time_s"] = (dims, vals["wall_time_s"], {"long_name": "wall time of the run", "units": "s"})
    data["n_steps"] = (dims, counts["n_steps"], io.nondim("time steps of the run"))
    data["n_particles"] = (dims, counts["n_particles"], io.nondim("particles of the run"))
    data["particle_steps"] = (dims, counts["particle_steps"], io.nondim("particle-steps of the run (time steps x particles)"))
    data["status"] = (dims, status.astype(str), {"long_name": "run status (complete, unstable, not run)"})
    data["status_reason"] = (dims, reason.astype(str), {"long_name": "why the run stopped early"})
    ds = xr.Dataset(data, coords={
        "scheme": ("scheme", np.array(schemes, dtype=str), {"long_name": "SPH scheme"}),
        "N": ("N", np.array(Ns, dtype=np.int64), io.nondim("resolution R/dx"))})
    first = runs[0].attrs
    ds.attrs.update(validation_reference=ref, Re=float(first["Re"]), We=float(first["We"]),
                    t_end=float(first["t_end"]), c0=float(first["c0"]), cfl=float(first["cfl"]))
    io.stamp(ds, f"rhodsph validation: {ref}, errors against cost")
    return ds


__all__ = ["REFERENCES", "build", "run_length", "elliptical_drop", "elliptical_drop_axes", "lamb_frequency",
           "viscous_damping", "viscous_mode", "viscous_mode_profiles", "moment_semi_axes", "extent_semi_axes", "deformation", "fit_damped_oscillation",
           "measure", "validation_dataset"]
