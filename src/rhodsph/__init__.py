"""rhodsph: a fast 2D SPH solver for viscous drops with surface tension, and the reproducible
study of drop coalescence and break-up through their energy balance."""
from importlib.metadata import PackageNotFoundError, version as _version

try:
    __version__ = _version("rhodsph")
except PackageNotFoundError:  # running from a source tree without installation
    __version__ = "0.1.0+src"

from . import cases  # noqa: E402
from .simulate import simulate  # noqa: E402


def __getattr__(name):
    # levelset and figures pull in scikit-image / matplotlib: load them on first use
    if name in ("levelset", "figures"):
        import importlib

        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(name)


__all__ = ["cases", "simulate", "levelset", "figures", "__version__"]
