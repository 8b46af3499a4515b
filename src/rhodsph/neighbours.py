"""Cell-linked-list neighbour search [std].

The grid is sized to the particles' bounding box at every call (the scene decides the domain,
there are no walls). Particles are binned with a counting sort; ``sort_order`` gives the
permutation that makes particles of one cell contiguous in memory, and
``neighbour_list`` builds a compressed (CSR) list of every pair closer than ``radius``
(self excluded) with one gather scan into a capped buffer, then a compaction. Each particle writes only its own
entries, so the list, and everything summed over it, is independent of the thread count.
"""
from __future__ import annotations

import numpy as np
from numba import njit, prange


@njit(cache=True)
def cell_grid(x, y, cell):
    """Bin particles in square cells of side ``cell`` covering their bounding box.

    Returns (x0, y0, nx, ny, cell_of, cell_start, cell_members): ``cell_of[i]`` is the cell of
    particle i, the particles of cell c are ``cell_members[cell_start[c]:cell_start[c+1]]``,
    in increasing particle index (counting sort is stable).
    """
    n = x.size
    x0 = x.min() - 1e-9 * (1.0 + abs(x.min()))
    y0 = y.min() - 1e-9 * (1.0 + abs(y.min()))
    nx = int((x.max() - x0) / cell) + 1
    ny = int((y.max() - y0) / cell) + 1
    cell_of = np.empty(n, dtype=np.int64)
    counts = np.zeros(nx * ny + 1, dtype=np.int64)
    for i in range(n):
        cx = min(int((x[i] - x0) / cell), nx - 1)
        cy = min(int((y[i] - y0) / cell), ny - 1)
        c = cy * nx + cx
        cell_of[i] = c
        counts[c + 1] += 1
    cell_start = np.cumsum(counts)
    fill = cell_start[:-1].copy()
    cell_members = np.empty(n, dtype=np.int64)
    for i in range(n):
        c = cell_of[i]
        cell_members[fill[c]] = i
        fill[c] += 1
    return x0, y0, nx, ny, cell_of, cell_start, cell_members


def sort_order(x, y, cell):
    """Permutation that orders particles cell by cell (row-major), stable within a cell."""
    return cell_grid(x, y, cell)[6]


@njit(cache=True, parallel=True)
def _fill_capped(x, y, radius, nx, ny, cell_of, cell_start, cell_members, cap, buf, cnt):
    """One pass: up to ``cap`` neighbours of i into buf[i, :cap]; cnt[i] = the true count. ``buf``
    has one spare column, buf[:, cap], where the rejected candidates after a full row land."""
    n = x.size
    r2 = radius * radius
    for i in prange(n):
        xi = x[i]
        yi = y[i]
        c = cell_of[i]
        cx = c % nx
        cy = c // nx
        k = 0
        for dy in range(-1, 2):
            yy = cy + dy
            if yy < 0 or yy >= ny:
                continue
            for dx in range(-1, 2):
                xx = cx + dx
                if xx < 0 or xx >= nx:
                    continue
                cc = yy * nx + xx
                # without a branch per candidate (a third of them are taken, unpredictably): each
                # is written to the next free column, and only a taken one advances it; once the
                # row is full the writes pile up in the spare column (and past ``cap`` taken
                # ones the caller rescans anyway)
                for s in range(cell_start[cc], cell_start[cc + 1]):
                    j = cell_members[s]
                    ddx = xi - x[j]
                    ddy = yi - y[j]
                    take = (ddx * ddx + ddy * ddy < r2) and j != i
                    buf[i, min(k, cap)] = j
                    k += 1 if take else 0
        cnt[i] = k


@njit(cache=True, parallel=True)
def _compact(buf, start, nbr):
    for i in prange(buf.shape[0]):
        s = start[i]
        for k in range(start[i + 1] - s):
            nbr[s + k] = buf[i, k]


def neighbour_list(x, y, radius, cap=0):
    """CSR neighbour list: neighbours of i are ``nbr[start[i]:start[i+1]]`` (|x_ij| < radius).

    The candidates are scanned once into a fixed-width buffer of ``cap`` columns (an upper
    guess of the neighbour count, e.g. 1.5 x the last build's maximum) and compacted. The scan
    also returns the true counts, so when ``cap`` is too small (or 0: no guess) the scan is
    repeated once with the exact width. Indices are int32 unless there are more particles than
    int32 can index.
    """
    x = np.ascontiguousarray(x, dtype=np.float64)
    y = np.ascontiguousarray(y, dtype=np.float64)
    x0, y0, nx, ny, cell_of, cell_start, cell_members = cell_grid(x, y, radius)
    dtype = np.int32 if x.size < 2**31 - 1 else np.int64
    cnt = np.empty(x.size, dtype=np.int64)
    cap = max(int(cap), 1)
    buf = np.empty((x.size, cap + 1), dtype=dtype)
    _fill_capped(x, y, radius, nx, ny, cell_of, cell_start, cell_members, cap, buf, cnt)
    need = int(cnt.max()) if x.size else 0
    if need > cap:
        buf = np.empty((x.size, need + 1), dtype=dtype)
        _fill_capped(x, y, radius, nx, ny, cell_of, cell_start, cell_members, need, buf, cnt)
    start = np.zeros(x.size + 1, dtype=np.int64)
    np.cumsum(cnt, out=start[1:])
    nbr = np.empty(start[-1], dtype=dtype)
    _compact(buf, start, nbr)
    return start, nbr


@njit(cache=True, inline="always")
def _root(parent, a):
    """Union-find root of a, halving the path on the way."""
    while parent[a] != a:
        parent[a] = parent[parent[a]]
        a = parent[a]
    return a


@njit(cache=True)
def clusters(x, y, start, nbr, radius):
    """Connected pieces of the cloud: particles closer than ``radius`` belong to one piece.

    Union-find over the neighbour list (serial, so the labels do not depend on the thread
    count); returns (label, n_pieces) with pieces numbered in order of their lowest particle
    index.
    """
    n = x.size
    parent = np.arange(n)
    r2max = radius * radius
    for i in range(n):
        a = -1  # the root of i, found at its first pair and kept up to date (a union only lowers it)
        for k in range(start[i], start[i + 1]):
            j = nbr[k]
            if j <= i:
                continue
            dx = x[i] - x[j]
            dy = y[i] - y[j]
            if dx * dx + dy * dy >= r2max:
                continue
            if a < 0:
                a = _root(parent, i)
            b = _root(parent, j)
            if a != b:
                if a < b:
                    parent[b] = a
                else:
                    parent[a] = b
                    a = b
    label = np.empty(n, dtype=np.int64)
    n_pieces = 0
    for i in range(n):
        a = _root(parent, i)
        if a == i:
            label[i] = n_pieces
            n_pieces += 1
        else:
            label[i] = label[a]
    return label, n_pieces
