"""The figures of the study, drawn from the datasets of :mod:`rhodsph.datasets`.

``draw(name, inputs, output, **options)`` is what ``rhodsph figure NAME INPUT... -o out.png`` and
the Snakemake figure rule call; ``NAMES`` lists the figures. Names:

- ``fig1``: coalescing drops, early stages [paper Fig. 1]: particles coloured by |u| at the
  snapshots nearest to (t - t0) U_ref/R = FIG1_INSTANTS (the contact-line jets). Input: the
  coalescence run dataset; option ``instants``.
- ``fig2``: coalescence energy balance [paper Fig. 2]: (E_sigma - E_sigma0)/dE from the level set
  shifted upward by the gap opened at contact (``analysis.contact_gap``: read at the first
  snapshot at least 0.5 R/U_ref after contact, the number docs/reproduction.md gives), E_K/dE,
  Q_diss/dE, E_tot/dE and, where it exceeds 1 % of dE, -W_corr/dE against (t - t0) U_ref/R. Inputs: an energy dataset (or a run and
  its surface dataset); option ``N`` (default: the finest complete run).
- ``fig4``: oscillating drop [paper Figs. 3-4]: E_K, E_C, Q_diss, W_sigma and the level-set
  E_sigma0 - E_sigma against t omega2/(2 pi), break-up and reconnection (changes of n_drops)
  marked, and particle snapshots at those instants coloured by pressure. Inputs: an energy
  dataset (or a surface dataset) and the run dataset holding the snapshots; option ``N``.
- ``convergence``: |gap| against N at chosen instants, at the end and as its mean over the
  comparison window (coalescence: from contact + 0.5 on; other scenes: before the first
  break-up; analysis.gap_window) with the window's scatter as an error bar, and below the range
  of the gap over that window; log axes, the observed order p of |gap| ~ N^-p fitted only over
  the resolutions where the value falls with N. Inputs: energy datasets; option ``instants``
  {case label: [t, ...]}.
- ``speed-accuracy``: error against cost (option ``cost``: particle-steps or wall time), one
  line per scheme over N: a panel per analytic reference of the validation study
  (rhodsph.validation: elliptical drop, capillary oscillation, static drop), then the paper
  scenes' energy closure max|E_tot - E_tot(0)|/dE and the final |gap| where theory says it is
  zero (not the coalescence, whose gap is the trapped surface); the cheapest setting within
  ``tolerance`` per panel. Inputs: validation datasets and/or energy datasets, and optionally the
  results of ``benchmarks/vs_pysph.py`` (its JSON file, :func:`read_vs_pysph`): then a panel of
  the elliptical drop run by rhodsph and by PySPH side by side, error against wall time (after
  compile; never particle-steps: a PySPH step is 2 evaluations, a rhodsph step 4 RK stages).
- ``stability``: scheme x N x c0 x cfl, stable or unstable with the reason. Input: a stability
  dataset.
- ``ablation``: the CSF ablation (rhodsph.ablation): per scene a table of variants (each
  correction off in turn, bare Eq. 4) against the metrics of the claims, coloured by whether
  each holds. Inputs: the variants' energy datasets and the break-up runs (thread thickness).
  Its own target (``ablation``), not part of ``figures`` (STUDY).

An unstable run is drawn up to its last good state and labelled; NaN values are never drawn.
``energy_dataset`` and ``stability_dataset`` here take file paths (the documented interface);
the variables of both datasets are described in :mod:`rhodsph.datasets`.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from . import analysis, datasets
from . import options as _options
from .errors import InputError, MissingInputError
from .io import read

# the documented path-taking builders (interface.md): the datasets themselves are built by
# rhodsph.datasets, from datasets in memory
energy_dataset = datasets.energy_dataset_from_files
stability_dataset = datasets.stability_dataset_from_files


# ---------------------------------------------------------------------------------------------
# drawing helpers
# ---------------------------------------------------------------------------------------------
def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _line(ax, x, y, *args, **kw):
    """Plot only the finite points (an unstable run stops where its data stop)."""
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    ok = np.isfinite(x) & np.isfinite(y)
    if not ok.any():
        return None
    return ax.plot(x[ok], y[ok], *args, **kw)


def _log_axes(ax, xticks=None):
    """Log-log axes with plain x tick labels: the given values (N = 16, 24, 32), or 1-2-5 steps
    (wall times), never the cluttered 2x10^0 minor labels."""
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.xaxis.set_minor_formatter(NullFormatter())
    if xticks is not None:
        ax.set_xticks(sorted(set(int(v) for v in xticks)))
    else:
        ax.xaxis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
    ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    ax.grid(alpha=0.3, which="both")


def _save(fig, output):
    outs = [output] if isinstance(output, (str, Path)) else list(output)
    for out in outs:
        Path(out).parent.mkdir(parents=True, exist_ok=True)
        # no creation date in the PDF: the same datasets give the same bytes (PNG carries none)
        meta = {"CreationDate": None} if str(out).lower().endswith(".pdf") else None
        fig.savefig(out, dpi=150, bbox_inches="tight", metadata=meta)
    _plt().close(fig)
    return outs


def _classify(paths):
    """Split input files into energy, surface, run and stability datasets by their content (and
    the JSON results of benchmarks/vs_pysph.py by their suffix)."""
    found = {"energy": [], "surface": [], "run": [], "stability": [], "validation": [], "vs_pysph": []}
    for p in paths:
        if str(p).lower().endswith(".json"):
            found["vs_pysph"].append(read_vs_pysph(p))
            continue
        ds = read(p)
        if "validation_reference" in ds.attrs and "N" in ds.dims:
            found["validation"].append(ds)
        elif "stable" in ds:
            found["stability"].append(ds)
        elif "N" in ds.dims:
            found["energy"].append(ds)
        elif "L_F" in ds:
            found["surface"].append(ds)
        elif "E_tot" in ds:
            found["run"].append(ds)
        else:
            raise InputError(f"{p}: not a run, surface, energy or stability dataset")
    return found


def _need(found, kind, name):
    if not found[kind]:
        raise InputError(f"figure {name} needs a{'n' if kind[0] in 'ae' else ''} {kind} dataset among its inputs")
    return found[kind]


def _pick_N(energy, N=None):
    if N is not None:
        if int(N) not in energy["N"].values:
            raise InputError(f"N = {N} is not in the energy dataset (it has N = {list(energy['N'].values)})")
        return int(N)
    complete = [int(n) for n, s in zip(energy["N"].values, energy["status"].values) if s == "complete"]
    return max(complete) if complete else int(energy["N"].values.max())


def _energy_from(found, name):
    """The energy dataset of the inputs, or one made from a run and its surface dataset."""
    if found["energy"]:
        return found["energy"][0]
    run = _need(found, "run", name)[0]
    surf = _need(found, "surface", name)[0]
    return datasets.energy_dataset([run], [surf])


def _status_note(e):
    if str(e["status"].values) == "complete":
        return ""
    reason = str(e["status_reason"].values)
    return f" — UNSTABLE at t = {float(e['t_reached']):.3g}: {_short_reason(reason)}"


def _short_reason(reason):
    text = reason.split(" at t =")[0].strip() or "unstable"
    return text if len(text) <= 40 else text[:37] + "..."


# the stability map's one-word labels of the guard messages (rhodsph.solver.check, and the energy
# guard of rhodsph.simulate)
REASON_TAGS = (("density", "density"), ("non-finite", "non-finite"), ("no neighbours", "lone particle"),
               ("tensile clumping", "tensile"), ("E_tot moved", "energy"))


def _reason_tag(reason):
    for key, tag in REASON_TAGS:
        if key in reason:
            return tag
    return (reason.split()[0] if reason.split() else "unstable")[:12]


def _t0(e):
    return float(e["t0_N"]) if "t0_N" in e else float(e.attrs.get("t0", 0.0))


# ---------------------------------------------------------------------------------------------
# Fig. 1: coalescence, early stages
# ---------------------------------------------------------------------------------------------
# (t - t0) U_ref/R of the panels: the paper shows the early stages without their instants; the
# contact-line jets form within ~0.1 R/U_ref of contact and the bridge has spread to ~R by ~1.5
FIG1_INSTANTS = (0.05, 0.15, 0.3, 0.6, 1.0, 1.5)
FIG1_SPEED_PERCENTILE = 99.5  # top of the colour scale: a few spray particles do not set it


def fig1(inputs, output, instants=FIG1_INSTANTS):
    """Particles coloured by |u| at the snapshots nearest to ``instants`` ((t - t0) U_ref/R)."""
    found = _classify(inputs)
    runs = [r for r in _need(found, "run", "fig1") if "x" in r]
    if not runs:
        raise InputError("figure fig1 needs a run dataset with particle snapshots")
    if isinstance(instants, (str, bytes)) or not hasattr(instants, "__len__") or not len(instants) or \
            not all(isinstance(t, (int, float)) and not isinstance(t, bool) and math.isfinite(t) for t in instants):
        raise InputError(f"instants must be a non-empty list of times (t - t0) U_ref/R, got {instants!r}")
    run = runs[0]
    a = run.attrs
    t0, U = float(a.get("t0", 0.0)), float(a.get("U_ref", 1.0))
    ts = (np.asarray(run["t_snap"].values, float) - t0) * U
    picks = []
    for t in instants:
        k = int(np.argmin(np.abs(ts - float(t))))
        if k not in picks:
            picks.append(k)
    speed = np.hypot(run["u"].values[picks], run["v"].values[picks])
    finite = np.isfinite(speed)
    vmax = float(np.percentile(speed[finite], FIG1_SPEED_PERCENTILE)) if finite.any() else 1.0
    # one frame for every panel: the two drops at least, the merged drop as it stretches in y
    xs, ys = run["x"].values[picks], run["y"].values[picks]
    good = np.isfinite(xs) & np.isfinite(ys)
    limx = max(2.25, 1.08 * float(np.percentile(np.abs(xs[good]), 99.5))) if good.any() else 2.25
    limy = max(1.35, 1.08 * float(np.percentile(np.abs(ys[good]), 99.5))) if good.any() else 1.35
    plt = _plt()
    ncol = min(3, len(picks))
    nrow = int(math.ceil(len(picks) / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(4.6 * ncol, (4.2 * limy / limx + 0.6) * nrow + 0.4),
                             squeeze=False, constrained_layout=True)
    size = max(0.3, 1.2e4 / max(1, run.sizes["particle"]))
    sc = None
    for ax, k, sp in zip(axes.ravel(), picks, speed):
        x, y = run["x"].values[k], run["y"].values[k]
        good = np.isfinite(x) & np.isfinite(y) & np.isfinite(sp)
        sc = ax.scatter(x[good], y[good], c=sp[good], s=size, cmap="turbo", vmin=0.0, vmax=vmax, linewidths=0)
        ax.set_aspect("equal")
        ax.set_xlim(-limx, limx)
        ax.set_ylim(-limy, limy)
        ax.set_title(r"$(t-t_0)\,U_{ref}/R$" + f" = {ts[k]:.2f}", fontsize=9)
        ax.set_xlabel("x / R", fontsize=8)
        ax.set_ylabel("y / R", fontsize=8)
        ax.tick_params(labelsize=7)
    for ax in axes.ravel()[len(picks):]:
        ax.set_visible(False)
    if sc is not None:
        cb = fig.colorbar(sc, ax=axes.ravel().tolist(), shrink=0.85, pad=0.01)
        cb.set_label(r"$|\mathbf{u}|/U_{ref}$")
    fig.suptitle(f"Coalescing drops, early stages: N = {a.get('N')}, Re = {a.get('Re', math.nan):.4g}, "
                 f"We = {a.get('We', math.nan):.4g}, {a.get('scheme', '')}" + _run_status_note(run), fontsize=10)
    outs = _save(fig, output)
    return {"outputs": outs, "N": int(a.get("N", 0)), "times": [float(ts[k]) for k in picks], "vmax": vmax}


def _run_status_note(run):
    if str(run.attrs.get("status", "complete")) == "complete":
        return ""
    return f" — UNSTABLE at t = {float(run['t_snap'].values[-1]):.3g}: {_short_reason(str(run.attrs.get('status_reason', '')))}"


# ---------------------------------------------------------------------------------------------
# Fig. 2: coalescence energy balance
# ---------------------------------------------------------------------------------------------
def _one_run(inputs, name, N):
    """(classified inputs, energy dataset, chosen N, its row, attributes) of fig2 and fig4."""
    found = _classify(inputs)
    energy = _energy_from(found, name)
    N = _pick_N(energy, N)
    return found, energy, N, energy.sel(N=N), energy.attrs


def fig2(inputs, output, N=None):
    _, energy, N, e, a = _one_run(inputs, "fig2", N)
    dE = float(a["dE"])
    U, R = float(a.get("U_ref", 1.0)), 1.0
    t0 = _t0(e)
    xt = (e["t"].values - t0) * U / R
    xs = (e["t_snap"].values - t0) * U / R
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7.5, 4.8))
    _line(ax, xt, -e["W_sigma"].values / dE, "-", color="C0", lw=1.8, label=r"$-\mathcal{W}_\sigma/\Delta\mathcal{E}$ (CSF work)")
    _draw_w_corr(ax, xt, e, dE, sign=-1.0)
    # level-set surface energy, shifted by the gap opened at contact (analysis.contact_gap)
    Es = e["E_sigma"].values
    ok = np.isfinite(Es) & np.isfinite(xs)
    gap = t_gap = math.nan
    if ok.any():
        es0 = Es[ok][0]
        rel = (Es - es0) / dE
        gap, t_gap = analysis.contact_gap(e["t_snap"].values, e["gap"].values, t0)
        if np.isfinite(gap):
            k = int(np.flatnonzero(np.isclose(e["t_snap"].values, t_gap))[0])
            wk = np.interp(e["t_snap"].values[k], e["t"].values, e["W_sigma"].values) / dE
            _line(ax, xs, rel, ":", color="C1", lw=1.0, alpha=0.7,
                  label=r"$(\mathcal{E}_\sigma-\mathcal{E}_{\sigma0})/\Delta\mathcal{E}$ (level set, unshifted)")
            _line(ax, xs, rel + gap, "o-", color="C1", ms=3.5, lw=1.4,
                  label=r"$(\mathcal{E}_\sigma-\mathcal{E}_{\sigma0})/\Delta\mathcal{E}$ + gap (level set)")
            ax.annotate("", xy=(xs[k], rel[k] + gap), xytext=(xs[k], rel[k]),
                        arrowprops=dict(arrowstyle="<->", color="k", lw=1.0))
            ax.text(xs[k] + 0.08, rel[k] + 0.5 * gap,
                    f"gap opened at contact {gap:+.3f}\n(read at $(t-t_0)U_{{ref}}/R$ = {xs[k]:.2f})",
                    fontsize=8.5, va="center")
            # the same, spray left out (pieces under the level set's minimum drop area)
            Ed = e["E_sigma_drops"].values if "E_sigma_drops" in e else np.full_like(Es, np.nan)
            if np.isfinite(Ed[k]) and np.isfinite(Ed[ok][0]):
                reld = (Ed - Ed[ok][0]) / dE
                _line(ax, xs, reld - reld[k] - wk, "s--", color="C4", ms=2.5, lw=1.0,
                      label=r"same, resolved drops only (spray left out)")
        else:
            _line(ax, xs, rel, "o-", color="C1", ms=3.5,
                  label=r"$(\mathcal{E}_\sigma-\mathcal{E}_{\sigma0})/\Delta\mathcal{E}$ (level set; no snapshot after contact)")
    _line(ax, xt, e["E_K"].values / dE, "-", color="C2", lw=1.5, label=r"$\mathcal{E}_K/\Delta\mathcal{E}$")
    _line(ax, xt, e["Q_diss"].values / dE, "-", color="C3", lw=1.5, label=r"$Q_{diss}/\Delta\mathcal{E}$")
    _line(ax, xt, e["E_tot"].values / dE, "--", color="k", lw=1.2, label=r"$\mathcal{E}_{tot}/\Delta\mathcal{E}$")
    ax.axvline(0.0, color="0.6", lw=0.8, ls="-.")
    ax.text(0.0, 1.01, "contact", transform=ax.get_xaxis_transform(), color="0.4", fontsize=8, ha="center",
            va="bottom")
    ax.set_xlabel(r"$(t - t_0)\,U_{ref}/R$")
    ax.set_ylabel(r"energy / $\Delta\mathcal{E}$  (1)")
    ax.set_title(f"Coalescence energy balance: N = {N}, Re = {a.get('Re', math.nan):.4g}, "
                 f"We = {a.get('We', math.nan):.4g}, {a.get('variant', a.get('scheme', ''))}{_status_note(e)}",
                 fontsize=10, pad=14)  # room for the "contact" label above the axes
    ax.grid(alpha=0.3)
    # beside the axes: nothing of the curves or the labels is hidden behind it
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    outs = _save(fig, output)
    return {"outputs": outs, "N": N, "gap": gap, "t_gap": t_gap}


W_CORR_SHOWN = 0.01  # fraction of dE above which W_corr is drawn (below it, it is noise on the budget)


def _draw_w_corr(ax, x, e, dE, sign=1.0):
    """Draw sign*W_corr/dE (the work of the forces added to the CSF force: strand pull,
    net-force removal and the opt-in balanced force) where its magnitude reaches W_CORR_SHOWN;
    returns max|W_corr|/dE."""
    if "W_corr" not in e:
        return math.nan
    w = np.asarray(e["W_corr"].values, float) / dE
    big = float(np.nanmax(np.abs(w))) if np.isfinite(w).any() else math.nan
    if np.isfinite(big) and big >= W_CORR_SHOWN:
        label = (r"$-\mathcal{W}_{corr}$" if sign < 0 else r"$\mathcal{W}_{corr}$") + " (strand pull, net-force removal, balanced)"
        _line(ax, x, sign * w, "-.", color="C5", lw=1.2, label=label)
    return big


# ---------------------------------------------------------------------------------------------
# Fig. 4: oscillating drop, energies and snapshots
# ---------------------------------------------------------------------------------------------
topology_events = analysis.topology_events  # re-exported: part of this module's interface


def fig4(inputs, output, N=None, persist=2):
    found, energy, N, e, a = _one_run(inputs, "fig4", N)
    runs = [r for r in found["run"] if int(r.attrs["N"]) == N and "x" in r]
    run = runs[0] if runs else None
    omega = float(a.get("omega2", 2 * math.pi))
    scale = omega / (2 * math.pi)
    dE = float(a.get("dE", 1.0))
    plt = _plt()
    shown = _snapshot_frames(run) if run is not None else None
    # the snapshot rows as tall as their frames (equal aspect): no blank band between them
    row = 4.3 * (shown["limy"] / shown["limx"] if shown else 0.6)
    fig = plt.figure(figsize=(10, 4.2 + 2 * row + 1.2))
    gs = fig.add_gridspec(3, 2, height_ratios=[3.4, row, row], hspace=0.32, wspace=0.06)
    ax = fig.add_subplot(gs[0, :])
    tt = e["t"].values * scale
    ts = e["t_snap"].values * scale
    _line(ax, tt, e["E_K"].values / dE, "-", color="C2", label=r"$\mathcal{E}_K$")
    _line(ax, tt, e["E_C"].values / dE, "-", color="C4", label=r"$\mathcal{E}_C$")
    _line(ax, tt, e["Q_diss"].values / dE, "-", color="C3", label=r"$Q_{diss}$")
    _line(ax, tt, e["W_sigma"].values / dE, "-", color="C0", label=r"$\mathcal{W}_\sigma$ (CSF work)")
    _draw_w_corr(ax, tt, e, dE)
    Es = e["E_sigma"].values
    ok = np.isfinite(Es)
    if ok.any():
        _line(ax, ts, (Es[ok][0] - Es) / dE, "o", color="C1", ms=3,
              label=r"$\mathcal{E}_{\sigma0}-\mathcal{E}_\sigma$ (level set; $=\mathcal{W}_\sigma$ in theory)")
    breaks, joins = topology_events(e["t_snap"].values, e["n_drops"].values, persist=persist)
    panels = [("a", float(e["t_snap"].values[0]))]
    if breaks:
        before = ok & (e["t_snap"].values < breaks[0])
        if before.any():
            panels.append(("b", float(e["t_snap"].values[before][np.argmax(Es[before])])))
        panels.append(("c", breaks[0]))
        later = [t for t in joins if t > breaks[0]]
        if later:
            panels.append(("d", later[0]))
    else:
        if ok.any():
            panels.append(("b", float(e["t_snap"].values[ok][np.argmax(Es[ok])])))
    finite_t = e["t_snap"].values[np.isfinite(e["n_drops"].values)]
    if len(panels) < 4 and finite_t.size:
        panels.append(("d" if breaks else "c", float(finite_t[-1])))
    first_join = next((t for t in joins if breaks and t > breaks[0]), None)
    for k, tb in enumerate(breaks):
        ax.axvline(tb * scale, color="C3", ls="--", lw=1.6 if k == 0 else 0.6, alpha=1.0 if k == 0 else 0.5,
                   label="break-up (n_drops rises)" if k == 0 else None)
    for k, tj in enumerate(joins):
        main = tj == first_join
        ax.axvline(tj * scale, color="C0", ls="--", lw=1.6 if main else 0.6, alpha=1.0 if main else 0.5,
                   label="reconnection (n_drops falls)" if k == 0 else None)
    _panel_letters(ax, [(letter, tp * scale) for letter, tp in panels[:4]])
    ax.set_xlabel(r"$t\,\omega_2/(2\pi)$")
    ax.set_ylabel(r"energy / $\mathcal{E}_K(0)$  (1)")
    ax.set_title(f"Oscillating drop: N = {N}, Re = {a.get('Re', math.nan):.4g}, We = {a.get('We', math.nan):.4g}, "
                 f"{a.get('variant', a.get('scheme', ''))}{_status_note(e)}", fontsize=10, pad=14)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7.5, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    if run is not None:
        _snapshots(fig, gs, run, panels[:4], scale, shown)
    else:
        ax.text(0.5, -0.3, "no run dataset given: particle snapshots left out", transform=ax.transAxes,
                ha="center")
    outs = _save(fig, output)
    return {"outputs": outs, "N": N, "break_up": breaks, "reconnection": joins,
            "panels": [(p, t) for p, t in panels[:4]]}


def _panel_letters(ax, marks):
    """Letters of the snapshot panels above the axes at their times; letters closer than 4 % of
    the x range are pushed apart sideways so that they never overlap."""
    lo, hi = ax.get_xlim()
    min_gap = 0.04 * (hi - lo)
    prev = None
    for letter, x in sorted(marks, key=lambda m: m[1]):
        shift = 0.0
        if prev is not None and x - prev < min_gap:
            shift = 7.0  # points
        ax.annotate(letter, xy=(x, 1.0), xycoords=("data", "axes fraction"), xytext=(shift, 1.5),
                    textcoords="offset points", ha="left" if shift else "center", va="bottom",
                    fontsize=10, fontweight="bold")
        if shift:
            ax.plot([x, x], [0.985, 1.0], color="k", lw=0.8, transform=ax.get_xaxis_transform(), clip_on=False)
        prev = x


def _snapshot_frames(run):
    """The common frame of the snapshot panels: robust limits (99th percentile of |x|, |y| per
    snapshot, so a few ejected particles do not zoom out) over every good snapshot of the run,
    known before the layout is made."""
    x, y = run["x"].values, run["y"].values
    good = np.all(np.isfinite(x) & np.isfinite(y), axis=1)
    if not good.any():
        return {"limx": 1.5, "limy": 1.5}
    limx = 1.15 * float(np.max(np.percentile(np.abs(x[good]), 99.0, axis=1)))
    limy = 1.15 * float(np.max(np.percentile(np.abs(y[good]), 99.0, axis=1)))
    limy = min(limy, max(limx, 1.2))  # mode 2 stretches along x; spray must not set the frame
    return {"limx": limx, "limy": limy}


def _snapshots(fig, gs, run, panels, scale, frame):
    t_snap = run["t_snap"].values
    p_all = run["p"].values
    finite = np.isfinite(p_all)
    vmin, vmax = (np.percentile(p_all[finite], [1, 99]) if finite.any() else (0.0, 1.0))
    shown = []
    for letter, tp in panels:
        k = int(np.argmin(np.abs(t_snap - tp)))
        x, y, p = run["x"].values[k], run["y"].values[k], p_all[k]
        good = np.isfinite(x) & np.isfinite(y) & np.isfinite(p)
        shown.append((letter, k, x[good], y[good], p[good]))
    limx, limy = frame["limx"], frame["limy"]
    sc = None
    size = max(0.3, 8.0e3 / max(1, run.sizes["particle"]))
    for j, (letter, k, x, y, p) in enumerate(shown):
        ax = fig.add_subplot(gs[1 + j // 2, j % 2])  # 2 x 2 panels as in the paper's Fig. 3
        sc = ax.scatter(x, y, c=p, s=size, cmap="viridis", vmin=vmin, vmax=vmax, linewidths=0)
        ax.set_aspect("equal")
        ax.set_xlim(-limx, limx)
        ax.set_ylim(-limy, limy)
        ax.set_title(f"({letter}) " + r"$t\omega_2/2\pi$" + f" = {t_snap[k] * scale:.2f}", fontsize=9)
        ax.set_xlabel("x / R")
        if j % 2 == 0:
            ax.set_ylabel("y / R")
        else:
            ax.set_yticklabels([])
    if sc is not None:
        cb = fig.colorbar(sc, ax=fig.axes[1:], shrink=0.8, pad=0.01)
        cb.set_label(r"pressure $p/(\rho_0 U_{ref}^2)$")


# ---------------------------------------------------------------------------------------------
# convergence of the W_sigma gap
# ---------------------------------------------------------------------------------------------
def observed_order(N, err):
    """p of err ~ C N^-p by least squares on log-log over the points where |err| falls strictly
    with N up to the finest (analysis.monotone_tail; NaN where fewer than two do): an order
    fitted across a rise would describe no convergence at all."""
    N = np.asarray(N, float)
    err = np.abs(np.asarray(err, float))
    tail = analysis.monotone_tail(N, err)
    if len(tail) < 2:
        return math.nan
    slope = np.polyfit(np.log(N[tail]), np.log(err[tail]), 1)[0]
    return float(-slope)


def _gap_at(e, t):
    """The gap of every N at the snapshot nearest to t (NaN where that run had not reached t)."""
    ts = e["t_snap"].values
    k = int(np.argmin(np.abs(ts - t)))
    return e["gap"].values[:, k], float(ts[k])


def _gap_windows(e):
    """Per N: (mean, min, max) of the gap over its comparison window (analysis.gap_window)."""
    scene = e.attrs.get("scene", e.attrs.get("case"))
    t0 = e["t0_N"].values if "t0_N" in e else np.full(e.sizes["N"], float(e.attrs.get("t0", 0.0)))
    nd = e["n_drops"].values if "n_drops" in e else np.ones(e["gap"].shape)
    stats = [analysis.window_stats(e["t_snap"].values, e["gap"].values[i],
                                   analysis.gap_window(e["t_snap"].values, e["gap"].values[i], nd[i], scene, t0[i]))
             for i in range(e.sizes["N"])]
    return np.array(stats, float).reshape(-1, 3)


def _by_label(energies):
    out = {}
    for e in energies:
        out.setdefault(e.attrs.get("label", e.attrs.get("case")), []).append(e)
    return out


def _order_label(name, p, N, err):
    """Legend entry: the observed order and the resolutions it was fitted over."""
    if not np.isfinite(p):
        return f"{name}: not falling, no order"
    tail = analysis.monotone_tail(N, err)
    return f"{name}: p = {p:.2f} (N = {int(N[tail[0]])}-{int(N[tail[-1]])})"


def convergence(inputs, output, instants=None):
    """Top row: |gap| against N at the chosen instants, at the end, and its mean over the
    comparison window with the window's scatter (half its range) as an error bar. Bottom row:
    that range, max - min of the gap over the window: the drift the paper's claim says falls
    with N. Orders only over the points where the value falls with N (observed_order)."""
    found = _classify(inputs)
    groups = _by_label(_need(found, "energy", "convergence"))
    instants = instants or {}
    plt = _plt()
    fig, axes = plt.subplots(2, len(groups), figsize=(5.6 * len(groups), 8.4), squeeze=False)
    orders = {}
    markers = "osd^v<>"
    for col, (label, es) in enumerate(groups.items()):
        ax, ax_r = axes[0, col], axes[1, col]
        scene = es[0].attrs.get("scene", label)
        for iv, e in enumerate(es):
            N = e["N"].values
            variant = e.attrs.get("variant")
            unstable = e["status"].values != "complete"
            curves = [(f"t = {_gap_at(e, t)[1]:.3g}", _gap_at(e, t)[0], False) for t in instants.get(label, [])]
            curves.append(("end", e["gap_end"].values, True))
            for ic, (what, g, at_end) in enumerate(curves):
                g = np.asarray(g, float)
                # an unstable run's "end" is its last good snapshot, an earlier time than the
                # others' t_end: it is not on the curve (nor in p), only marked on its own
                kept = np.where(unstable, np.nan, g) if at_end else g
                p = observed_order(N, kept)
                name = f"{variant}, {what}"
                orders[(label, variant, what)] = p
                lines = _line(ax, N, np.abs(kept), "-", marker=markers[ic % len(markers)], color=f"C{iv}",
                              alpha=1.0 - 0.2 * ic, label=_order_label(name, p, N, kept))
                bad = unstable & np.isfinite(g) & (np.abs(g) > 0)
                for n_bad, g_bad, t_bad in zip(N[bad], np.abs(g[bad]), e["t_reached"].values[bad]):
                    ax.plot(n_bad, g_bad, "x", color="r", ms=9, mew=2)
                    if at_end:
                        ax.annotate(f"unstable, t = {t_bad:.3g}", (n_bad, g_bad), textcoords="offset points",
                                    xytext=(4, -9), fontsize=6.5, color="r")
                if not lines and bad.any():
                    ax.plot([], [], "-", marker=markers[ic % len(markers)], color=f"C{iv}", label=name)
            # the comparison window: mean with the scatter as error bar (top), range (bottom)
            w = _gap_windows(e)
            w[unstable] = np.nan  # a shorter window is not comparable
            mean, spread = np.abs(w[:, 0]), w[:, 2] - w[:, 1]
            ok = np.isfinite(mean) & (mean > 0)
            win = "after contact + 0.5" if scene == "coalescence" else "before break-up"
            p_mean = observed_order(N, np.where(ok, mean, np.nan))
            orders[(label, variant, "window mean")] = p_mean
            if ok.any():
                lo = np.minimum(0.5 * spread[ok], 0.999 * mean[ok])  # a log axis holds no value <= 0
                ax.errorbar(N[ok] * 1.02, mean[ok], yerr=[lo, 0.5 * spread[ok]], fmt="D--", color=f"C{iv}",
                            ms=4, capsize=3, label=_order_label(f"{variant}, mean {win} (bar: half range)", p_mean, N,
                                                                   np.where(ok, mean, np.nan)))
            p_r = observed_order(N, spread)
            orders[(label, variant, "window range")] = p_r
            _line(ax_r, N, spread, "-", marker="D", color=f"C{iv}", label=_order_label(f"{variant}, range {win}", p_r, N, spread))
        ax.plot([], [], "x", color="r", ms=9, mew=2,
                label="unstable run: its gap at its last good snapshot (not on the curve)")
        norm = r"\Delta\mathcal{E}" if scene == "coalescence" else r"\mathcal{E}_K(0)"
        for a, ylab in ((ax, r"$|\mathrm{gap}| = |\mathcal{E}_{\sigma0}-\mathcal{E}_\sigma-\mathcal{W}_\sigma|/" + norm + "$  (1)"),
                        (ax_r, r"range of the gap over the window $/" + norm + "$  (1)")):
            _log_axes(a, xticks=np.concatenate([e["N"].values for e in es]))
            a.set_xlabel(r"$N = R/\Delta x$")
            a.set_ylabel(ylab)
            a.legend(fontsize=7)
        ax.set_title(f"{label}: W$_\\sigma$ gap vs N, |gap| ~ N$^{{-p}}$", fontsize=10)
        ax_r.set_title(f"{label}: drift of the gap ({'from contact + 0.5 to the end' if scene == 'coalescence' else 'before break-up'})",
                       fontsize=10)
    fig.tight_layout()
    outs = _save(fig, output)
    return {"outputs": outs, "orders": orders}


# ---------------------------------------------------------------------------------------------
# speed-accuracy: analytic references (validation datasets) and the paper scenes' budgets
# ---------------------------------------------------------------------------------------------
SA_MEASURES = {  # validation reference: (title, main error, its long name, second error, its name)
    "elliptical-drop": ("inviscid elliptical drop (Monaghan's ODE): semi-axis a at t_end",
                        "error", "second moments", "error_extent", "max coordinate + dx/2"),
    "capillary-oscillation": ("capillary oscillation, mode 2 (2D Lamb, linear damping)",
                              "error", "frequency", "error_gamma", "decay rate"),
    "static-drop": ("static drop: mean interior pressure vs Laplace $\\sigma/R$",
                    "error", "pressure", None, None),
}
COSTS = {"particle_steps": "particle-steps of the run (time steps x particles)",
         "wall_time_s": "wall time of the run (s)"}


def _energy_cost(e, cost):
    if cost == "wall_time_s":
        return np.asarray(e["wall_time_s"].values, float)
    return np.asarray(e["n_steps"].values, float) * np.asarray(e["n_particles"].values, float)


def _cost_points(ax, cost, err, N, status, color, marker, ls, label):
    """One line over N of (cost, error) with N annotated and unstable points crossed out."""
    cost, err = np.asarray(cost, float), np.asarray(err, float)
    shown = np.where(err > 0, err, np.nan)
    _line(ax, cost, shown, ls, marker=marker, color=color, label=label)
    points = []
    for n, c, er, st in zip(N, cost, shown, status):
        if not (np.isfinite(c) and np.isfinite(er)):
            continue
        bad = str(st) != "complete"
        ax.annotate(f"{int(n)}", (c, er), textcoords="offset points", xytext=(3, 3), fontsize=6.5,
                    color="r" if bad else "0.3")
        if bad:
            ax.plot(c, er, "x", color="r", ms=9, mew=2)
        else:
            points.append((float(c), int(n), float(er)))
    return points


# the results of benchmarks/vs_pysph.py (JSON): the elliptical drop by rhodsph and by PySPH
VS_PYSPH = "vs_pysph"  # its "benchmark" entry
VS_PYSPH_RUN_KEYS = ("code", "resolution", "n_particles", "wall_time_s", "particle_steps", "status",
                     "error_max", "error_max_half", "error_moment")
VS_PYSPH_MEASURES = (  # (key, name, marker, line style): the first is the one the cheapest setting uses
    ("error_max_half", "max coordinate + dx/2", "o", "-"),
    ("error_max", "max coordinate (PySPH's measure)", "^", ":"),
    ("error_moment", "second moments", "s", "--"))
VS_PYSPH_COLOURS = {"rhodsph": "C0", "pysph": "C3"}


def read_vs_pysph(path):
    """The results file of benchmarks/vs_pysph.py: a JSON object with ``"benchmark": "vs_pysph"``,
    ``"codes"`` ({code: label}) and ``"runs"``, a list of objects with at least VS_PYSPH_RUN_KEYS
    (signed relative errors of the semi-major axis at t_end). Raises InputError naming the file
    and the missing or bad key."""
    p = Path(path)
    if not p.exists():
        raise MissingInputError(f"no such results file: {p}")
    try:
        res = json.loads(p.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as err:
        raise InputError(f"{p}: not a JSON file ({err})") from None
    if not isinstance(res, dict) or res.get("benchmark") != VS_PYSPH:
        raise InputError(f"{p}: not the results of benchmarks/vs_pysph.py (no \"benchmark\": \"{VS_PYSPH}\")")
    runs = res.get("runs")
    if not isinstance(runs, list) or not runs:
        raise InputError(f"{p}: key 'runs' must be a non-empty list of runs")
    for k, r in enumerate(runs):
        if not isinstance(r, dict):
            raise InputError(f"{p}: runs[{k}] must be an object")
        missing = [key for key in VS_PYSPH_RUN_KEYS if key not in r]
        if missing:
            raise InputError(f"{p}: runs[{k}] lacks key(s) {', '.join(missing)}")
        for key in ("resolution", "n_particles"):
            if isinstance(r[key], bool) or not isinstance(r[key], int) or r[key] < 1:
                raise InputError(f"{p}: runs[{k}].{key} must be a positive integer, got {r[key]!r}")
        for key in ("wall_time_s", "particle_steps", "error_max", "error_max_half", "error_moment"):
            v = r[key]  # null: not measured (a failed run)
            if v is not None and (isinstance(v, bool) or not isinstance(v, (int, float))):
                raise InputError(f"{p}: runs[{k}].{key} must be a number or null, got {v!r}")
    codes = res.get("codes", {})
    if not isinstance(codes, dict):
        raise InputError(f"{p}: key 'codes' must be an object {{code: label}}")
    return res


def _vs_pysph_panel(ax, res):
    """Error against wall time per code and measure; returns the (wall, label, resolution, error)
    points of the first measure (VS_PYSPH_MEASURES) and {label: name of the resolution}."""
    points, resnames = [], {}
    codes = list(dict.fromkeys(r["code"] for r in res["runs"]))
    for code in codes:
        runs = sorted((r for r in res["runs"] if r["code"] == code), key=lambda r: r["n_particles"])
        label = str(res.get("codes", {}).get(code, code))
        resnames[label] = str(runs[0].get("resolution_name", "N"))  # nx for PySPH (1/dx), N for rhodsph
        wall = np.array([np.nan if r["wall_time_s"] is None else r["wall_time_s"] for r in runs], float)
        res_ = [int(r["resolution"]) for r in runs]
        status = [str(r["status"]) for r in runs]
        for k, (key, name, marker, ls) in enumerate(VS_PYSPH_MEASURES):
            err = np.abs(np.array([np.nan if r[key] is None else r[key] for r in runs], float))
            pts = _cost_points(ax, wall, err, res_, status, VS_PYSPH_COLOURS.get(code, "k"), marker, ls,
                               f"{label}: {name}")
            if k == 0:
                points += [(p[0], label, p[1], p[2]) for p in pts]
    return points, resnames


def speed_accuracy(inputs, output, tolerance=0.05, cost="particle_steps"):
    """Error against cost, one panel per analytic reference of the validation study (every
    scheme and N), then the side-by-side benchmark against PySPH where its results file is among
    the inputs (error against wall time, whatever ``cost``), then the paper scenes' energy
    closure and, where theory says it is zero (no topology change that traps surface: not the
    coalescence), their final W_sigma gap."""
    if cost not in COSTS:
        raise InputError(f"cost must be one of {', '.join(COSTS)}, got {cost!r}")
    if isinstance(tolerance, bool) or not isinstance(tolerance, (int, float)) or not tolerance > 0:
        raise InputError(f"tolerance must be a positive number, got {tolerance!r}")
    found = _classify(inputs)
    vals = found["validation"]
    energies = found["energy"]
    vs = found["vs_pysph"]
    if not vals and not energies and not vs:
        raise InputError("figure speed-accuracy needs validation datasets (rhodsph.validation), "
                         "energy datasets or the results of benchmarks/vs_pysph.py among its inputs")
    panels = [("validation", v) for v in sorted(vals, key=lambda v: _VAL_ORDER(v))]
    panels += [("vs_pysph", r) for r in vs]
    if energies:
        panels.append(("closure", energies))
        gap_es = [e for e in energies if e.attrs.get("case") != "coalescence"]
        if gap_es:
            panels.append(("gap", gap_es))
    plt = _plt()
    ncol = min(3, len(panels))
    nrow = int(math.ceil(len(panels) / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(5.2 * ncol, 4.3 * nrow), squeeze=False)
    schemes = [s for s in _options.SCHEMES]
    colors = {s: f"C{k}" for k, s in enumerate(schemes)}
    choices = {}
    for ax, (kind, item) in zip(axes.ravel(), panels):
        points, resnames = [], {}
        xlabel = COSTS[cost]
        if kind == "vs_pysph":
            points, resnames = _vs_pysph_panel(ax, item)
            sc = item.get("scene", {})
            title = ("elliptical drop, rhodsph and PySPH side by side (benchmarks/vs_pysph.py)"
                     + (f"\nA$_0$t = {sc['A0_t_end']:.3g}, c$_0$ = {sc['c0_over_A0R']:.3g} A$_0$R"
                        if isinstance(sc, dict) and {"A0_t_end", "c0_over_A0R"} <= set(sc) else ""))
            key = "vs-pysph"
            xlabel = "wall time of the run after compile (s)"
            ax.set_ylabel("relative error of the semi-major axis (1)")
        elif kind == "validation":
            ref = item.attrs["validation_reference"]
            title, main, main_name, second, second_name = SA_MEASURES[ref]
            c = np.asarray(item[cost].values, float)
            for i, s in enumerate(item["scheme"].values):
                s = str(s)
                st = item["status"].values[i]
                pts = _cost_points(ax, c[i], item[main].values[i], item["N"].values, st, colors.get(s, "k"),
                                   "o", "-", f"{s}: {main_name}")
                points += [(p[0], s, p[1], p[2]) for p in pts]
                if second is not None:
                    _cost_points(ax, c[i], item[second].values[i], item["N"].values, st, colors.get(s, "k"),
                                 "s", "--", f"{s}: {second_name}")
            key = ref
            ax.set_ylabel("relative error (1)")
        else:
            title = ("energy closure max|E$_{tot}$ - E$_{tot}$(0)|/$\\Delta\\mathcal{E}$ (paper scenes)"
                     if kind == "closure" else "final W$_\\sigma$ gap |gap|, zero in theory")
            markers = {"coalescence": "o", "oscillating-drop": "s"}
            for e in item:
                var = e.attrs.get("variant", e.attrs.get("scheme"))
                s = str(e.attrs.get("scheme", var))
                err = e["closure_error"].values if kind == "closure" else np.abs(e["gap_end"].values)
                label = e.attrs.get("label", e.attrs.get("case"))
                pts = _cost_points(ax, _energy_cost(e, cost), err, e["N"].values, e["status"].values,
                                   colors.get(s, "k"), markers.get(str(e.attrs.get("case")), "d"),
                                   "-" if label == "coalescence" else "--", f"{label}, {var}")
                points += [(p[0], f"{label}, {var}", p[1], p[2]) for p in pts]
            key = kind
            ax.set_ylabel("error (fraction of $\\Delta\\mathcal{E}$)")
        ok = [p for p in points if p[3] <= tolerance]
        best = min(ok) if ok else None
        choices[key] = best
        ax.axhline(tolerance, color="0.4", ls=":", lw=1.0, label=f"tolerance {tolerance:g}")
        _log_axes(ax)
        ax.set_xlabel(xlabel)
        resname = resnames.get(best[1], "N") if best else "N"
        text = (f"cheapest within {tolerance:g}: {best[1]}, {resname} = {best[2]}" if best
                else f"none within {tolerance:g} (of the runs shown)")
        ax.set_title(f"{title}\n{text}", fontsize=8.5)  # in the title: the legend cannot hide it
        ax.legend(fontsize=6.5, loc="best")
    for ax in axes.ravel()[len(panels):]:
        ax.set_visible(False)
    fig.suptitle("Speed and accuracy: error against cost, per scheme (numbers: N = R/dx"
                 + ("; PySPH: nx = R/dx" if vs else "") + "; red x: unstable run, at its last good state)",
                 fontsize=10)
    fig.tight_layout()
    outs = _save(fig, output)
    return {"outputs": outs, "choices": choices}


def _VAL_ORDER(v):
    from .validation import REFERENCES

    ref = v.attrs.get("validation_reference")
    return REFERENCES.index(ref) if ref in REFERENCES else len(REFERENCES)


# ---------------------------------------------------------------------------------------------
# stability map
# ---------------------------------------------------------------------------------------------
STABILITY_LABEL_ROOM = 0.75  # x-axis room right of the last c0, in grid cells: its failure labels


def stability(inputs, output):
    """The stability map: one row of panels per (scene, N), one column per scheme; each panel
    c0 x CFL, a failure marked with its one-word reason and time, each scheme's linear RK4 limit
    dashed. One stability dataset per scene (its own t_end: long enough for its events)."""
    found = _classify(inputs)
    maps = _need(found, "stability", "stability")
    schemes = [str(s) for s in maps[0]["scheme"].values]
    rows = [(st, k) for st in maps for k in range(st["N"].size)]
    plt = _plt()
    fig, axes = plt.subplots(len(rows), len(schemes), figsize=(3.8 * len(schemes), 3.3 * len(rows)),
                             squeeze=False)
    counts = {"stable": 0, "unstable": 0}
    # CFL at each scheme's own linear limit for U_max << c0 (physics.md §6: CFL = 1 is
    # STABILITY_MARGIN of it)
    from .integrate import STABILITY_MARGIN
    cfl_limit = 1.0 / STABILITY_MARGIN
    for i, (st, k) in enumerate(rows):
        n = int(st["N"].values[k])
        c0 = st["c0"].values
        cfl = st["cfl"].values
        st_schemes = [str(s) for s in st["scheme"].values]
        for j, s in enumerate(schemes):
            ax = axes[i, j]
            js = st_schemes.index(s) if s in st_schemes else None
            for a, c in enumerate(c0):
                for b, f in enumerate(cfl):
                    v = int(st["stable"].values[js, k, a, b]) if js is not None else -1
                    if v == 1:
                        counts["stable"] += 1
                        ax.plot(a, b, "o", color="tab:green", ms=11)
                    elif v == 0:
                        counts["unstable"] += 1
                        ax.plot(a, b, "X", color="tab:red", ms=12)
                        reason = _reason_tag(str(st["status_reason"].values[js, k, a, b]))
                        tr = float(st["t_reached"].values[js, k, a, b])
                        # to the right of the mark: below it, a label would cross the limit line
                        ax.annotate(f"{reason}\nt={tr:.2g}", (a, b), textcoords="offset points", xytext=(8, 0),
                                    ha="left", va="center", fontsize=6, color="tab:red")
                    else:
                        ax.plot(a, b, "s", mfc="none", color="0.6", ms=10)
            if cfl.min() <= cfl_limit <= cfl.max() and len(cfl) > 1:  # the axis is the grid's index
                yl = float(np.interp(cfl_limit, cfl, np.arange(len(cfl))))
                # unlabelled: the legend names it, and a label on the line would sit on the
                # failure labels of its row
                ax.axhline(yl, color="0.35", ls="--", lw=0.9)
            ax.set_xticks(range(len(c0)), [f"{c:g}" for c in c0])
            ax.set_yticks(range(len(cfl)), [f"{c:g}" for c in cfl])
            ax.set_xlim(-0.6, len(c0) - 1 + STABILITY_LABEL_ROOM)
            ax.set_ylim(-0.8, len(cfl) - 0.4)
            ax.set_title(f"{st.attrs.get('case', '')}, {s}, N = {n}, t ≤ {st.attrs.get('t_end', math.nan):g}",
                         fontsize=9)
            if i == len(rows) - 1:
                ax.set_xlabel(r"$c_0$ / $U_{ref}$")
            if j == 0:
                ax.set_ylabel("CFL")
            ax.grid(alpha=0.2)
    handles = [plt.Line2D([], [], marker="o", ls="", color="tab:green", label="stable (reached t_end)"),
               plt.Line2D([], [], marker="X", ls="", color="tab:red", label="failed: unstable or clumped (reason, time)"),
               plt.Line2D([], [], marker="s", ls="", mfc="none", color="0.6", label="not run"),
               plt.Line2D([], [], ls="--", color="0.35", label=f"linear RK4 limit (CFL = {cfl_limit:g})")]
    fig.legend(handles=handles, loc="lower center", ncol=4, fontsize=8, bbox_to_anchor=(0.5, -0.02))
    scenes = "; ".join(f"{st.attrs.get('case', '')} (Re = {st.attrs.get('Re', math.nan):.4g}, "
                       f"We = {st.attrs.get('We', math.nan):.4g})" for st in maps)
    fig.suptitle(f"Stability map: {scenes}", fontsize=11)
    fig.tight_layout(rect=(0, 0.04, 1, 1))
    overlaps = _label_overlaps(fig)
    outs = _save(fig, output)
    return {"outputs": outs, "label_overlaps": overlaps, **counts}


def _label_overlaps(fig):
    """How many of the figure's in-axes texts overlap another text of their axes or stick out of
    the axes, measured on the drawn layout (window extents)."""
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    bad = 0
    for ax in fig.axes:
        frame = ax.get_window_extent(renderer)
        boxes = [t.get_window_extent(renderer) for t in ax.texts if t.get_text()]
        for k, b in enumerate(boxes):
            out = b.x0 < frame.x0 or b.x1 > frame.x1 or b.y0 < frame.y0 or b.y1 > frame.y1
            if out or any(b.overlaps(o) for o in boxes[k + 1:]):
                bad += 1
    return bad


# ---------------------------------------------------------------------------------------------
# the CSF ablation: each correction off in turn (rhodsph.ablation, config/ablation.yaml)
# ---------------------------------------------------------------------------------------------
def ablation(inputs, output):
    """A table per scene: rows the variants (default, each correction off, bare Eq. 4), columns
    the metrics of rhodsph.ablation, green where the claim behind a column holds, red where it
    does not, grey where it was not measured (an unstable run). Inputs: the energy datasets of
    the variants and, for the thread thickness, the break-up runs."""
    from . import ablation as ab

    found = _classify(inputs)
    tab = ab.table(_need(found, "energy", "ablation"), found["run"])
    plt = _plt()
    scenes = list(tab)
    n_rows = max(len(rows) for rows in tab.values())
    fig, axes = plt.subplots(len(scenes), 1, figsize=(11.5, 0.34 * (n_rows + 2) * len(scenes) + 0.6), squeeze=False)
    for ax, scene in zip(axes[:, 0], scenes):
        rows = tab[scene]
        metrics = ab.METRICS.get(scene, ())
        names = ab.order(rows)
        cells, colours = [], []
        for v in names:
            r = rows[v]
            line, col = [], []
            for m in metrics:
                val = float(r[m])
                line.append(ab.cell(m, val))
                col.append("#e0e0e0" if math.isnan(val) and m != "t_reconnect" else ("#c8e6c9" if ab.holds(m, val) else "#ffcdd2"))
            stable = r["status"] == "complete"
            line.append("complete" if stable else f"unstable, t = {float(r['t_reached']):.3g}")
            col.append("#c8e6c9" if stable else "#ffcdd2")
            cells.append(line)
            colours.append(col)
        ax.axis("off")
        t = ax.table(cellText=cells, cellColours=colours, rowLabels=names, loc="center", cellLoc="center",
                     colLabels=[f"{ab.CLAIMS[m][0]}\n({ab.CLAIMS[m][1]})" for m in metrics] + ["run"])
        t.auto_set_font_size(False)
        t.set_fontsize(7.5)
        t.scale(1.0, 1.35)
        ax.set_title(f"{scene}, N = {next(iter(rows.values()))['N']}: what each CSF correction changes", fontsize=10)
    fig.tight_layout()
    return {"outputs": _save(fig, output), "table": tab}


DRAW = {"fig1": fig1, "fig2": fig2, "fig4": fig4, "convergence": convergence, "speed-accuracy": speed_accuracy,
        "stability": stability, "ablation": ablation}
NAMES = tuple(DRAW)  # the figure names: the CLI and the workflow's figure rule take them from here
OWN_TARGET = ("ablation",)  # drawn by their own workflow target, from their own study's runs
STUDY = tuple(n for n in NAMES if n not in OWN_TARGET)  # what every study's `figures` target draws


def draw(name, inputs, output, **options):
    """Draw figure ``name`` from the dataset files ``inputs`` to ``output`` (a path, or a list of
    paths: one file per format). Returns a dict with the output paths and what the figure found
    (gap, events, observed orders, recommended setting...)."""
    if name not in DRAW:
        raise InputError(f"unknown figure {name!r}; known figures: {', '.join(NAMES)}")
    inputs = [str(p) for p in ([inputs] if isinstance(inputs, (str, Path)) else inputs)]
    if not inputs:
        raise InputError(f"figure {name} needs at least one input dataset")
    for p in inputs:
        if not Path(p).exists():
            raise MissingInputError(f"no such dataset: {p}")
    return DRAW[name](inputs, output, **options)


__all__ = ["draw", "energy_dataset", "stability_dataset", "observed_order", "topology_events", "read_vs_pysph",
           "NAMES", "STUDY"]

