"""Snakemake script: run one case file to t_end (rhodsph.simulate). An unstable run is recorded
in the dataset (status, status_reason) and the job still succeeds."""
import logging

import numba

import rhodsph
from rhodsph import io
from rhodsph.cases import Case

sm = snakemake  # noqa: F821 (injected by Snakemake)
logging.basicConfig(filename=sm.log[0], level=logging.INFO, format="%(asctime)s %(levelname)s %(name)s: %(message)s")
numba.set_num_threads(sm.threads)  # Snakemake sets OMP_NUM_THREADS, not numba's
case = Case.from_dataset(io.read(sm.input[0]))
run = rhodsph.simulate(case, t_end=sm.params.t_end, snapshots=sm.params.snapshots, path=sm.output[0],
                       threads=sm.threads, progress=False)
a = run.attrs
logging.info("%s N=%d scheme=%s: %s %s; %d steps in %.1f s (%.3g particle-steps/s, %d threads)",
             a["case"], a["N"], a["scheme"], a["status"], a["status_reason"], a["n_steps"],
             a["wall_time_s"], a["particle_steps_per_s"], a["threads"])
