"""Snakemake script: the validation runs of one reference and scheme, every N one after the other
in this process: each scene built (rhodsph.validation.build) and run with rhodsph.simulate to the
reference's t_end (rhodsph.validation.run_length)."""
from joblog import set_threads, setup

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = setup(sm)

import rhodsph  # noqa: E402
from rhodsph import validation  # noqa: E402

threads = set_threads(sm, log)
p = sm.params
if len(p.N) != len(sm.output):
    raise RuntimeError(f"{len(p.N)} resolutions for {len(sm.output)} outputs")
t_end, snapshots = validation.run_length(p.reference)
for N, path in zip(p.N, sm.output):
    case = validation.build(p.reference, N, scheme=p.scheme, **p.options)
    run = rhodsph.simulate(case, t_end=t_end, snapshots=snapshots, path=path, threads=threads, progress=False)
    a = run.attrs
    log.info("%s N=%d scheme=%s: %s %s; %d steps in %.1f s; %s", p.reference, N, p.scheme, a["status"],
             a["status_reason"], a["n_steps"], a["wall_time_s"], validation.measure(run))
