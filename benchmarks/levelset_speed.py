"""Time to process one snapshot of ~1e5 particles with rhodsph.levelset.measure (target < 2 s).

A ring disc of radius 1 at N = R/dx = 178 (99 500 particles), jittered by +-0.1 dx so that the
detection's umbrella scan has work to do. The first call compiles (or loads the numba cache):
it is timed separately. Prints seconds; asserts nothing.

    python benchmarks/levelset_speed.py [--N 178] [--repeat 3] [--threads T]
"""
from __future__ import annotations

import argparse
import math
import time

import numba
import numpy as np

from rhodsph import levelset
from rhodsph.cases import ring_disc


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--N", type=int, default=178, help="R/dx of the ring disc (178: ~1e5 particles)")
    ap.add_argument("--repeat", type=int, default=3, help="timed calls after the first")
    ap.add_argument("--threads", type=int, default=None, help="numba threads (default: all)")
    a = ap.parse_args()
    if a.threads:
        numba.set_num_threads(a.threads)
    x, y, dx = ring_disc(a.N)
    rng = np.random.default_rng(0)
    x = x + rng.uniform(-0.1, 0.1, x.size) * dx
    y = y + rng.uniform(-0.1, 0.1, x.size) * dx
    vol = math.pi / x.size

    small = ring_disc(10)
    t0 = time.perf_counter()
    levelset.measure(small[0], small[1], math.pi / small[0].size, small[2])
    t_jit = time.perf_counter() - t0

    times = []
    for _ in range(max(1, a.repeat)):
        t0 = time.perf_counter()
        m = levelset.measure(x, y, vol, dx)
        times.append(time.perf_counter() - t0)
    print(f"particles            {x.size}")
    print(f"numba threads        {numba.get_num_threads()}")
    print(f"first call (JIT/cache load, small cloud) {t_jit:.2f} s")
    print(f"one snapshot         {min(times):.3f} s (best of {len(times)}; all: "
          + ", ".join(f"{t:.3f}" for t in times) + ")")
    print(f"L_F/2pi - 1          {m['L_F'] / (2 * math.pi) - 1:+.2e}")
    print(f"L_shepard/2pi - 1    {m['L_shepard'] / (2 * math.pi) - 1:+.2e}")


if __name__ == "__main__":
    main()
