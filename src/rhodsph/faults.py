"""Fault injection for the tests of killed runs: RHODSPH_FAULT names a point where the process
SIGKILLs itself, so a test can kill a run at an exact instant (mid-run, half-way through a
checkpoint write, just before the final dataset is renamed into place). Unset in normal use:
every call is then one string comparison.

    RHODSPH_FAULT=kill-after-checkpoint:K   after the K-th checkpoint is complete
    RHODSPH_FAULT=kill-in-checkpoint:K      half-way through writing the K-th checkpoint
    RHODSPH_FAULT=kill-in-final-write       the run dataset written to its temporary name, not renamed
"""
from __future__ import annotations

import os
import signal

FAULT = os.environ.get("RHODSPH_FAULT", "")
_count = {}


def due(point):
    """True when the fault ``point`` is asked for and this is the occurrence it names."""
    if not FAULT:
        return False
    name, _, k = FAULT.partition(":")
    if name != point:
        return False
    _count[point] = _count.get(point, 0) + 1
    return not k or _count[point] == int(k)


def kill():
    os.kill(os.getpid(), signal.SIGKILL)
