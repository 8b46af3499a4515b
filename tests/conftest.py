import importlib
import sys
from pathlib import Path

import numpy as np
import pytest

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"


def benchmark(name):
    """A module of benchmarks/ (its diagnostics are tested where their numbers are quoted)."""
    if str(BENCHMARKS) not in sys.path:
        sys.path.insert(0, str(BENCHMARKS))
    return importlib.import_module(name)


def lattice(n, dx=1.0, jitter=0.0, seed=0):
    """Cartesian n x n lattice of spacing dx centred on the origin."""
    g = (np.arange(n) - (n - 1) / 2) * dx
    x, y = np.meshgrid(g, g, indexing="ij")
    x, y = x.ravel(), y.ravel()
    if jitter:
        rng = np.random.default_rng(seed)
        x = x + jitter * dx * rng.uniform(-1, 1, x.size)
        y = y + jitter * dx * rng.uniform(-1, 1, y.size)
    return x, y


def pairs(x, y, radius):
    """Flattened (i, j) pair arrays from the CSR neighbour list."""
    from rhodsph.neighbours import neighbour_list

    start, nbr = neighbour_list(x, y, radius)
    i = np.repeat(np.arange(x.size), np.diff(start))
    return i, nbr.astype(np.int64), start


@pytest.fixture
def lattice_fn():
    return lattice
