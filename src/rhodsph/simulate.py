"""``rhodsph.simulate``: run a case to t_end, record the energy budget and snapshots, write the
run dataset (interface.md) atomically. Never raises on instability: the run stops, keeps its
last good state as the final snapshot and says ``status="unstable"`` with the reason."""
from __future__ import annotations

import json
import logging
import math
import time
from numbers import Integral

import numba
import numpy as np
import xarray as xr

from . import __version__, constants, io
from .cases import Case
from .eos import pressure
from .energy import Budget, Powers, row
from .solver import Solver, Unstable

log = logging.getLogger(__name__)

MAX_ROWS = 2000

UNITS_E = "rho0 U_ref^2 R^2"
UNITS_P = "rho0 U_ref^3 R"
SERIES = {
    "E_K": ("kinetic energy", UNITS_E),
    "E_C": ("compressible (elastic) energy", UNITS_E),
    "P_sigma": ("power of the surface-tension force", UNITS_P),
    "P_v": ("viscous power", UNITS_P),
    "P_N": ("power of the numerical terms (diffusion, Riemann dissipation, tensile control)", UNITS_P),
    "P_diss": ("total dissipated power P_v + P_N", UNITS_P),
    "Q_diss": ("dissipated energy, time integral of P_diss", UNITS_E),
    "W_sigma": ("work of the surface-tension force, time integral of P_sigma", UNITS_E),
    "E_tot": ("total energy E_K + E_C - Q_diss - W_sigma", UNITS_E),
    "dt": ("time step", "R/U_ref"),
}
SNAP = {
    "x": ("x position", "R"), "y": ("y position", "R"), "u": ("x velocity", "U_ref"),
    "v": ("y velocity", "U_ref"), "rho": ("density", "rho0"), "p": ("pressure", "rho0 U_ref^2"),
    "free_surface": ("1 where the particle is on the free surface", "1"),
}


def _check_args(case, t_end, snapshots, threads):
    from .errors import InputError

    if not isinstance(case, Case):
        raise InputError(f"case must be a rhodsph.cases.Case (from a builder in rhodsph.cases), got {type(case).__name__}")
    if isinstance(t_end, bool) or not isinstance(t_end, (int, float)) or not (t_end > 0 and math.isfinite(t_end)):
        raise InputError(f"t_end must be a positive finite number, got {t_end!r}")
    if isinstance(snapshots, bool) or not isinstance(snapshots, Integral) or snapshots < 1:
        raise InputError(f"snapshots must be an integer >= 1, got {snapshots!r}")
    if threads is not None:
        if isinstance(threads, bool) or not isinstance(threads, Integral) or threads < 1:
            raise InputError(f"threads must be a positive integer or None, got {threads!r}")
        if threads > numba.config.NUMBA_NUM_THREADS:
            raise InputError(f"threads must be at most {numba.config.NUMBA_NUM_THREADS} on this machine, got {threads}")
    for name in ("x", "y", "u", "v", "rho", "m"):
        a = getattr(case, name)
        if not np.all(np.isfinite(a)):
            raise InputError(f"case.{name} contains non-finite values")


def _free_surface(Y, m, case):
    from .levelset import free_surface

    return free_surface(Y[0], Y[1], m / Y[4], case.dx, case.options["kernel_ratio"])


def simulate(case, t_end=5.0, snapshots=50, path=None, threads=None, progress=True):
    """Run ``case`` to ``t_end``; returns the run dataset (also written to ``path`` if given)."""
    _check_args(case, t_end, snapshots, threads)
    t_end = float(t_end)
    prev_threads = numba.get_num_threads()
    if threads is not None:
        numba.set_num_threads(int(threads))
    try:
        return _run(case, t_end, int(snapshots), path, progress)
    finally:
        numba.set_num_threads(prev_threads)


