"""Snakemake script: run one case file to t_end (rhodsph.simulate). An unstable run is recorded
in the dataset (status, status_reason) and the job still succeeds.

The run checkpoints beside its output and resumes from the newest valid checkpoint when the job
is started again (a crash, a kill, a SLURM requeue, the next segment of a long run); checkpoints
left by a run with other parameters are discarded (the job reruns because they changed). A run
that reaches max_wall_s stops with a checkpoint and exits 3, so Snakemake resubmits it (retries).
"""
import sys

from joblog import setup

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = setup(sm)

import numba  # noqa: E402 (after the log set-up, so an import error is logged)

import jobcase  # noqa: E402
from rhodsph import checkpoint, io  # noqa: E402
from rhodsph.cases import Case  # noqa: E402

SUSPENDED = 3  # exit status of a segment that stopped at its wall-time budget with a checkpoint

numba.set_num_threads(sm.threads)  # Snakemake sets OMP_NUM_THREADS, not numba's
case = Case.from_dataset(io.read(sm.input[0]))
try:
    run = jobcase.simulate_resuming(case, sm.output[0], t_end=sm.params.t_end, snapshots=sm.params.snapshots,
                                    threads=sm.threads, progress=False,
                                    checkpoint_minutes=sm.params.checkpoint_minutes, max_wall_s=sm.params.max_wall_s)
except checkpoint.Suspended as exc:
    log.info("%s: the job exits %d and is resubmitted to continue", exc, SUSPENDED)
    sys.exit(SUSPENDED)
a = run.attrs
log.info("%s N=%d scheme=%s: %s %s; %d steps in %.1f s (%.3g particle-steps/s, %d threads)",
         a["case"], a["N"], a["scheme"], a["status"], a["status_reason"], a["n_steps"],
         a["wall_time_s"], a["particle_steps_per_s"], a["threads"])
