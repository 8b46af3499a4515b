"""rhodsph: a fast 2D SPH solver for viscous drops with surface tension, and the reproducible
study of drop coalescence and break-up through their energy balance."""
from importlib.metadata import PackageNotFoundError, version as _version

try:
    __version__ = _version("rhodsph")
except PackageNotFoundError:  # running from a source tree without installation
    __version__ = "0.1.0+src"


def _key_numba_cache_by_source():
    """Point numba's cache at a directory named by a hash of this package's sources.

    numba invalidates a cached kernel by the time stamp of its own source file only, and our
    passes inline helpers from other modules (the terms/ pair functions into rhs's loops): after an
    edit of such a helper, a pass would load stale machine code from the cache and run the old
    physics. One cache directory per content hash of every .py file of the package makes any edit
    a fresh compile. A NUMBA_CACHE_DIR set by the user is left alone. Directories of other source
    versions not written to for CACHE_KEEP_DAYS (their modification time: loading a kernel does not
    touch it) are removed; the current one never is. This must run before any kernel is defined:
    numba reads the directory when a ``cache=True`` function is decorated.
    """
    import hashlib
    import os
    import shutil
    import time
    from pathlib import Path

    if os.environ.get("NUMBA_CACHE_DIR"):
        return
    import numba

    here = Path(__file__).resolve().parent
    digest = hashlib.sha256()
    for path in sorted(here.rglob("*.py")):
        digest.update(path.relative_to(here).as_posix().encode())
        digest.update(path.read_bytes())
    if os.access(here, os.W_OK):
        base = here / "__pycache__"
    else:  # an installation we cannot write into: the user's cache
        base = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "rhodsph"
    current = base / f"numba-{digest.hexdigest()[:16]}"
    numba.config.CACHE_DIR = str(current)
    if base.is_dir():
        stale = time.time() - CACHE_KEEP_DAYS * 86400.0
        for old in base.glob("numba-*"):
            if old != current and old.stat().st_mtime < stale:
                shutil.rmtree(old, ignore_errors=True)


CACHE_KEEP_DAYS = 7  # a cache of another source version not written to this long is removed
_key_numba_cache_by_source()

from . import cases  # noqa: E402
from .simulate import simulate  # noqa: E402


def __getattr__(name):
    # levelset and figures pull in scikit-image / matplotlib: load them on first use
    if name in ("levelset", "figures"):
        import importlib

        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(name)


__all__ = ["cases", "simulate", "levelset", "figures", "__version__"]
