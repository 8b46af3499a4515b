"""Snakemake script: the stability-map dataset from the short runs."""
from joblog import setup

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = setup(sm)

from rhodsph import datasets, io  # noqa: E402 (after the log set-up, so an import error is logged)

ds = datasets.stability_dataset_from_files(list(sm.input), schemes=sm.params.schemes, N=sm.params.N,
                                           c0=sm.params.c0, cfl=sm.params.cfl, t_end=sm.params.t_end)
ds.attrs["workflow_version"] = sm.params.version
io.write(ds, sm.output[0])
log.info("wrote %s: %d runs, %d unstable", sm.output[0], int(ds["stable"].size),
         int((ds["stable"] == 0).sum()))
