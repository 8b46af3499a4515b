"""Snakemake script: build one production case from params, write it to case.nc, and run it to
t_end (rhodsph.simulate). An unstable run is recorded in the dataset (status, status_reason) and
the job still succeeds.

The run checkpoints beside its output and resumes from the newest valid checkpoint when the job
is started again (a crash, a kill, a SLURM requeue, the next segment of a long run); checkpoints
left by a run with other parameters are discarded (the job reruns because they changed). A run
that reaches max_wall_s stops with a checkpoint and exits 3, so Snakemake resubmits it (retries).
"""
import sys

from joblog import set_threads, setup

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = setup(sm)

import jobcase  # noqa: E402
from rhodsph import checkpoint  # noqa: E402

SUSPENDED = 3  # exit status of a segment that stopped at its wall-time budget with a checkpoint

threads = set_threads(sm, log)
case = jobcase.build(sm.params.case, sm.params.N)
jobcase.write_case(case, sm.output.case, sm.params.version)
log.info("wrote %s: %s N=%d, %d particles, Re=%g We=%g, options %s", sm.output.case, case.name, case.N,
         case.n, case.Re, case.We, sm.params.case["options"])
try:
    run = jobcase.simulate_resuming(case, sm.output.run, t_end=sm.params.t_end, snapshots=sm.params.snapshots,
                                    threads=threads, progress=False,
                                    checkpoint_minutes=sm.params.checkpoint_minutes, max_wall_s=sm.params.max_wall_s)
except checkpoint.Suspended as exc:
    log.info("%s: the job exits %d and is resubmitted to continue", exc, SUSPENDED)
    sys.exit(SUSPENDED)
a = run.attrs
log.info("%s N=%d scheme=%s: %s %s; %d steps in %.1f s (%.3g particle-steps/s, %d threads)",
         a["case"], a["N"], a["scheme"], a["status"], a["status_reason"], a["n_steps"],
         a["wall_time_s"], a["particle_steps_per_s"], a["threads"])
