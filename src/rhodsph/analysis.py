"""Reading the paper's claims off a run and its surface dataset: contact, break-up and
reconnection instants, the thread thickness before break-up, the physical energy caps.

Used by docs/reproduction.md (through benchmarks/claims.py) and by the tests of the scenes.
"""
from __future__ import annotations

import numpy as np


def first_touch(run, n_left):
    """First snapshot time at which particles of the two drops come within dx (or None)."""
    dx = float(run.attrs["dx"])
    for k in range(run.sizes["t_snap"]):
        x, y = run.x[k].values, run.y[k].values
        a = np.column_stack((x[:n_left], y[:n_left]))
        b = np.column_stack((x[n_left:], y[n_left:]))
        # only particles near the plane of contact can touch: keep the facing halves
        a = a[a[:, 0] > a[:, 0].max() - 2 * dx]
        b = b[b[:, 0] < b[:, 0].min() + 2 * dx]
        if a.size and b.size:
            d = np.hypot(a[:, None, 0] - b[None, :, 0], a[:, None, 1] - b[None, :, 1])
            if d.min() < dx:
                return float(run.t_snap[k])
    return None


# tensile clumping (the stability map): the tensile instability pulls particles together where
# the pressure is negative, and a scheme without a cure (plain) clumps without tripping a guard.
# Measured on the oscillating drop at N = 20: plain has 13 / 33 / 41 % of its particles within
# 0.5 dx of another at t = 0.5 / 1 / 2 (pairs on top of one another, p down to -3.4), rhod at most
# 4.5 % up to t = 6 (its closest pair 0.15 dx).
CLUMP_DISTANCE = 0.5  # in dx: a particle with a neighbour this close is in a clump
CLUMP_FRACTION = 0.1  # share of clumped particles above which a run has failed by clumping


def clumped_fraction(x, y, dx):
    """Share of the particles with another within CLUMP_DISTANCE dx."""
    from .neighbours import neighbour_list

    x = np.asarray(x, float)
    y = np.asarray(y, float)
    start, nbr = neighbour_list(x, y, CLUMP_DISTANCE * dx)
    return float(np.mean(np.diff(start) > 0)) if x.size else 0.0


CONTACT_GAP_DELAY = 0.5  # R/U_ref after contact: the bridge has formed, the jets are pulled back


def contact_gap(t_snap, gap, t0, delay=CONTACT_GAP_DELAY):
    """(gap opened at contact, time it is read at): the W_sigma gap at the first snapshot at least
    ``delay`` after contact t0, less the gap at the last snapshot before contact (0 if none).
    The one definition of the coalescence's "gap at contact" (Fig. 2 and docs/reproduction.md);
    (NaN, NaN) when no finite snapshot lies that late."""
    ts, g = np.asarray(t_snap, float), np.asarray(gap, float)
    ok = np.isfinite(ts) & np.isfinite(g)
    ts, g = ts[ok], g[ok]
    after = np.flatnonzero(ts >= t0 + delay - 1e-9)
    if not after.size:
        return float("nan"), float("nan")
    # a snapshot at contact (t = t0 to round-off: t_end k/snapshots can land one ulp either side)
    # counts as at contact, not before it
    before = g[ts < t0 - 1e-9 * max(1.0, abs(t0))]
    k = after[0]
    return float(g[k] - (before[-1] if before.size else 0.0)), float(ts[k])


def gap_window(t_snap, gap, n_drops, scene, t0=None, delay=CONTACT_GAP_DELAY):
    """The snapshots over which the W_sigma gap is compared across N (bool mask over t_snap):
    for the coalescence from contact + ``delay`` on (the gap should stay what contact opened),
    for the other scenes the snapshots before the first break-up (the gap should stay ~0:
    a break-up creates surface that no CSF work paid for). Only finite gaps count."""
    ts, g = np.asarray(t_snap, float), np.asarray(gap, float)
    ok = np.isfinite(ts) & np.isfinite(g)
    if scene == "coalescence":
        return ok & (ts >= (0.0 if t0 is None else t0) + delay - 1e-9)
    n = np.asarray(n_drops, float)
    split = np.flatnonzero(np.isfinite(n) & (n > 1))
    if split.size:
        ok &= ts < ts[split[0]]
    return ok


def window_stats(t_snap, gap, mask):
    """(mean, min, max) of the gap over a window (NaN where it holds no snapshot)."""
    g = np.asarray(gap, float)[np.asarray(mask, bool)]
    if not g.size:
        return float("nan"), float("nan"), float("nan")
    return float(g.mean()), float(g.min()), float(g.max())


