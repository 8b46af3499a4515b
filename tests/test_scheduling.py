"""workflow/scheduling.py: Snakemake's scheduler keeps one pending re-evaluation timer instead of
adding a self-renewing one at every job end, so its passes grow with wall time, not with the
square of the jobs done."""
from __future__ import annotations

import re
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "workflow"))
import scheduling  # noqa: E402


class _Scheduler:
    """The part of JobScheduler the method uses: the semaphore its passes wait on."""

    def _schedule_reevalutation(self, delay):  # Snakemake's: a new timer at every call
        threading.Timer(delay, self._open_jobs.release).start()

    def __init__(self):
        self._open_jobs = threading.Semaphore(0)


def test_many_requests_while_one_is_pending_release_the_scheduler_once_then_rearm():
    assert scheduling.coalesce_reevaluation_timers(_Scheduler)
    s = _Scheduler()
    for _ in range(50):
        s._schedule_reevalutation(0.2)
    assert threading.active_count() <= 3  # one timer, not fifty
    assert not s._open_jobs.acquire(timeout=0.1)  # not before its delay
    assert s._open_jobs.acquire(timeout=1.0)  # once at the end of it
    assert not s._open_jobs.acquire(timeout=0.4)  # and only once
    s._schedule_reevalutation(0.05)  # the pass it triggered arms the next one
    assert s._open_jobs.acquire(timeout=1.0)


def test_a_request_due_earlier_than_the_pending_one_is_not_held_back_by_it():
    scheduling.coalesce_reevaluation_timers(_Scheduler)
    s = _Scheduler()
    s._schedule_reevalutation(5.0)  # the queue-input wait
    s._schedule_reevalutation(0.1)  # the rate limiter's
    assert s._open_jobs.acquire(timeout=1.0)


def test_the_timer_is_a_daemon_so_snakemake_does_not_wait_for_it_at_exit():
    s = _Scheduler()
    scheduling.coalesce_reevaluation_timers(_Scheduler)
    before = set(threading.enumerate())
    s._schedule_reevalutation(30.0)
    new = [t for t in threading.enumerate() if t not in before]
    assert len(new) == 1 and new[0].daemon


def test_it_replaces_snakemakes_method_once():
    from snakemake.scheduling.job_scheduler import JobScheduler

    assert scheduling.coalesce_reevaluation_timers()
    method = JobScheduler._schedule_reevalutation
    assert getattr(method, scheduling.PATCHED)
    assert scheduling.coalesce_reevaluation_timers()
    assert JobScheduler._schedule_reevalutation is method


SNAKEFILE = """
import sys
sys.path.insert(0, {workflow!r})
if {fix}:
    from scheduling import coalesce_reevaluation_timers
    coalesce_reevaluation_timers()
rule all:
    input: expand("out/{{i}}.txt", i=range({jobs}))
rule one:
    output: "out/{{i}}.txt"
    shell: "sleep {sleep}; touch {{output}}"
"""


def _start(tmp_path, fix, jobs, sleep):
    """Snakemake on `jobs` jobs of `sleep` seconds, one at a time, at its default re-evaluation
    timespan (1 s), with the coalescing method or without it."""
    d = tmp_path / ("fix" if fix else "stock")
    d.mkdir()
    (d / "Snakefile").write_text(SNAKEFILE.format(workflow=str(REPO / "workflow"), fix=fix, jobs=jobs, sleep=sleep))
    return subprocess.Popen([sys.executable, "-m", "snakemake", "-j1", "--verbose", "--scheduler", "greedy", "all"],
                            cwd=d, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def _passes(proc):
    """Scheduler passes (its 'Ready jobs' debug lines) of a finished run."""
    out, _ = proc.communicate(timeout=300)
    assert proc.returncode == 0, out[-2000:]
    return len(re.findall(r"Ready jobs", out))


def test_the_scheduler_passes_grow_with_wall_time_not_with_the_jobs_done(tmp_path):
    jobs, sleep = 10, 1.0
    t0 = time.perf_counter()
    fixed, stock = _start(tmp_path, True, jobs, sleep), _start(tmp_path, False, jobs, sleep)  # side by side
    fixed = _passes(fixed)
    wall = time.perf_counter() - t0
    stock = _passes(stock)
    # one timer: at most a pass a second plus one per job end (measured 16 for 8 jobs)
    assert fixed <= wall + jobs + 5
    # Snakemake's own (9.27.1): after k job ends k timers, a pass a second each (measured 37 for 8
    # jobs). A Snakemake that keeps one timer itself makes workflow/scheduling.py unneeded.
    if stock <= 1.8 * fixed:
        pytest.skip(f"this Snakemake no longer multiplies its timers ({stock} passes against {fixed})")
