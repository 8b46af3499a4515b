"""Snakemake script: the stability map's short runs of one scene, scheme and N, one after the
other in this process (numba's cache is loaded once): each (c0, cfl) built from its parameters
and run with rhodsph.simulate to the scene's t_end, keeping the first and the last state. An
unstable run is recorded in its dataset and the job still succeeds; a killed job resumes each
run from its checkpoint."""
from joblog import set_threads, setup

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = setup(sm)

import jobcase  # noqa: E402

threads = set_threads(sm, log)
p = sm.params
if len(p.cases) != len(sm.output):
    raise RuntimeError(f"{len(p.cases)} stability cases for {len(sm.output)} outputs")
for params, path in zip(p.cases, sm.output):
    case = jobcase.build(params, p.N)
    run = jobcase.simulate_resuming(case, path, t_end=p.t_end, snapshots=1, threads=threads, progress=False,
                                    checkpoint_minutes=p.checkpoint_minutes)
    a = run.attrs
    log.info("%s N=%d scheme=%s c0=%g cfl=%g: %s %s; %d steps in %.1f s", a["case"], a["N"], a["scheme"],
             params["options"]["c0"], params["options"]["cfl"], a["status"], a["status_reason"],
             a["n_steps"], a["wall_time_s"])