def monotone_tail(N, err):
    """Indices (into N, sorted by N) of the longest run of resolutions, ending at the finest,
    over which |err| falls strictly: the only points an observed order is fitted to. Fewer
    than two indices means there is no order to fit."""
    N = np.asarray(N, float)
    e = np.abs(np.asarray(err, float))
    order = np.argsort(N)
    keep = [k for k in order if np.isfinite(e[k]) and e[k] > 0]
    if not keep:
        return []
    tail = [keep[-1]]
    for k in reversed(keep[:-1]):
        if e[k] > e[tail[0]]:
            tail.insert(0, k)
        else:
            break
    return tail


def topology_events(t_snap, n_drops, persist=1):
    """(break-up times, reconnection times): the snapshots where the number of drops rises or
    falls and then holds for at least ``persist`` snapshots (persist=2 ignores one-snapshot
    flickers of a thread or a satellite at the edge of detection). NaN rows are left out."""
    t_snap = np.asarray(t_snap, float)
    n = np.asarray(n_drops, float)
    ok = np.isfinite(n) & np.isfinite(t_snap)
    t_snap, n = t_snap[ok], n[ok]
    breaks, joins = [], []
    if n.size == 0:
        return breaks, joins
    current = n[0]
    for i in range(1, n.size):
        if n[i] == current:
            continue
        window = n[i:i + persist]
        if np.all(window == n[i]) and (window.size == persist or i + window.size == n.size):
            (breaks if n[i] > current else joins).append(float(t_snap[i]))
            current = n[i]
    return breaks, joins


def drop_events(surface):
    """(break-ups, reconnections): snapshot times where n_drops rises / falls."""
    n = surface["n_drops"].values.astype(int)
    t = surface["t_snap"].values
    ups = [float(t[k]) for k in range(1, n.size) if n[k] > n[k - 1]]
    downs = [float(t[k]) for k in range(1, n.size) if n[k] < n[k - 1]]
    return ups, downs


def thread_thickness(x, y, dx, x_min=None, x_max=None):
    """Thinnest vertical extent of the fluid between x_min and x_max, in units of dx.

    The fluid is sliced in columns of width dx; a column's thickness is the extent of its
    particles plus dx (each particle stands for a cell). Columns with no particle are a break
    (thickness 0). By default the slice spans the middle half of the cloud's x-extent, where the
    thread of the oscillating drop lies.
    """
    x0, x1 = float(np.min(x)), float(np.max(x))
    if x_min is None:
        x_min, x_max = x0 + 0.25 * (x1 - x0), x1 - 0.25 * (x1 - x0)
    edges = np.arange(x_min, x_max + 0.5 * dx, dx)
    idx = np.digitize(x, edges) - 1
    sel = (idx >= 0) & (idx < edges.size - 1)
    lo = np.full(edges.size - 1, np.inf)
    hi = np.full(edges.size - 1, -np.inf)
    np.minimum.at(lo, idx[sel], y[sel])
    np.maximum.at(hi, idx[sel], y[sel])
    thick = np.where(np.isfinite(lo), hi - lo + dx, 0.0)
    return float(thick.min()) / dx if thick.size else 0.0


def particles_part(run, t_max):
    """The snapshot time <= t_max from which on the particles stay parted up to t_max: the start
    of the unbroken run of snapshots with a column dx wide across the thread that holds no
    particle (thread_thickness == 0) that reaches the last snapshot <= t_max; None if that
    snapshot has no empty column. The particles part before the level set sees two contours
    (each particle's surface lies dx/2 out, so a one-column gap still reads closed). An empty
    column that fills again is no break: at the drop's largest elongation the neck's lattice is
    stretched along x, and a dx-wide column can fall between two columns of particles of a neck
    many dx thick (docs/reproduction.md, the note under the oscillating-drop table)."""
    dx = float(run.attrs["dx"])
    ts = run["t_snap"].values
    start = None
    for k in range(ts.size):
        if ts[k] > t_max:
            break
        x, y = run["x"].values[k], run["y"].values[k]
        parted = bool(np.all(np.isfinite(x))) and thread_thickness(x, y, dx) == 0.0
        if not parted:
            start = None
        elif start is None:
            start = float(ts[k])
    return start


def thread_before_breakup(run, t_break):
    """(instant of break-up, thinnest thread column in dx on the last snapshot before it): the
    break-up is the earlier of ``t_break`` (the level set's) and the instant the particles part
    (particles_part); (t, NaN) without a snapshot before it."""
    t_part = particles_part(run, t_break)
    t_b = min(t_break, t_part) if t_part is not None else t_break
    ts = run["t_snap"].values
    k = int(np.searchsorted(ts, t_b - 1e-9)) - 1
    if k < 0:
        return t_b, float("nan")
    return t_b, thread_thickness(run["x"].values[k], run["y"].values[k], float(run.attrs["dx"]))


def energy_cap(run, extra):
    """max over t > 0.1 of E_K(t) - (E_K(0) + extra): <= 0 when no energy is injected."""
    t = run["t"].values
    ek = run["E_K"].values
    return float(np.max(ek[t > 0.1]) - (ek[0] + extra)) if np.any(t > 0.1) else float("nan")
