"""The CSF ablation study: what each surface-tension correction changes, measured on both scenes.

config/ablation.yaml runs the coalescence and the break-up scene at one N with every default
correction (`default`), with each switched off in turn (`no-<correction>`) and with none (`bare`:
paper Eq. 4 as it stands). ``table(energies, runs)`` reads one number per (variant, metric)
from their energy datasets and the break-up runs' snapshots, and says for each whether the
claim it stands for holds (CLAIMS). figures.ablation draws it; ``markdown`` writes it for
docs/reproduction.md.

Metrics (coalescence gaps in dE, break-up gaps in E_K(0); "window" as analysis.gap_window):
  coalescence  gap_contact  the gap opened at contact (analysis.contact_gap)
               gap_range    max - min of the gap from contact + 0.5 to the end (its drift)
               W_sigma_max  max W_sigma/dE (an exact CSF force has W_sigma <= dE)
               fragments    spray pieces (1-3 particles) at the last snapshot
               closure      max|E_tot - E_tot(0)|/dE
  break-up     thread       thinnest fluid column (dx) at the last snapshot before break-up
               gap_max      max |gap| before break-up
               t_breakup    first break-up: the earlier of the level set's (n_drops rises and
                            holds two snapshots) and the particles parting (a column of the
                            thread empty; analysis.thread_before_breakup)
               t_reconnect  first reconnection after it
               closure      max|E_tot - E_tot(0)|/E_K(0)
and, for both, whether the run completed (status, t_reached).
"""
from __future__ import annotations

import math

import numpy as np

from . import analysis

# the claims each metric stands for (docs/reproduction.md; issue targets): value -> holds?
THREAD_MAX_DX = 3.0  # the paper's thread thins to 2-3 dx before it breaks
GAP_BEFORE_BREAKUP = 0.05  # W_sigma within 5 % of E_K(0) of E_sigma0 - E_sigma until break-up
CLOSURE_MAX = 1e-3  # E_tot within 1e-3 of dE (E_K(0))
GAP_RANGE_MAX = 0.2  # the coalescence gap stays within +-0.1 dE of its value after contact
CLAIMS = {
    "gap_contact": ("gap opened at contact", "dE", lambda v: v > 0.0),
    "gap_range": ("gap range after contact", "dE", lambda v: v <= GAP_RANGE_MAX),
    "W_sigma_max": ("max W_sigma", "dE", lambda v: v <= 1.0),
    "fragments": ("spray pieces at the end", "1", lambda v: v == 0),
    "thread": ("thread before break-up", "dx", lambda v: v <= THREAD_MAX_DX),
    "gap_max": ("max |gap| before break-up", "E_K(0)", lambda v: v <= GAP_BEFORE_BREAKUP),
    "t_breakup": ("first break-up", "R/U_ref", lambda v: math.isfinite(v)),
    "t_reconnect": ("reconnection", "R/U_ref", lambda v: math.isfinite(v)),
    "closure": ("energy closure", "dE", lambda v: v <= CLOSURE_MAX),
}
METRICS = {"coalescence": ("gap_contact", "gap_range", "W_sigma_max", "fragments", "closure"),
           "oscillating-drop": ("thread", "gap_max", "t_breakup", "t_reconnect", "closure")}
EVENT_PERSIST = 2  # snapshots a change of n_drops must hold to count (figures.fig4 uses the same)

MODEL_CONSTANTS = ()  # the thresholds above judge results; they shape no run


def variants():
    """The ablation's variants: {name: csf_corrections}, the default set first."""
    from .options import DEFAULT_CSF

    out = {"default": list(DEFAULT_CSF)}
    out.update({f"no-{c}": [d for d in DEFAULT_CSF if d != c] for c in DEFAULT_CSF})
    out["bare"] = []
    return out


def _row(e, i):
    """The per-run values of row i of energy dataset e as a plain dict."""
    return {k: e[k].values[i] for k in ("status", "t_reached", "closure_error")}


def coalescence_metrics(e, i):
    """The coalescence metrics of run i (along N) of energy dataset e."""
    ts, gap = e["t_snap"].values, e["gap"].values[i]
    t0 = float(e["t0_N"].values[i]) if "t0_N" in e else float(e.attrs.get("t0", 0.0))
    g0, _ = analysis.contact_gap(ts, gap, t0)
    w = analysis.gap_window(ts, gap, None, "coalescence", t0)
    _, lo, hi = analysis.window_stats(ts, gap, w)
    ws = e["W_sigma"].values[i]
    de = float(e.attrs.get("dE", 1.0))
    frag = e["n_fragments"].values[i] if "n_fragments" in e else np.full(ts.size, np.nan)
    last = np.flatnonzero(np.isfinite(frag))
    return {"gap_contact": g0, "gap_range": hi - lo,
            "W_sigma_max": float(np.nanmax(ws)) / de if np.isfinite(ws).any() else math.nan,
            "fragments": float(frag[last[-1]]) if last.size else math.nan,
            "closure": float(e["closure_error"].values[i])}


