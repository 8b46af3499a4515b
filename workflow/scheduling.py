"""One pending re-evaluation timer in Snakemake's job scheduler, instead of one more per job end.

Snakemake's scheduler (``snakemake.scheduling.job_scheduler.JobScheduler``, read in 9.27.1) loops
once per release of its semaphore ``_open_jobs``. Every pass that leaves ready jobs waiting (for
cores, or for the job rate limiter, which is always on: ``--max-jobs-per-timespan`` defaults to
100/1s) starts a ``threading.Timer`` that releases the semaphore again after the rate limiter's
timespan. A job's end also releases it, and the pass that follows starts a timer of its own, so
each job end adds one self-renewing timer chain: after k job ends with jobs still waiting, the
scheduler runs k passes a second (each one re-reads the ready jobs' resources and input sizes,
and starts an asyncio loop). Measured on this workflow: docs/performance.md, "Snakemake's own
CPU".

``coalesce_reevaluation_timers`` replaces the method that starts those timers by one that keeps
at most one timer pending per scheduler. A request due no earlier than the pending timer relies
on it: that timer fires, clears itself, and the pass it triggers arms the next one if jobs are
still waiting, so the rate limiter's re-evaluation happens as often as Snakemake means it to (once per
timespan) and no pass is lost. A request due earlier (the rate limiter's 1 s while the 10 s
queue-input wait is pending) starts its own timer. The timers are daemon threads: Snakemake does
not wait a timespan for them at exit.
"""
from __future__ import annotations

import threading
import time

PATCHED = "_rhodsph_one_pending_timer"  # marks the replaced method (applied once per process)


def _schedule_reevaluation_once(self, delay) -> None:
    """Release ``self._open_jobs`` after ``delay`` seconds, unless a release is already pending
    at that time or earlier."""
    lock = self.__dict__.setdefault("_rhodsph_timer_lock", threading.Lock())
    due = time.monotonic() + float(delay)
    with lock:
        pending = self.__dict__.get("_rhodsph_timer_due")
        if pending is not None and pending <= due:
            return
        self._rhodsph_timer_due = due

    def fire():
        with lock:  # cleared before the release, so the pass it triggers may arm the next one
            if self.__dict__.get("_rhodsph_timer_due") == due:
                self._rhodsph_timer_due = None
        self._open_jobs.release()

    timer = threading.Timer(delay, fire)
    timer.daemon = True
    timer.start()


setattr(_schedule_reevaluation_once, PATCHED, True)


def coalesce_reevaluation_timers(scheduler_class=None) -> bool:
    """Install the one-pending-timer method on Snakemake's JobScheduler (or ``scheduler_class``).
    Returns whether the method is now the coalescing one; a Snakemake without that method (a
    version that schedules otherwise) is left as it is."""
    if scheduler_class is None:
        try:
            from snakemake.scheduling.job_scheduler import JobScheduler as scheduler_class
        except ImportError:
            return False
    current = getattr(scheduler_class, "_schedule_reevalutation", None)  # Snakemake's spelling
    if current is None:
        return False
    if not getattr(current, PATCHED, False):
        scheduler_class._schedule_reevalutation = _schedule_reevaluation_once
    return True
