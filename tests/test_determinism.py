"""Results do not depend on whether a process compiled the solver or loaded it from numba's cache.

Vectorising the pair loops needs the ``reassoc`` fast-math flag, and numba's ``prange`` form of
such a loop rounded differently in the compiling process and in cache-loading ones
(docs/performance.md, "Vector code"; it fails this test, checked, also with the serial kernel
called directly from a prange loop over chunks; rhs calls it through a function pointer). This
test runs the same short `rhod` + CSF run in two fresh processes sharing an empty numba cache
directory: the first compiles everything and writes the cache, the second loads it. Their state
and energy series must agree bit for bit, and with one thread as with two.
"""
from __future__ import annotations

import os
import subprocess
import sys
import textwrap

SCRIPT = textwrap.dedent(
    """
    import hashlib, sys
    import numba
    from rhodsph import cases
    from rhodsph.solver import Solver
    numba.set_num_threads(int(sys.argv[1]))
    s = Solver(cases.coalescence(N=10, scheme="rhod"))
    h = hashlib.sha256()
    for _ in range(6):
        powers = s.step(s.dt())
        h.update(repr([(p.P_sigma, p.P_N, p.P_v, p.P_corr) for p in powers]).encode())
    h.update(s.Y.tobytes())
    print(h.hexdigest())
    """
)


def _digest(threads, cache_dir):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache_dir), NUMBA_NUM_THREADS="2")
    out = subprocess.run([sys.executable, "-c", SCRIPT, str(threads)], env=env, capture_output=True,
                         text=True, check=True)
    return out.stdout.strip().splitlines()[-1]


def test_compiling_and_cache_loading_processes_give_the_same_bits(tmp_path):
    first = _digest(2, tmp_path)  # compiles and writes the cache
    assert any(tmp_path.rglob("*.nbi")), "numba wrote no cache: the test would not test loading"
    second = _digest(2, tmp_path)  # loads it
    one_thread = _digest(1, tmp_path)
    assert first == second
    assert one_thread == second


def test_an_edit_anywhere_in_the_package_gets_a_fresh_numba_cache(tmp_path, monkeypatch):
    """numba invalidates a cached kernel by its own file's time stamp only, and the passes inline
    helpers from other modules (terms/ into rhs): rhodsph therefore keys numba's cache directory by
    a hash of all its sources, so an edit of any module is a fresh compile (without it an edit of
    terms/surface_tension.py runs the old curvature in the passes, silently). The directory
    moves when any source changes, a NUMBA_CACHE_DIR of the user's is kept, and caches of other
    source versions unused for a week are removed."""
    import shutil
    import time
    from pathlib import Path

    import rhodsph

    pkg = tmp_path / "rhodsph"
    shutil.copytree(Path(rhodsph.__file__).parent, pkg, ignore=shutil.ignore_patterns("__pycache__"))
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"} | {"PYTHONPATH": str(tmp_path)}
    probe = "import rhodsph, numba; print(rhodsph.__file__); print(numba.config.CACHE_DIR)"

    def cache_dir():
        out = subprocess.run([sys.executable, "-c", probe], env=env, capture_output=True, text=True, check=True)
        where, cache = out.stdout.split()
        assert Path(where).parent == pkg
        return Path(cache)

    first = cache_dir()
    assert first.parent == pkg / "__pycache__" and first.name.startswith("numba-")
    assert cache_dir() == first  # same sources, same cache
    old = pkg / "__pycache__" / "numba-0000000000000000"
    recent = pkg / "__pycache__" / "numba-1111111111111111"
    for d, age_days in ((old, 8), (recent, 1)):
        d.mkdir(parents=True)
        t = time.time() - age_days * 86400
        os.utime(d, (t, t))
    with open(pkg / "terms" / "surface_tension.py", "a") as f:
        f.write("\n# an edit\n")
    second = cache_dir()
    assert second != first and second.parent == first.parent
    assert not old.exists() and recent.exists()
    import numba  # a NUMBA_CACHE_DIR of the user's: left as numba read it

    before = numba.config.CACHE_DIR
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "mine"))
    rhodsph._key_numba_cache_by_source()
    assert numba.config.CACHE_DIR == before