def breakup_metrics(e, i, run=None):
    """The break-up metrics of run i of energy dataset e; the thread needs that run's snapshots."""
    ts, gap, nd = e["t_snap"].values, e["gap"].values[i], e["n_drops"].values[i]
    breaks, joins = analysis.topology_events(ts, nd, persist=EVENT_PERSIST)
    t_b = breaks[0] if breaks else math.nan
    t_r = next((t for t in joins if t > t_b), math.nan) if breaks else math.nan
    thread = math.nan
    if run is not None and breaks:  # the particles may part before the level set sees it
        t_b, thread = analysis.thread_before_breakup(run, t_b)
    w = analysis.gap_window(ts, gap, nd, "oscillating-drop") & (ts < t_b if breaks else True)
    g = np.abs(np.asarray(gap, float)[w])
    return {"thread": thread, "gap_max": float(g.max()) if g.size else math.nan, "t_breakup": t_b,
            "t_reconnect": t_r, "closure": float(e["closure_error"].values[i])}


def _key(ds):
    """What ties a run to its energy dataset: scene, scheme, corrections (the variant)."""
    return tuple(str(ds.attrs.get(k, "")) for k in ("case", "scheme", "csf_corrections"))


def table(energies, runs=()):
    """{scene: {variant: {metric: value, "status": ..., "t_reached": ...}}} over energy datasets
    (one per scene and variant) at their finest N; ``runs``: the break-up run datasets (matched
    to their energy dataset by scene, scheme and corrections) for the thread thickness."""
    by_variant = {(_key(r), int(r.attrs["N"])): r for r in runs}
    out = {}
    for e in energies:
        scene = e.attrs.get("scene", e.attrs.get("case"))
        variant = str(e.attrs.get("variant"))
        i = int(np.argmax(e["N"].values))
        N = int(e["N"].values[i])
        if scene == "coalescence":
            m = coalescence_metrics(e, i)
        else:
            m = breakup_metrics(e, i, by_variant.get((_key(e), N)))
        m.update(_row(e, i), N=N, csf_corrections=str(e.attrs.get("csf_corrections", "")))
        out.setdefault(scene, {})[variant] = m
    return out


def holds(metric, value):
    """Does the claim behind ``metric`` hold for ``value``? (NaN: not measured -> False)."""
    value = float(value)
    return math.isfinite(value) and bool(CLAIMS[metric][2](value))


def order(names):
    """Variant names in the ablation's order: default, each correction off, bare, then others."""
    ref = list(variants())
    return sorted(names, key=lambda n: (ref.index(n) if n in ref else len(ref), n))


def cell(metric, value):
    """The text of one table cell: a dash where nothing was measured (NaN)."""
    value = float(value)
    if math.isnan(value):
        return "–"
    return f"{value:.0f}" if metric == "fragments" else f"{value:.3g}"


def markdown(tab):
    """The table as markdown, one block per scene; a claim that fails is marked (x)."""
    lines = []
    for scene, rows in tab.items():
        metrics = METRICS.get(scene, ())
        lines.append(f"**{scene}** (N = {next(iter(rows.values()))['N']})\n")
        lines.append("| variant | " + " | ".join(f"{CLAIMS[m][0]} ({CLAIMS[m][1]})" for m in metrics) + " | status |")
        lines.append("|---" * (len(metrics) + 2) + "|")
        for v in order(rows):
            r = rows[v]
            cells = []
            for m in metrics:
                cells.append(cell(m, r[m]) + ("" if holds(m, r[m]) else " (x)"))
            st = r["status"] if r["status"] == "complete" else f"{r['status']} at t = {float(r['t_reached']):.3g}"
            lines.append(f"| {v} | " + " | ".join(cells) + f" | {st} |")
        lines.append("")
    lines.append("(x): the claim behind the column does not hold (thresholds in rhodsph.ablation.CLAIMS).")
    return "\n".join(lines) + "\n"


__all__ = ["variants", "table", "markdown", "cell", "holds", "CLAIMS", "METRICS"]
