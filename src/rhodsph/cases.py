"""Scenes: particle fillings, initial fields and scene constants [physics.md §1, §8].

Every builder returns a :class:`Case`: particles (x, y, u, v, rho, m), the lattice spacing dx,
Re and We, the validated run options and the scene constants (copied into every dataset made
from it). Non-dimensional units: R = rho0 = U_ref = 1.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from numbers import Integral

import numpy as np
from numba import njit

from . import options as _options
from .eos import density
from .errors import InputError

KNOWN = ("coalescence", "oscillating-drop", "static-drop")
MIN_PARTICLES = 10
# The mirror check of a symmetric builder: particles are paired with the images of others by
# sorting both on positions rounded to MIRROR_SORT_GRID dx (coarse against round-off, so that a
# particle and its partner's image, ~1e-15 apart, fall on the same grid value but for a chance of
# ~1e-12; fine against the particle spacing), then must match to MIRROR_MATCH_TOL (in dx, and
# relative to the largest |u|, |v|, |p|): far above round-off, far below any physical asymmetry
MIRROR_SORT_GRID = 1e-3
MIRROR_MATCH_TOL = 1e-9


def sigma_from_we(We):
    """Surface tension coefficient sigma = 1/We (rho0 U_ref^2 R units); 0 for We = inf (off)."""
    return 0.0 if math.isinf(We) else 1.0 / We


def mu_from_re(Re):
    """Dynamic viscosity mu = 1/Re (rho0 U_ref R units); 0 for Re = inf (inviscid)."""
    return 0.0 if math.isinf(Re) else 1.0 / Re


@dataclass
class Case:
    name: str
    x: np.ndarray
    y: np.ndarray
    u: np.ndarray
    v: np.ndarray
    rho: np.ndarray
    m: np.ndarray
    dx: float
    Re: float
    We: float
    options: dict
    N: int = 0
    attrs: dict = field(default_factory=dict)

    @property
    def n(self):
        return self.x.size

    @property
    def sigma(self):
        return sigma_from_we(self.We)

    @property
    def mu(self):
        return mu_from_re(self.Re)

    def write(self, path, **attrs):
        """Write the case file (``to_dataset`` with the package's provenance, plus ``attrs``) to
        ``path``, atomically: what ``rhodsph case`` and the workflow's run jobs write."""
        from . import io

        ds = io.stamp(self.to_dataset(), f"rhodsph case: {self.name}, N = {self.N}")
        ds.attrs.update(attrs)
        io.write(ds, path)

    def to_dataset(self):
        """The case as an xarray Dataset (what ``rhodsph case`` writes and ``rhodsph run`` reads)."""
        import xarray as xr

        from .io import nondim

        def var(a, long_name, scale):
            return ("particle", np.asarray(a, float), nondim(long_name, scale))

        ds = xr.Dataset(
            {
                "x": var(self.x, "initial x position", "R"),
                "y": var(self.y, "initial y position", "R"),
                "u": var(self.u, "initial x velocity", "U_ref"),
                "v": var(self.v, "initial y velocity", "U_ref"),
                "rho": var(self.rho, "initial density", "rho0"),
                "m": var(self.m, "particle mass", "rho0 R^2"),
            }
        )
        ds.attrs.update(
            case=self.name, N=int(self.N), dx=float(self.dx), Re=float(self.Re), We=float(self.We),
            options_json=json.dumps(_jsonable(self.options)), scene_json=json.dumps(self.attrs),
        )
        return ds

    @classmethod
    def from_dataset(cls, ds):
        opts = _options.validate(json.loads(ds.attrs["options_json"]))
        return cls(
            name=str(ds.attrs["case"]), x=ds["x"].values.copy(), y=ds["y"].values.copy(),
            u=ds["u"].values.copy(), v=ds["v"].values.copy(), rho=ds["rho"].values.copy(),
            m=ds["m"].values.copy(), dx=float(ds.attrs["dx"]), Re=float(ds.attrs["Re"]),
            We=float(ds.attrs["We"]), options=opts, N=int(ds.attrs["N"]),
            attrs=json.loads(ds.attrs["scene_json"]),
        )


def _jsonable(o):
    return {k: (list(v) if isinstance(v, tuple) else v) for k, v in o.items()}


def _check_N(N):
    if isinstance(N, bool) or not isinstance(N, Integral):
        raise InputError(f"N (= R/dx) must be an integer >= 5, got {N!r}")
    if N < 5:
        raise InputError(f"N (= R/dx) must be an integer >= 5, got {N}")
    return int(N)


def ring_disc(N, R=1.0, mirror_symmetric=False):
    """Concentric-ring filling of a disc of radius R with dx = R/N [physics.md §1].

    Ring k sits at radius (k + 1/2) dx and holds round(2 pi r_k/dx) equally spaced particles,
    alternate rings offset by half a spacing; the outer ring is dx/2 inside the boundary.
    ``mirror_symmetric``: each ring holds a multiple of 4 particles, all offset by half a spacing,
    so the filling is symmetric about both axes with no particle on them (what the mirror ghosts
    of a "half" or "quarter" run need: a particle on the mirror would coincide with its image).
    Returns (x, y, dx); all particles have the volume pi R^2 / n.
    """
    N = _check_N(N)
    if not (isinstance(R, (int, float)) and R > 0 and math.isfinite(R)):
        raise InputError(f"R must be a positive finite number, got {R!r}")
    dx = R / N
    xs, ys = [], []
    for k in range(N):
        r = (k + 0.5) * dx
        if mirror_symmetric:
            n = 4 * max(1, int(round(2.0 * math.pi * r / dx / 4.0)))
            offset = 0.5
        else:
            n = max(1, int(round(2.0 * math.pi * r / dx)))
            offset = 0.5 * (k % 2)
        x, y = _ring(r, n, offset)
        xs.append(x)
        ys.append(y)
    return np.concatenate(xs), np.concatenate(ys), dx


@njit(cache=True)
def _ring(r, n, offset):
    """n points on the circle of radius r at angles 2 pi (k + offset)/n.

    The sines and cosines come from the C library, not numpy's ufuncs: numpy may pick a SIMD
    implementation of a ufunc by the CPU it runs on (its dispatch lists per CPU feature), and the
    start positions must not depend on the machine.
    """
    x = np.empty(n)
    y = np.empty(n)
    for k in range(n):
        th = 2.0 * math.pi * (k + offset) / n
        x[k] = r * math.cos(th)
        y[k] = r * math.sin(th)
    return x, y


def modelled(symmetry, x, y):
    """The particles a run with this symmetry keeps: x > 0 ("half"), x > 0 and y > 0 ("quarter")."""
    keep = np.ones(x.shape, dtype=bool)
    if symmetry in ("half", "quarter"):
        keep &= x > 0.0
    if symmetry == "quarter":
        keep &= y > 0.0
    return keep


def unfold(case):
    """The whole-domain case equivalent to a symmetric one: the modelled particles and their
    mirror images (options.IMAGES), option symmetry="none", the same scene constants. A run of it
    is the full-domain reference of the symmetric run (the same particles, the same filling)."""
    images = _options.IMAGES[case.options["symmetry"]]
    if not images:
        return case
    parts = {name: [np.asarray(getattr(case, name), float)] for name in ("x", "y", "u", "v", "rho", "m")}
    for mx, my in images:
        parts["x"].append(-case.x if mx else case.x)
        parts["y"].append(-case.y if my else case.y)
        parts["u"].append(-case.u if mx else case.u)
        parts["v"].append(-case.v if my else case.v)
        parts["rho"].append(case.rho)
        parts["m"].append(case.m)
    whole = {k: np.concatenate(v) for k, v in parts.items()}
    opts = dict(case.options, symmetry="none")
    attrs = {k: v for k, v in case.attrs.items() if k != "n_whole"}
    return Case(case.name, whole["x"], whole["y"], whole["u"], whole["v"], whole["rho"], whole["m"],
                case.dx, case.Re, case.We, opts, case.N, attrs)


def _check_mirror_symmetric(name, x, y, u, v, p, dx, symmetry):
    """A builder's whole scene must map onto itself under each mirror of its symmetry (positions,
    the velocity with its mirrored component reversed, the pressure), or a run of the modelled part
    would model another flow: InputError naming the mirror. Particles are paired with images by
    sorting both on positions rounded to MIRROR_SORT_GRID dx."""
    q = MIRROR_SORT_GRID * dx
    tol = MIRROR_MATCH_TOL * dx
    fields = [np.asarray(u, float), np.asarray(v, float)]
    fields.append(np.broadcast_to(np.asarray(0.0 if p is None else p, float), x.shape))

    def order(xx, yy):
        return np.lexsort((np.rint(xx / q), np.rint(yy / q)))

    base = order(x, y)
    for mx, my in _options.IMAGES[symmetry]:
        axis = {(True, False): "x = 0", (False, True): "y = 0", (True, True): "the origin"}[mx, my]
        xi, yi = (-x if mx else x), (-y if my else y)
        img = order(xi, yi)
        if not (np.allclose(xi[img], x[base], rtol=0.0, atol=tol) and np.allclose(yi[img], y[base], rtol=0.0, atol=tol)):
            raise InputError(f"symmetry={symmetry!r}: the {name} scene's particles are not mirror-symmetric "
                             f"about {axis}; use symmetry='none'")
        mirrored = ((-fields[0] if mx else fields[0]), (-fields[1] if my else fields[1]), fields[2])
        for label, a, b in zip(("u", "v", "p"), mirrored, fields):
            scale = max(float(np.max(np.abs(b))), 1.0)
            if not np.allclose(a[img], b[base], rtol=0.0, atol=MIRROR_MATCH_TOL * scale):
                raise InputError(f"symmetry={symmetry!r}: the {name} scene's {label} is not mirror-symmetric "
                                 f"about {axis}, so a run of its modelled part would model another flow; "
                                 f"use symmetry='none'")


def _finalise(name, x, y, u, v, dx, Re, We, N, attrs, p=None, volume=None, **opts):
    o = _options.validate(opts)
    Re, We = _options.check_re_we(Re, We)
    if o["symmetry"] != "none" and name != "from-particles":  # a builder's whole scene: keep its part
        _check_mirror_symmetric(name, x, y, u, v, p, dx, o["symmetry"])
        keep = modelled(o["symmetry"], x, y)
        x, y, u, v = x[keep], y[keep], np.asarray(u)[keep], np.asarray(v)[keep]
        p = None if p is None else np.broadcast_to(np.asarray(p, float), keep.shape)[keep]
        volume = None if volume is None else np.broadcast_to(np.asarray(volume, float), keep.shape)[keep]
        attrs = dict(attrs, n_whole=int(keep.size))
    rho0, c0 = o["rho0"], o["c0"]
    if volume is None:
        volume = np.full(x.size, dx * dx)
    m = rho0 * np.broadcast_to(np.asarray(volume, float), x.shape).astype(float)
    if p is None or o["initial_pressure"] == "zero":
        rho = np.full(x.size, rho0)
    else:
        rho = density(np.asarray(p, float), rho0, c0)
    # volume is m/rho: keep it equal to the lattice volume at the initial density
    m = m * rho / rho0
    return Case(name, x.astype(float), y.astype(float), np.asarray(u, float), np.asarray(v, float),
                rho, m, float(dx), Re, We, o, N, attrs)


def from_particles(x, y, u, v, dx, Re=float("inf"), We=float("inf"), volume=None, **opts):
    """Any scene from 1-D arrays (positions in R, velocities in U_ref); masses rho0 * volume."""
    arrs = {}
    for name, a in (("x", x), ("y", y), ("u", u), ("v", v)):
        a = np.asarray(a, dtype=float)
        if a.ndim != 1:
            raise InputError(f"{name} must be a 1-D array, got shape {a.shape}")
        if not np.all(np.isfinite(a)):
            raise InputError(f"{name} contains non-finite values")
        arrs[name] = a
    n = arrs["x"].size
    for name, a in arrs.items():
        if a.size != n:
            raise InputError(f"x, y, u, v must have equal length; {name} has {a.size}, x has {n}")
    if n < MIN_PARTICLES:
        raise InputError(f"a scene needs at least {MIN_PARTICLES} particles, got {n}")
    if isinstance(dx, bool) or not isinstance(dx, (int, float, np.floating)) or not (dx > 0 and math.isfinite(dx)):
        raise InputError(f"dx must be a positive finite number, got {dx!r}")
    if volume is not None:
        vol = np.asarray(volume, float)
        if vol.ndim > 1 or (vol.ndim == 1 and vol.size != n):
            raise InputError(f"volume must be a scalar or an array of length {n}")
        if not np.all(np.isfinite(vol)) or np.any(vol <= 0):
            raise InputError("volume must be positive and finite")
        volume = np.broadcast_to(vol, (n,))
    sym = opts.get("symmetry", "none")
    if sym != "none" and not np.all(modelled(sym, arrs["x"], arrs["y"])):
        raise InputError(f"symmetry={sym!r}: give only the modelled part, x > 0" + (" and y > 0" if sym == "quarter" else "")
                         + "; the mirror images stand for the rest")
    return _finalise("from-particles", arrs["x"], arrs["y"], arrs["u"], arrs["v"], float(dx), Re, We,
                     0, {}, volume=volume, **opts)


def _check_mode(mode, symmetry="none"):
    """The azimuthal mode number of a potential-flow drop: an integer >= 2, and one the mirror
    symmetry can carry. Both mirrors together are the rotation z -> -z, under which a mode-n flow
    changes sign for odd n, so an odd mode cannot be quarter-symmetric; `mode_phase` orients it to
    be symmetric about x = 0, the mirror of "half"."""
    if isinstance(mode, bool) or not isinstance(mode, Integral) or mode < 2:
        raise InputError(f"mode must be an integer >= 2, got {mode!r}")
    if symmetry == "quarter" and mode % 2:
        raise InputError(f"mode={mode} is odd: its flow reverses under the rotation by pi that the two "
                         f"mirrors of symmetry='quarter' make; use symmetry='half' or 'none'")


def mode_phase(n):
    """The unit complex factor c of the mode-n potential phi = Re(c A0 z^n)/n (u - i v = c A0 z^(n-1)).

    c = 1 for even n (mode 2: u = A0 x, v = -A0 y, the paper's orientation, symmetric about both
    axes); for odd n the mode is turned by pi/2, c = exp(-i n pi/2) = +-i, so that a lobe sits on
    the y axis and the flow is mirror-symmetric about x = 0 (u odd, v even in x): the half-domain
    run models it (symmetry="half"), and the full-domain run models the same flow."""
    return 1.0 + 0j if n % 2 == 0 else (-1j if n % 4 == 1 else 1j)  # exp(-i n pi/2), exactly


def _disc(N, cx=0.0, cy=0.0, opts=None):
    x, y, dx = ring_disc(N, mirror_symmetric=(opts or {}).get("symmetry", "none") != "none")
    vol = math.pi / x.size
    return x + cx, y + cy, dx, vol


def static_drop(N=40, We=1.0, Re=100.0, **opts):
    """A drop of radius 1 at rest, at its Laplace pressure sigma/R (2D)."""
    N = _check_N(N)
    Re, We = _options.check_re_we(Re, We)
    x, y, dx, vol = _disc(N, opts=_options.validate(opts))
    sigma = sigma_from_we(We)
    p = np.full(x.size, sigma)
    attrs = {"E_sigma0": 2 * math.pi * sigma, "dE": 2 * math.pi * sigma if sigma > 0 else 1.0,
             "p_laplace": sigma}
    return _finalise("static-drop", x, y, np.zeros_like(x), np.zeros_like(x), dx, Re, We, N, attrs,
                     p=p, volume=vol, **opts)


def coalescence(N=40, Re=242.0, We=2.0 - math.sqrt(2.0), U0=1.0, **opts):
    """Two drops of radius 1, surfaces R_W apart, approaching at U0 each [paper §II, physics.md §8].

    U_ref = sqrt(dE/M0) = sqrt(sigma (2 - sqrt 2)/(rho0 R)), so We = 2 - sqrt 2 by definition.
    E_sigma0 = 4 pi sigma R (two drops), E_sigma_inf = 2 sqrt(2) pi sigma R (one drop of radius
    sqrt(2) R), dE = 2 pi sigma R (2 - sqrt 2) (the seed's typos corrected as physics.md says).
    """
    N = _check_N(N)
    Re, We = _options.check_re_we(Re, We)
    if isinstance(U0, bool) or not isinstance(U0, (int, float)) or not (U0 > 0 and math.isfinite(U0)):
        raise InputError(f"U0 (the approach speed of each drop) must be a positive finite number, got {U0!r}")
    o = _options.validate(opts)
    rw = o["kernel_ratio"] / N
    xc = 1.0 + 0.5 * rw
    xl, yl, dx, vol = _disc(N, -xc, opts=o)
    xr, yr, _, _ = _disc(N, xc, opts=o)
    x = np.concatenate([xl, xr])
    y = np.concatenate([yl, yr])
    u = np.concatenate([np.full(xl.size, U0), np.full(xr.size, -U0)])
    sigma = sigma_from_we(We)
    attrs = {
        "U_ref": 1.0, "U0": float(U0), "R_W": rw, "t0": 0.5 * rw / U0,
        "dE": 2 * math.pi * sigma * (2 - math.sqrt(2)), "E_sigma0": 4 * math.pi * sigma,
        "E_sigma_inf": 2 * math.sqrt(2) * math.pi * sigma, "centre_distance": 2 * xc,
        "n_left": int(xl.size),
    }
    return _finalise("coalescence", x, y, u, np.zeros_like(u), dx, Re, We, N, attrs,
                     p=np.full(x.size, sigma), volume=vol, **o)


def oscillating_drop(N=40, a=1.25, Re=194.0, We=9.375, mode=2, **opts):
    """A drop of radius 1 with the mode-n potential flow of linear amplitude a [paper §III].

    Velocity potential phi = A0 R^(2-n)/n Re(c z^n), so u - i v = c A0 R^(2-n) z^(n-1), with
    c = mode_phase(n) (n = 2: c = 1, u = A0 x, v = -A0 y; odd n turned by pi/2); A0 = a omega_n / R with the 2D Lamb frequency
    omega_n^2 = n(n^2 - 1) sigma/(rho0 R^3). With a = 1.25 and We = 9.375, A0 = U_ref/R = 1.
    The "laplace" initial pressure is Bernoulli's: p = sigma/R + rho0/2 (|u|^2(R) - |u|^2(r)).
    """
    N = _check_N(N)
    Re, We = _options.check_re_we(Re, We)
    a = _options.positive("a (the linear amplitude)", a)
    o = _options.validate(opts)
    _check_mode(mode, o["symmetry"])
    if math.isinf(We):
        raise InputError("We must be finite for the oscillating drop (surface tension drives it)")
    sigma = sigma_from_we(We)
    n = int(mode)
    omega = math.sqrt(n * (n * n - 1) * sigma / o["rho0"])
    A0 = a * omega
    x, y, dx, vol, u, v, p = _potential_disc(N, n, A0, sigma, o)
    ek0 = 0.5 * o["rho0"] * vol * float(np.sum(u * u + v * v))
    attrs = {"a": float(a), "mode": n, "A0": A0, "omega2": omega, "period": 2 * math.pi / omega,
             "dE": math.pi * A0 * A0 / (2 * n) * o["rho0"], "E_K0_lattice": ek0,
             "E_sigma0": 2 * math.pi * sigma}
    return _finalise("oscillating-drop", x, y, u, v, dx, Re, We, N, attrs, p=p, volume=vol, **o)


def mode_flow(x, y, n):
    """The mode-n potential flow per unit A0 at (x, y): u - i v = c z^(n-1), c = mode_phase(n);
    returns (u, v)."""
    z = mode_phase(n) * (x + 1j * y) ** (n - 1)
    return z.real, -z.imag


def _potential_disc(N, n, A0, sigma, o):
    """The unit disc with the mode-n potential flow u - i v = c A0 z^(n-1) (R = 1, c = mode_phase(n))
    and Bernoulli's pressure p = sigma/R + rho0/2 (|u|^2(R) - |u|^2(r)): (x, y, dx, vol, u, v, p)."""
    x, y, dx, vol = _disc(N, opts=o)
    u1, v1 = mode_flow(x, y, n)
    u = A0 * u1
    v = A0 * v1
    p = sigma + 0.5 * o["rho0"] * (A0 * A0 - (u * u + v * v))
    return x, y, dx, vol, u, v, p


def straining_drop(N=40, A0=1.0, Re=100.0, mode=2, **opts):
    """A drop of radius 1 without surface tension carrying the mode-n potential flow
    u - i v = c A0 z^(n-1) (c = mode_phase(n)): the viscous operator's test at the free surface. The flow is harmonic,
    so mu lap u = 0 inside and the whole viscous force of a consistent operator sits in the
    kernel-truncated surface rows; the continuum dissipates at the rate
    int 2 mu e:e dA = 4 pi mu (n - 1) A0^2 (attribute ``P_v_exact``, as a negative power), which is
    also the leading-order (Lamb's dissipation-method) decay rate of a capillary oscillation of
    that mode. An operator that lost stress where the kernel is cut would fall short of it."""
    N = _check_N(N)
    Re, _ = _options.check_re_we(Re, float("inf"))
    A0 = _options.positive("A0 (the strain rate)", A0)
    o = _options.validate(opts)
    _check_mode(mode, o["symmetry"])
    n = int(mode)
    x, y, dx, vol, u, v, p = _potential_disc(N, n, float(A0), 0.0, o)
    attrs = {"mode": n, "A0": float(A0), "P_v_exact": -4.0 * math.pi * mu_from_re(Re) * (n - 1) * A0 * A0,
             "dE": math.pi * A0 * A0 / (2 * n) * o["rho0"]}
    return _finalise("straining-drop", x, y, u, v, dx, Re, float("inf"), N, attrs, p=p, volume=vol, **o)


BUILDERS = {"coalescence": coalescence, "oscillating-drop": oscillating_drop, "static-drop": static_drop}


def build(name, **kw):
    """Build a case by its CLI name."""
    if name not in BUILDERS:
        raise InputError(f"unknown case {name!r}; known cases: {', '.join(KNOWN)}")
    return BUILDERS[name](**kw)
