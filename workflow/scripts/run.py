"""Snakemake script: run one case file to t_end (rhodsph.simulate). An unstable run is recorded
in the dataset (status, status_reason) and the job still succeeds."""
from joblog import setup

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = setup(sm)

import numba  # noqa: E402 (after the log set-up, so an import error is logged)

import rhodsph  # noqa: E402
from rhodsph import io  # noqa: E402
from rhodsph.cases import Case  # noqa: E402

numba.set_num_threads(sm.threads)  # Snakemake sets OMP_NUM_THREADS, not numba's
case = Case.from_dataset(io.read(sm.input[0]))
run = rhodsph.simulate(case, t_end=sm.params.t_end, snapshots=sm.params.snapshots, path=sm.output[0],
                       threads=sm.threads, progress=False)
a = run.attrs
log.info("%s N=%d scheme=%s: %s %s; %d steps in %.1f s (%.3g particle-steps/s, %d threads)",
         a["case"], a["N"], a["scheme"], a["status"], a["status_reason"], a["n_steps"],
         a["wall_time_s"], a["particle_steps_per_s"], a["threads"])
