"""Snakemake script: merge the runs and surfaces of one case and variant along N."""
from joblog import setup

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = setup(sm)

from rhodsph import datasets, io  # noqa: E402 (after the log set-up, so an import error is logged)

ds = datasets.energy_dataset_from_files(list(sm.input.runs), list(sm.input.surfaces), n_t=sm.params.n_t,
                                        label=sm.params.case, variant=sm.params.variant)
ds.attrs["workflow_version"] = sm.params.version
io.write(ds, sm.output[0])
log.info("wrote %s: N = %s", sm.output[0], list(ds["N"].values))
