"""Snakemake script: the error dataset of one validation reference (rhodsph.validation)."""
from joblog import setup

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = setup(sm)

from rhodsph import io, validation  # noqa: E402 (after the log set-up, so an import error is logged)

ds = validation.validation_dataset([io.read(p) for p in sm.input])
io.write(ds, sm.output[0])
for i, s in enumerate(ds["scheme"].values):
    log.info("%s %s: N %s, error %s, particle-steps %s, wall %s s", ds.attrs["validation_reference"], s,
             list(ds["N"].values), [f"{v:.3g}" for v in ds["error"].values[i]],
             list(ds["particle_steps"].values[i]), [f"{v:.1f}" for v in ds["wall_time_s"].values[i]])
