"""Run options: defaults, validation and the messages users see for bad values.

Every check happens before any compute; a bad value raises ``InputError`` (a ``ValueError``)
naming the option and what is allowed.
"""
from __future__ import annotations

import math
from numbers import Real

from .errors import InputError
from .integrate import STABILITY_MARGIN
from .terms.riemann import BETA_ZHA, BETAS, LIMITERS
from .terms.surface_tension import CORRECTIONS, OPT_IN

SCHEMES = ("rhod", "delta-plus", "plain")
INITIAL_PRESSURES = ("laplace", "zero")
# which part of a scene symmetric about x = 0 and y = 0 is modelled; mirror ghosts stand for the
# rest (rhodsph.solver): "half" keeps x > 0, "quarter" x > 0 and y > 0
SYMMETRIES = ("none", "half", "quarter")
# the mirror images that, with the modelled part, make the whole scene: (mirrors x, mirrors y)
IMAGES = {"none": (), "half": ((True, False),), "quarter": ((True, False), (False, True), (True, True))}
# every correction, ours included (docs/physics.md, "What we changed"), except those a run must
# ask for (surface_tension.OPT_IN)
DEFAULT_CSF = tuple(c for c in CORRECTIONS if c not in OPT_IN)
# CFL = 1 puts every scheme at integrate.STABILITY_MARGIN of its linear acoustic limit, so
# CFL = 1/STABILITY_MARGIN is that limit: runs up to CFL_MAX let the stability map go past it
CFL_MAX = 3.0

DEFAULTS = {
    "scheme": "rhod",
    "c0": 20.0,
    "cfl": 1.0,
    "kernel_ratio": 4.0,
    "shifting": True,
    "ale": False,
    "csf_corrections": DEFAULT_CSF,
    "rho0": 1.0,
    "initial_pressure": "laplace",
    "limiter": "van-leer",
    "riemann_beta": BETAS[BETA_ZHA],
    "delta": 0.1,
    "symmetry": "none",
}


def positive(name, value, allow_inf=False):
    """``value`` as a float if it is a positive finite number (or inf where ``allow_inf``); else an
    InputError that names ``name`` and what is allowed."""
    if isinstance(value, bool) or not isinstance(value, Real):
        raise InputError(f"{name} must be a positive number, got {value!r}")
    value = float(value)
    if math.isnan(value) or value <= 0.0 or (math.isinf(value) and not allow_inf):
        allowed = "a positive number or inf" if allow_inf else "a positive finite number"
        raise InputError(f"{name} must be {allowed}, got {value!r}")
    return value


def check_re_we(Re, We):
    """Re and We: positive, inf allowed (inf switches the term off)."""
    return positive("Re", Re, allow_inf=True), positive("We", We, allow_inf=True)


def validate(options):
    """Return the full option dict (defaults filled in), or raise InputError."""
    unknown = sorted(set(options) - set(DEFAULTS))
    if unknown:
        raise InputError(f"unknown run option(s) {', '.join(unknown)}; allowed: {', '.join(DEFAULTS)}")
    o = dict(DEFAULTS)
    o.update(options)
    if o["scheme"] not in SCHEMES:
        raise InputError(f"scheme must be one of {', '.join(SCHEMES)}, got {o['scheme']!r}")
    for key in ("c0", "cfl", "kernel_ratio", "rho0"):
        o[key] = positive(key, o[key])
    if o["kernel_ratio"] < 2.0 or o["kernel_ratio"] > 8.0:
        raise InputError(f"kernel_ratio (R_W/dx) must be between 2 and 8, got {o['kernel_ratio']}")
    if o["cfl"] > CFL_MAX:
        raise InputError(f"cfl must be in (0, {CFL_MAX:g}] ({1.0 / STABILITY_MARGIN:g} is each scheme's linear RK4 "
                         f"limit), got {o['cfl']}")
    if not isinstance(o["shifting"], (bool, int)) or o["shifting"] not in (0, 1):
        raise InputError(f"shifting must be true or false, got {o['shifting']!r}")
    o["shifting"] = bool(o["shifting"])
    if not isinstance(o["ale"], (bool, int)) or o["ale"] not in (0, 1):
        raise InputError(f"ale must be true or false, got {o['ale']!r}")
    o["ale"] = bool(o["ale"])
    corr = o["csf_corrections"]
    if isinstance(corr, str):
        corr = [c for c in corr.replace(",", " ").split() if c] if corr not in ("none", "") else []
    try:
        corr = list(corr)
    except TypeError:
        raise InputError(f"csf_corrections must be a list of names from {', '.join(CORRECTIONS)}, got {corr!r}")
    bad = [c for c in corr if c not in CORRECTIONS]
    if bad:
        raise InputError(f"unknown csf_corrections {', '.join(map(str, bad))}; allowed: {', '.join(CORRECTIONS)}")
    o["csf_corrections"] = tuple(c for c in CORRECTIONS if c in corr)
    if o["initial_pressure"] not in INITIAL_PRESSURES:
        raise InputError(f"initial_pressure must be one of {', '.join(INITIAL_PRESSURES)}, got {o['initial_pressure']!r}")
    if o["limiter"] not in LIMITERS:
        raise InputError(f"limiter must be one of {', '.join(LIMITERS)}, got {o['limiter']!r}")
    if o["riemann_beta"] not in BETAS:
        raise InputError(f"riemann_beta must be one of {', '.join(BETAS)}, got {o['riemann_beta']!r}")
    if o["symmetry"] not in SYMMETRIES:
        raise InputError(f"symmetry must be one of {', '.join(SYMMETRIES)}, got {o['symmetry']!r}")
    d = o["delta"]
    if isinstance(d, bool) or not isinstance(d, Real) or not 0.0 <= float(d) <= 1.0:
        raise InputError(f"delta (density diffusion) must be a number in [0, 1], got {d!r}")
    o["delta"] = float(d)
    return o
