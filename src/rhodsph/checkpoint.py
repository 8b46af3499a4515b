"""Checkpoints of a run: everything needed to continue it bit for bit.

A checkpoint holds the solver state in its own particle order (positions, velocities, densities,
masses, the particle ids of the cell reordering, the neighbour list and the positions it was
built at, the connected pieces and the shifting speed the next neighbour-list check reads), the
simulated time, the step count, the energy integrals, the rows of the energy series and the
snapshots taken so far, and the fingerprint of what made it: the case (its particles, options,
Re, We, N), t_end, the snapshot count and the code version (provenance.code_version).

Files live in ``<run>.ckpt/`` beside the run dataset, named by step (``step-00001234.npz``); each
is written to a temporary name, fsynced and renamed, and only the newest ``KEEP`` are kept, so a
job killed at any instant leaves at least one complete checkpoint (or none yet). Every array is
covered by a SHA-256 digest stored with it: a damaged file is detected, reported and skipped in
favour of the older one; a checkpoint of another case, option set or code version is refused
with a sentence naming what differs, never silently used.
"""
from __future__ import annotations

import hashlib
import json
import logging
import os
import shutil
import tempfile
import zipfile
from pathlib import Path

import numpy as np

from . import faults
from .errors import InputError
from .io import umask_mode

log = logging.getLogger(__name__)

FORMAT = 1
KEEP = 2  # checkpoints kept: the newest and the one before it
SUFFIX = ".ckpt"
DEFAULT_EVERY_MINUTES = 10.0  # wall-clock minutes between checkpoints when none is asked for


class Suspended(Exception):
    """A run stopped on purpose (its wall-time budget, max_wall_s) after writing a checkpoint:
    call simulate again with resume=True (rhodsph run --resume) to continue it."""

    def __init__(self, path, t, t_end, where):
        super().__init__(f"run {path} suspended at t = {t:.6g} of {t_end:.6g} with a checkpoint in "
                         f"{where}; resume it to continue")
        self.path, self.t, self.t_end, self.checkpoint = path, t, t_end, where


class Mismatch(InputError):
    """A checkpoint made by another run (case, options, t_end, snapshots or code) than this one."""


def folder(path):
    """The checkpoint folder of the run dataset at ``path``."""
    path = Path(path)
    return path.with_name(path.name + SUFFIX)


def fingerprint(case, t_end, snapshots, code):
    """What a checkpoint must match to be continued: a dict of strings and numbers."""
    h = hashlib.sha256()
    for name in ("x", "y", "u", "v", "rho", "m"):
        h.update(np.ascontiguousarray(getattr(case, name), dtype=np.float64).tobytes())
    return {
        "case": case.name, "N": int(case.N), "Re": float(case.Re), "We": float(case.We),
        "n_particles": int(case.n), "particles": h.hexdigest()[:16],
        "options": json.dumps({k: list(v) if isinstance(v, tuple) else v for k, v in sorted(case.options.items())}),
        "t_end": float(t_end), "snapshots": int(snapshots), "code": code,
    }


def _digest(arrays):
    h = hashlib.sha256()
    for name in sorted(arrays):
        a = np.ascontiguousarray(arrays[name])
        h.update(name.encode())
        h.update(str(a.dtype).encode())
        h.update(str(a.shape).encode())
        h.update(a.tobytes())
    return h.hexdigest()


def _fsync_dir(d):
    try:
        fd = os.open(d, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def write(path, meta, arrays):
    """Write one checkpoint for the run dataset at ``path`` atomically and prune old ones.

    ``meta``: JSON-able dict (fingerprint, scalars of the loop); ``arrays``: name -> ndarray.
    Returns the checkpoint's path.
    """
    d = folder(path)
    d.mkdir(parents=True, exist_ok=True)
    step = int(meta["n_steps"])
    final = d / f"step-{step:010d}.npz"
    meta = dict(meta, format=FORMAT, digest=_digest(arrays))
    payload = dict(arrays, meta=np.frombuffer(json.dumps(meta, sort_keys=True).encode(), dtype=np.uint8))
    fd, tmp = tempfile.mkstemp(prefix=".step-", suffix=".part", dir=d)
    try:
        with os.fdopen(fd, "wb") as f:
            if faults.due("kill-in-checkpoint"):
                _fault_half_write(f, payload)
            np.savez(f, **payload)
            f.flush()
            os.fsync(f.fileno())
        umask_mode(tmp)
        os.replace(tmp, final)
        _fsync_dir(d)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    for old in sorted(d.glob("step-*.npz"))[:-KEEP]:
        old.unlink()
    if faults.due("kill-after-checkpoint"):
        faults.kill()
    return final


def _fault_half_write(f, payload):
    """faults "kill-in-checkpoint": write half of this checkpoint, then SIGKILL."""
    import io as _io

    buf = _io.BytesIO()
    np.savez(buf, **payload)
    data = buf.getvalue()
    f.write(data[: len(data) // 2])
    f.flush()
    os.fsync(f.fileno())
    faults.kill()


def _load_one(p):
    """(meta, arrays) of one checkpoint file; raises ValueError if it is damaged."""
    try:
        with np.load(p, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
    except (OSError, ValueError, zipfile.BadZipFile, EOFError, KeyError) as exc:
        raise ValueError(f"cannot be read ({type(exc).__name__}: {exc})") from exc
    if "meta" not in arrays:
        raise ValueError("has no metadata")
    try:
        meta = json.loads(arrays.pop("meta").tobytes().decode())
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ValueError(f"has unreadable metadata ({exc})") from exc
    if meta.get("format") != FORMAT:
        raise ValueError(f"is of format {meta.get('format')!r}, this rhodsph reads {FORMAT}")
    if meta.get("digest") != _digest(arrays):
        raise ValueError("fails its checksum (truncated or altered)")
    return meta, arrays


def load(path, expected):
    """The newest valid checkpoint of the run at ``path`` as (meta, arrays), or None if there is none.

    Damaged files are reported and skipped (the older one is used); a checkpoint whose
    fingerprint differs from ``expected`` raises InputError naming each difference.
    """
    d = folder(path)
    files = sorted(d.glob("step-*.npz"), reverse=True) if d.is_dir() else []
    damaged = []
    for p in files:
        try:
            meta, arrays = _load_one(p)
        except ValueError as exc:
            log.warning("checkpoint %s %s: skipped", p, exc)
            damaged.append(f"{p.name} {exc}")
            continue
        diff = [f"{k}: checkpoint {meta['fingerprint'].get(k)!r}, this run {v!r}"
                for k, v in expected.items() if meta["fingerprint"].get(k) != v]
        if diff:
            raise Mismatch(f"checkpoint {p} was made by another run and is not used ("
                             + "; ".join(diff) + f"); remove {d} to start over")
        return meta, arrays
    if damaged:
        raise InputError(f"no valid checkpoint in {d}: " + "; ".join(damaged) + f"; remove {d} to start over")
    return None


def remove(path):
    """Remove the checkpoints of a run (once its dataset is complete)."""
    d = folder(path)
    if d.is_dir():
        shutil.rmtree(d)
