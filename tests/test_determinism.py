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
