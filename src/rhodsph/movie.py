"""Animations of a run dataset: ``rhodsph movie run.nc -o run.mp4`` [interface.md].

One frame per particle snapshot: the particles coloured by pressure or by speed |u| on the left,
the energy curves of the run (E_K, E_C, Q_diss, W_sigma, E_tot, in units of dE where the scene
has one) on the right with a marker at the frame's time. MP4 through ffmpeg where
``shutil.which("ffmpeg")`` finds it; otherwise (or for a ``.gif`` name) a GIF through
matplotlib's PillowWriter. A ``.mp4`` name without ffmpeg is written as the ``.gif`` beside it,
and the function says so in what it returns.
"""
from __future__ import annotations

import math
import shutil
from pathlib import Path

import numpy as np

from .errors import InputError, MissingInputError
from .io import read

COLOURS = ("pressure", "speed")
DEFAULT_FPS = 8                 # a 61-snapshot coalescence run lasts ~8 s
COLOUR_PERCENTILES = (1.0, 99.0)  # colour range over all frames: spray and acoustic spikes do not set it
DPI = 100
CURVES = (("E_K", r"$\mathcal{E}_K$", "C2"), ("E_C", r"$\mathcal{E}_C$", "C4"), ("Q_diss", r"$Q_{diss}$", "C3"),
          ("W_sigma", r"$\mathcal{W}_\sigma$", "C0"), ("E_tot", r"$\mathcal{E}_{tot}$", "k"))


def _check(path, output, colour, fps, max_frames):
    if colour not in COLOURS:
        raise InputError(f"colour must be one of {', '.join(COLOURS)}, got {colour!r}")
    if isinstance(fps, bool) or not isinstance(fps, (int, float)) or not (0 < fps <= 60):
        raise InputError(f"fps must be a number in (0, 60], got {fps!r}")
    if max_frames is not None and (isinstance(max_frames, bool) or not isinstance(max_frames, int) or max_frames < 1):
        raise InputError(f"max_frames must be a positive integer or None, got {max_frames!r}")
    if Path(output).suffix.lower() not in (".mp4", ".gif"):
        raise InputError(f"output must end in .mp4 or .gif, got {str(output)!r}")
    if not Path(path).exists():
        raise MissingInputError(f"no such run dataset: {path}")


def movie(path, output, colour="pressure", fps=DEFAULT_FPS, max_frames=None, progress=True):
    """Write the animation of the run dataset ``path`` to ``output`` (.mp4 or .gif). Returns
    {"output": the file written, "frames": its frame count, "format": "mp4" or "gif"}."""
    _check(path, output, colour, fps, max_frames)
    run = read(path)
    if "x" not in run or "E_K" not in run or "t_snap" not in run:
        raise InputError(f"{path}: not a run dataset with particle snapshots (x, t_snap, E_K)")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.animation import FFMpegWriter, PillowWriter
    from tqdm.auto import tqdm

    output = Path(output)
    use_mp4 = output.suffix.lower() == ".mp4" and shutil.which("ffmpeg") is not None
    if not use_mp4:
        output = output.with_suffix(".gif")
    ts = np.asarray(run["t_snap"].values, float)
    frames = np.arange(ts.size)
    if max_frames is not None and ts.size > max_frames:
        frames = np.unique(np.linspace(0, ts.size - 1, max_frames).round().astype(int))
    x, y = run["x"].values, run["y"].values
    if colour == "pressure":
        c_all, clabel, cmap = run["p"].values, r"pressure $p/(\rho_0 U_{ref}^2)$", "viridis"
    else:
        c_all, clabel, cmap = np.hypot(run["u"].values, run["v"].values), r"$|\mathbf{u}|/U_{ref}$", "turbo"
    fin = np.isfinite(c_all[frames])
    vmin, vmax = np.percentile(c_all[frames][fin], COLOUR_PERCENTILES) if fin.any() else (0.0, 1.0)
    good = np.isfinite(x[frames]) & np.isfinite(y[frames])
    lim_x = 1.1 * float(np.percentile(np.abs(x[frames][good]), 99.5)) if good.any() else 1.5
    lim_y = 1.1 * float(np.percentile(np.abs(y[frames][good]), 99.5)) if good.any() else 1.5
    a = run.attrs
    dE = float(a.get("dE", 1.0)) or 1.0
    t = np.asarray(run["t"].values, float)

    fig, (ax, ae) = plt.subplots(1, 2, figsize=(11, 4.6), gridspec_kw={"width_ratios": [1.25, 1]})
    size = max(0.3, 8.0e3 / max(1, run.sizes["particle"]))
    sc = ax.scatter(x[0], y[0], c=c_all[0], s=size, cmap=cmap, vmin=vmin, vmax=vmax, linewidths=0)
    ax.set_aspect("equal")
    ax.set_xlim(-lim_x, lim_x)
    ax.set_ylim(-lim_y, lim_y)
    ax.set_xlabel("x / R")
    ax.set_ylabel("y / R")
    fig.colorbar(sc, ax=ax, shrink=0.85, pad=0.02).set_label(clabel)
    title = ax.set_title("", fontsize=9)
    for name, label, col in CURVES:
        if name in run:
            v = np.asarray(run[name].values, float) / dE
            ok = np.isfinite(v)
            ae.plot(t[ok], v[ok], color=col, lw=1.3, label=label)
    marker = ae.axvline(ts[0], color="0.3", lw=1.0, ls="--")
    ae.set_xlabel(r"$t\,U_{ref}/R$")
    ae.set_ylabel(r"energy / $\Delta\mathcal{E}$  (1)" if "dE" in a else "energy")
    ae.grid(alpha=0.3)
    ae.legend(fontsize=8, loc="best")
    status = "" if str(a.get("status", "complete")) == "complete" else " (unstable: stops at its last good state)"
    fig.suptitle(f"{a.get('case', '')}: N = {a.get('N', '')}, Re = {float(a.get('Re', math.nan)):.4g}, "
                 f"We = {float(a.get('We', math.nan)):.4g}, {a.get('scheme', '')}{status}", fontsize=10)
    fig.tight_layout()

    writer = FFMpegWriter(fps=fps) if use_mp4 else PillowWriter(fps=fps)
    output.parent.mkdir(parents=True, exist_ok=True)
    tmp = output.with_name(f".{output.stem}.part{output.suffix}")
    try:
        with writer.saving(fig, str(tmp), dpi=DPI):
            for k in tqdm(frames, disable=not progress, desc=f"movie {output.name}", unit="frame"):
                ok = np.isfinite(x[k]) & np.isfinite(y[k])
                sc.set_offsets(np.column_stack([x[k][ok], y[k][ok]]))
                sc.set_array(np.asarray(c_all[k][ok], float))
                title.set_text(f"t U_ref/R = {ts[k]:.3f}")
                marker.set_xdata([ts[k], ts[k]])
                writer.grab_frame()
        tmp.replace(output)
    finally:
        plt.close(fig)
        if tmp.exists():
            tmp.unlink()
    return {"output": str(output), "frames": int(frames.size), "format": "mp4" if use_mp4 else "gif"}


__all__ = ["movie", "COLOURS"]
