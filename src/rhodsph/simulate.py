"""``rhodsph.simulate``: run a case to t_end, record the energy budget and snapshots, write the
run dataset (interface.md) atomically. Never raises on instability: the run stops, keeps its
last good state as the final snapshot and says ``status="unstable"`` with the reason."""
from __future__ import annotations

import dataclasses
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
from .energy import Budget, Powers, row, set_powers
from .fields import STATE, Y_RHO, Y_U, Y_V, Y_X, Y_Y
from .solver import ENERGY_GUARD, Solver, Unstable

log = logging.getLogger(__name__)

MAX_ROWS = 2000

# (long_name, scale): every variable is written with the UDUNITS unit "1" and its scale as the
# attribute ``scale`` (io.nondim): energies per unit depth in rho0 U_ref^2 R^2, powers in rho0 U_ref^3 R
UNITS_E, UNITS_P = io.ENERGY_UNITS, io.POWER_UNITS
SERIES = {
    "E_K": ("kinetic energy", UNITS_E),
    "E_C": ("compressible (elastic) energy", UNITS_E),
    "P_sigma": ("power of the CSF surface-tension force (paper Eq. 4)", UNITS_P),
    "P_corr": ("power of the forces added to the CSF force (strand pull, net-force removal, balanced)", UNITS_P),
    "P_v": ("viscous power", UNITS_P),
    "P_N": ("power of the numerical terms (diffusion, Riemann dissipation, tensile control)", UNITS_P),
    "P_diss": ("total dissipated power P_v + P_N", UNITS_P),
    "Q_diss": ("dissipated energy, time integral of P_diss", UNITS_E),
    "W_sigma": ("work of the CSF surface-tension force, time integral of P_sigma", UNITS_E),
    "W_corr": ("work of the forces added to the CSF force, time integral of P_corr", UNITS_E),
    "E_tot": ("total energy E_K + E_C - Q_diss - W_sigma - W_corr", UNITS_E),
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

    return free_surface(Y[Y_X], Y[Y_Y], m / Y[Y_RHO], case.dx, case.options["kernel_ratio"])


def simulate(case, t_end=5.0, snapshots=50, path=None, threads=None, progress=True, resume=False,
             checkpoint_every=None, checkpoint_minutes=None, max_wall_s=None):
    """Run ``case`` to ``t_end``; returns the run dataset (also written to ``path`` if given).

    With ``path``, checkpoints are written beside it (``<path>.ckpt/``, rhodsph.checkpoint) every
    ``checkpoint_every`` steps and every ``checkpoint_minutes`` of wall time (default
    checkpoint.DEFAULT_EVERY_MINUTES), and removed once the dataset is written. ``resume=True``
    continues from the newest valid checkpoint (bit for bit the run that was never stopped), or
    starts from t = 0 if there is none; without it, existing checkpoints are an error (so none
    is discarded by mistake). ``max_wall_s`` ends this call after that much wall time with a
    checkpoint, raising checkpoint.Suspended: call again with ``resume=True`` to go on.
    """
    _check_args(case, t_end, snapshots, threads)
    _check_checkpointing(path, resume, checkpoint_every, checkpoint_minutes, max_wall_s)
    t_end = float(t_end)
    prev_threads = numba.get_num_threads()
    if threads is not None:
        numba.set_num_threads(int(threads))
    try:
        return _run(case, t_end, int(snapshots), path, progress, resume, checkpoint_every,
                    checkpoint_minutes, max_wall_s)
    finally:
        numba.set_num_threads(prev_threads)


def _check_checkpointing(path, resume, every, minutes, max_wall_s):
    from .errors import InputError

    if not isinstance(resume, bool):
        raise InputError(f"resume must be True or False, got {resume!r}")
    if every is not None and (isinstance(every, bool) or not isinstance(every, Integral) or every < 1):
        raise InputError(f"checkpoint_every must be a number of steps >= 1 or None, got {every!r}")
    for name, value in (("checkpoint_minutes", minutes), ("max_wall_s", max_wall_s)):
        if value is not None and (isinstance(value, bool) or not isinstance(value, (int, float))
                                  or not (value > 0 and math.isfinite(value))):
            raise InputError(f"{name} must be a positive number or None, got {value!r}")
    if path is None and (resume or every is not None or minutes is not None or max_wall_s is not None):
        raise InputError("resume, checkpoint_every, checkpoint_minutes and max_wall_s need path= "
                         "(checkpoints are kept beside the run dataset)")


class _Loop:
    """The time loop's own state: what a checkpoint holds besides the solver's."""

    def __init__(self):
        self.t = 0.0
        self.n_steps = 0
        self.next_snap = 0
        self.next_row = 0.0
        self.rows = []
        self.snaps = []
        self.budget = Budget()
        self.wall_before = 0.0  # wall time of the earlier segments of a resumed run

    def save(self, solver, fingerprint, wall):
        keys = list(self.rows[0]) if self.rows else []
        arrays = {f"solver_{k}": v for k, v in solver.save_state().items()}
        b = self.budget
        arrays["loop_scalars"] = np.array([self.t, self.next_row, b.Q_diss, b.W_sigma, b.W_corr])
        arrays["rows"] = np.array([[r[k] for k in keys] for r in self.rows], dtype=float).reshape(len(self.rows), len(keys))
        if self.snaps:
            arrays["snap_t"] = np.array([s[0] for s in self.snaps])
            arrays["snap_Y"] = np.stack([s[1] for s in self.snaps])
            arrays["snap_fs"] = np.stack([s[2] for s in self.snaps])
        meta = {"fingerprint": fingerprint, "n_steps": self.n_steps, "next_snap": self.next_snap,
                "row_keys": keys, "wall_s": wall}
        return meta, arrays

    def restore(self, solver, meta, arrays):
        solver.restore_state({k[len("solver_"):]: v for k, v in arrays.items() if k.startswith("solver_")})
        b = self.budget
        self.t, self.next_row, b.Q_diss, b.W_sigma, b.W_corr = (float(v) for v in arrays["loop_scalars"])
        self.n_steps = int(meta["n_steps"])
        self.next_snap = int(meta["next_snap"])
        keys = meta["row_keys"]
        self.rows = [{k: float(v) for k, v in zip(keys, r)} for r in arrays["rows"]]
        self.snaps = []
        if "snap_t" in arrays:
            self.snaps = [(float(t), Y, fs) for t, Y, fs in zip(arrays["snap_t"], arrays["snap_Y"], arrays["snap_fs"])]
        self.wall_before = float(meta["wall_s"])


PROGRESS_EVERY = 0.05  # log a progress line every this fraction of t_end


def _run(case, t_end, snapshots, path, progress, resume, every, minutes, max_wall_s):
    from tqdm.auto import tqdm

    from . import checkpoint
    from .provenance import code_version

    wall0 = time.perf_counter()
    solver = Solver(case)
    snap_times = [t_end * k / snapshots for k in range(snapshots + 1)]
    row_every = t_end / MAX_ROWS
    loop = _Loop()
    code = code_version()
    fingerprint = checkpoint.fingerprint(case, t_end, snapshots, code)
    checkpointing = path is not None
    if checkpointing:
        found = checkpoint.load(path, fingerprint) if resume else None
        if found is not None:
            loop.restore(solver, *found)
            log.info("resumed %s from its checkpoint at t = %.6g (step %d)", path, loop.t, loop.n_steps)
        elif checkpoint.folder(path).is_dir() and any(checkpoint.folder(path).glob("step-*.npz")):
            from .errors import InputError

            raise InputError(f"{checkpoint.folder(path)} holds checkpoints of an earlier run of {path}: "
                             "pass resume=True (rhodsph run --resume) to continue it, or remove them")
        if minutes is None and every is None:
            minutes = checkpoint.DEFAULT_EVERY_MINUTES
    status, reason = "complete", ""
    bar = tqdm(total=t_end, initial=loop.t, disable=not progress, unit="R/U", desc=f"{case.name} N={case.N}",
               bar_format="{l_bar}{bar}| t={n:.3f}/{total:.3f} [{elapsed}<{remaining}{postfix}]")
    step_wall = last_ckpt = time.perf_counter()
    next_log = (math.floor(loop.t / (PROGRESS_EVERY * t_end)) + 1) * PROGRESS_EVERY * t_end
    log_wall, log_steps = wall0, loop.n_steps

    e_tot0, e_scene = _energy_reference(solver, loop, case)

    def energy_guard(Y1, stage_powers, dt):
        """Reject the step whose new state has E_tot more than ENERGY_GUARD x the scene's energy
        away from E_tot(0): a run past its stability limit can blow its energy up while every
        density stays inside the density guard."""
        trial = dataclasses.replace(loop.budget)
        trial.advance(dt, solver.rk.b, stage_powers)
        e_tot = row(0.0, dt, _weights(solver), Y1[Y_U], Y1[Y_V], Y1[Y_RHO], solver.rho0, solver.c0, Powers(),
                    trial)["E_tot"]
        if e_scene > 0.0 and abs(e_tot - e_tot0) > ENERGY_GUARD * e_scene:
            raise Unstable(f"E_tot moved by {abs(e_tot - e_tot0) / e_scene:.3g} of the scene's energy "
                           f"(guard {ENERGY_GUARD:g})")

    def take_snapshot(tt):
        Y, m = solver.whole_state()  # the whole scene: a symmetric run's mirror images included
        loop.snaps.append((tt, Y.copy(), _free_surface(Y, m, case)))

    def save_checkpoint():
        now = time.perf_counter()
        meta, arrays = loop.save(solver, fingerprint, loop.wall_before + now - wall0)
        return checkpoint.write(path, meta, arrays)

    try:
        while True:
            dt = solver.dt()
            at_snap = loop.next_snap < len(snap_times) and loop.t >= snap_times[loop.next_snap] - 1e-12 * t_end
            if at_snap:
                take_snapshot(loop.t)
                loop.next_snap += 1
            if loop.t >= t_end - 1e-12 * t_end:
                break
            if loop.next_snap < len(snap_times):
                dt = min(dt, snap_times[loop.next_snap] - loop.t)
            due = loop.t >= loop.next_row - 1e-12 * t_end
            if due:  # energies of the state at t, before it is advanced
                Y = solver.Y
                pending = row(loop.t, dt, _weights(solver), Y[Y_U], Y[Y_V], Y[Y_RHO], solver.rho0, solver.c0, Powers(), loop.budget)
            try:
                powers = solver.step(dt, accept=lambda Y1, pw: energy_guard(Y1, pw, dt))
            except Unstable as exc:
                status, reason = "unstable", f"{exc} at t = {loop.t:.6g} (step {loop.n_steps})"
                log.warning("run unstable: %s; keeping the last good state", reason)
                break
            if due:  # the powers of that row are the stage-1 powers (evaluated at t)
                set_powers(pending, powers[0])
                loop.rows.append(pending)
                loop.next_row = loop.t + row_every
            loop.budget.advance(dt, solver.rk.b, powers)
            loop.t += dt
            loop.n_steps += 1
            now = time.perf_counter()
            if progress and loop.n_steps % 20 == 0:
                bar.set_postfix_str(f"dt={dt:.2e}, {20 * case.n / (now - step_wall):.3g} p-steps/s")
                step_wall = now
            bar.update(dt)
            if loop.t >= next_log:
                log.info("%s N=%d: t = %.4g of %.4g (%.0f %%), dt = %.3g, %.3g particle-steps/s", case.name,
                         case.N, loop.t, t_end, 100 * loop.t / t_end, dt,
                         (loop.n_steps - log_steps) * case.n / max(now - log_wall, 1e-9))
                next_log += PROGRESS_EVERY * t_end
                log_wall, log_steps = now, loop.n_steps
            if checkpointing and loop.t < t_end - 1e-12 * t_end:
                if max_wall_s is not None and now - wall0 >= max_wall_s:
                    where = save_checkpoint()
                    raise checkpoint.Suspended(path, loop.t, t_end, where)
                if (every is not None and loop.n_steps % every == 0) or \
                        (minutes is not None and now - last_ckpt >= 60.0 * minutes):
                    save_checkpoint()
                    last_ckpt = time.perf_counter()
    finally:
        bar.close()
    # final row: powers at the final state
    _, pw = solver.rhs(solver.Y, 0)
    Y = solver.Y
    rows = loop.rows
    final = row(loop.t, rows[-1]["dt"] if rows else 0.0, _weights(solver), Y[Y_U], Y[Y_V], Y[Y_RHO], solver.rho0,
                solver.c0, pw, loop.budget)
    rows.append(final)
    if status == "unstable":
        take_snapshot(loop.t)
    wall = loop.wall_before + time.perf_counter() - wall0
    ds = _dataset(case, rows, loop.snaps, t_end, status, reason, wall, loop.n_steps, solver, code)
    if path is not None:
        io.write(ds, path)
        checkpoint.remove(path)
    return ds


def _energy_reference(solver, loop, case):
    """(E_tot at t = 0, the energy the scene holds at t = 0: E_K + E_C + E_sigma0) for the energy
    guard; from the run's first energy row when it resumes, else from the state at t = 0."""
    e_sigma0 = float(case.attrs.get("E_sigma0", 0.0))
    if loop.rows:
        first = loop.rows[0]
        return first["E_tot"], first["E_K"] + first["E_C"] + e_sigma0
    Y = solver.Y
    first = row(0.0, 0.0, _weights(solver), Y[Y_U], Y[Y_V], Y[Y_RHO], solver.rho0, solver.c0, Powers(), loop.budget)
    return first["E_tot"], first["E_K"] + first["E_C"] + e_sigma0


def _weights(solver):
    """The masses the energies are summed with: each modelled particle stands for itself and its
    mirror images (symmetry), so the energies are those of the whole scene."""
    return solver.m if solver.multiplicity == 1 else solver.multiplicity * solver.m


def _dataset(case, rows, snaps, t_end, status, reason, wall, n_steps, solver, code):
    o = case.options
    t = np.array([r["t"] for r in rows])
    data = {}
    for name, (long_name, scale) in SERIES.items():
        data[name] = ("t", np.array([r[name] for r in rows]), io.nondim(long_name, scale))
    t_snap = np.array([s[0] for s in snaps])
    Ys = np.stack([s[1] for s in snaps])  # (snapshot, 5, particle)
    fs = np.stack([s[2] for s in snaps]).astype(np.int8)
    snap_fields = {name: Ys[:, STATE.index(name)] for name in STATE.names}
    snap_fields.update(p=pressure(Ys[:, Y_RHO], o["rho0"], o["c0"]), free_surface=fs)
    for name, arr in snap_fields.items():
        long_name, scale = SNAP[name]
        data[name] = (("t_snap", "particle"), arr, io.nondim(long_name, scale))
    data["m"] = ("particle", np.tile(case.m.astype(float), solver.multiplicity), io.nondim("particle mass", "rho0 R^2"))
    ds = xr.Dataset(data, coords={
        "t": ("t", t, io.nondim("time of the energy series", "R/U_ref")),
        "t_snap": ("t_snap", t_snap, io.nondim("time of the snapshot", "R/U_ref")),
    })
    n_particle_steps = n_steps * case.n
    threads = numba.get_num_threads()
    config = dict(o, Re=case.Re, We=case.We, N=case.N, dx=case.dx, t_end=t_end, case=case.name,
                  csf_corrections=list(o["csf_corrections"]))
    attrs = {
        "case": case.name, "N": int(case.N), "dx": case.dx, "Re": case.Re, "We": case.We,
        "sigma": case.sigma, "mu": case.mu, "c0": o["c0"], "cfl": o["cfl"], "scheme": o["scheme"],
        "kernel_ratio": o["kernel_ratio"], "R_W": o["kernel_ratio"] * case.dx, "h": 0.5 * o["kernel_ratio"] * case.dx,
        "rho0": o["rho0"], "shifting": int(o["shifting"]), "ale": int(o["ale"]), "limiter": o["limiter"], "riemann_beta": o["riemann_beta"],
        "delta": o["delta"],
        "csf_corrections": ",".join(o["csf_corrections"]) or "none",
        "initial_pressure": o["initial_pressure"], "t_end": t_end, "status": status,
        "status_reason": reason, "wall_time_s": wall, "n_steps": int(n_steps),
        "n_particles": int(case.n), "symmetry": o["symmetry"],
        "n_particles_whole": int(case.n * solver.multiplicity),
        "particle_steps_per_s": n_particle_steps / wall if wall > 0 else 0.0,
        "threads": int(threads), "n_neighbour_rebuilds": int(solver.n_rebuilds),
        "c0_dt_over_h_limit": solver.c0_dt_over_h_max,
        "rhodsph_version": __version__, "code_version": code, "config_json": json.dumps(config),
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