def _run(case, t_end, snapshots, path, progress):
    from tqdm.auto import tqdm

    wall0 = time.perf_counter()
    solver = Solver(case)
    o = case.options
    snap_times = [t_end * k / snapshots for k in range(snapshots + 1)]
    row_every = t_end / MAX_ROWS
    rows, snaps = [], []
    budget = Budget()
    t = 0.0
    next_snap = 0
    next_row = 0.0
    n_steps = 0
    status, reason = "complete", ""
    bar = tqdm(total=t_end, disable=not progress, unit="R/U", desc=f"{case.name} N={case.N}",
               bar_format="{l_bar}{bar}| t={n:.3f}/{total:.3f} [{elapsed}<{remaining}{postfix}]")
    step_wall = time.perf_counter()

    def take_snapshot(tt):
        Y, m = solver.state()
        snaps.append((tt, Y.copy(), _free_surface(Y, m, case)))

    try:
        while True:
            dt = solver.dt()
            at_snap = next_snap < len(snap_times) and t >= snap_times[next_snap] - 1e-12 * t_end
            if at_snap:
                take_snapshot(t)
                next_snap += 1
            if t >= t_end - 1e-12 * t_end:
                break
            if next_snap < len(snap_times):
                dt = min(dt, snap_times[next_snap] - t)
            due = t >= next_row - 1e-12 * t_end
            if due:  # energies of the state at t, before it is advanced
                Y = solver.Y
                pending = row(t, dt, solver.m, Y[2], Y[3], Y[4], solver.rho0, solver.c0, Powers(), budget)
            try:
                powers = solver.step(dt)
            except Unstable as exc:
                status, reason = "unstable", f"{exc} at t = {t:.6g} (step {n_steps})"
                log.warning("run unstable: %s; keeping the last good state", reason)
                break
            if due:  # the powers of that row are the stage-1 powers (evaluated at t)
                _set_powers(pending, powers[0])
                rows.append(pending)
                next_row = t + row_every
            budget.advance(dt, solver.rk.b, powers)
            t += dt
            n_steps += 1
            if n_steps % 20 == 0 and progress:
                now = time.perf_counter()
                bar.set_postfix_str(f"dt={dt:.2e}, {20 * case.n / (now - step_wall):.3g} p-steps/s")
                step_wall = now
            bar.update(dt)
    finally:
        bar.close()
    # final row: powers at the final state
    _, pw = solver.rhs(solver.Y, 0)
    Y = solver.Y
    final = row(t, rows[-1]["dt"] if rows else 0.0, solver.m, Y[2], Y[3], Y[4], solver.rho0, solver.c0, pw, budget)
    rows.append(final)
    if status == "unstable":
        take_snapshot(t)
    wall = time.perf_counter() - wall0
    ds = _dataset(case, rows, snaps, t_end, status, reason, wall, n_steps, solver)
    if path is not None:
        io.write(ds, path)
    return ds


def _set_powers(r, p):
    r["P_v"], r["P_N"], r["P_sigma"], r["P_diss"] = p.P_v, p.P_N, p.P_sigma, p.P_diss
    r["E_tot"] = r["E_K"] + r["E_C"] - r["Q_diss"] - r["W_sigma"]


def _dataset(case, rows, snaps, t_end, status, reason, wall, n_steps, solver):
    o = case.options
    t = np.array([r["t"] for r in rows])
    data = {}
    for name, (long_name, units) in SERIES.items():
        data[name] = ("t", np.array([r[name] for r in rows]), {"long_name": long_name, "units": units})
    t_snap = np.array([s[0] for s in snaps])
    Ys = np.stack([s[1] for s in snaps])  # (snapshot, 5, particle)
    fs = np.stack([s[2] for s in snaps]).astype(np.int8)
    fields = {"x": Ys[:, 0], "y": Ys[:, 1], "u": Ys[:, 2], "v": Ys[:, 3], "rho": Ys[:, 4],
              "p": pressure(Ys[:, 4], o["rho0"], o["c0"]), "free_surface": fs}
    for name, arr in fields.items():
        long_name, units = SNAP[name]
        data[name] = (("snapshot", "particle"), arr, {"long_name": long_name, "units": units})
    data["m"] = ("particle", case.m.astype(float), {"long_name": "particle mass", "units": "rho0 R^2"})
    ds = xr.Dataset(data, coords={
        "t": ("t", t, {"long_name": "time", "units": "R/U_ref"}),
        "t_snap": ("snapshot", t_snap, {"long_name": "time of the snapshot", "units": "R/U_ref"}),
    })
    n_particle_steps = n_steps * case.n
    threads = numba.get_num_threads()
    config = dict(o, Re=case.Re, We=case.We, N=case.N, dx=case.dx, t_end=t_end, case=case.name,
                  csf_corrections=list(o["csf_corrections"]))
    attrs = {
        "case": case.name, "N": int(case.N), "dx": case.dx, "Re": case.Re, "We": case.We,
        "sigma": case.sigma, "mu": case.mu, "c0": o["c0"], "cfl": o["cfl"], "scheme": o["scheme"],
        "kernel_ratio": o["kernel_ratio"], "R_W": o["kernel_ratio"] * case.dx, "h": 0.5 * o["kernel_ratio"] * case.dx,
        "rho0": o["rho0"], "shifting": int(o["shifting"]), "limiter": o["limiter"], "delta": o["delta"],
        "csf_corrections": ",".join(o["csf_corrections"]) or "none",
        "initial_pressure": o["initial_pressure"], "t_end": t_end, "status": status,
        "status_reason": reason, "wall_time_s": wall, "n_steps": int(n_steps),
        "n_particles": int(case.n),
        "particle_steps_per_s": n_particle_steps / wall if wall > 0 else 0.0,
        "threads": int(threads), "n_neighbour_rebuilds": int(solver.n_rebuilds),
        "rhodsph_version": __version__, "config_json": json.dumps(config),
        "scene_json": json.dumps(case.attrs),
        "length_scale": "R (drop radius)", "density_scale": "rho0", "velocity_scale": "U_ref",
        "time_scale": "R/U_ref",
    }
    for k, val in case.attrs.items():
        if isinstance(val, (int, float, str)) and k not in attrs:
            attrs[k] = val
    attrs.update(constants.attributes())  # every model constant, so the file names its model
    attrs["model_constants_json"] = json.dumps(constants.model_constants())
    ds.attrs.update(attrs)
    io.stamp(ds, f"rhodsph run: {case.name}, N = {case.N}, scheme {o['scheme']}")
    return ds
