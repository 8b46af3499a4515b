"""Every model constant of the solver, gathered for the datasets.

Each module that holds model constants lists their names in ``MODEL_CONSTANTS`` beside their
definitions (with the reason or measurement that set each). :func:`model_constants` collects them
as ``{"module.NAME": value}``; :mod:`rhodsph.simulate` writes them into every run dataset (one
attribute each, ``model_<module>_<NAME>``, and all of them as ``model_constants_json``), so a
dataset says exactly which model made it.
"""
from __future__ import annotations

import importlib

# the modules whose constants shape a run (and its free-surface flags)
MODULES = ("kernel", "renormalisation", "integrate", "solver", "levelset", "terms.shifting",
           "terms.riemann", "terms.viscosity", "terms.surface_tension")


def model_constants():
    """{"module.NAME": value} of every listed model constant, in a fixed order."""
    out = {}
    for name in MODULES:
        mod = importlib.import_module(f"rhodsph.{name}")
        for const in getattr(mod, "MODEL_CONSTANTS", ()):
            out[f"{name.split('.')[-1]}.{const}"] = getattr(mod, const)
    return out


def attributes():
    """The constants as dataset attributes: model_<module>_<NAME> -> value."""
    return {"model_" + key.replace(".", "_"): value for key, value in model_constants().items()}
