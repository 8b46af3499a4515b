"""Snakemake script: merge the runs and surfaces of one case and variant along N."""
import logging

from rhodsph import figures, io

sm = snakemake  # noqa: F821 (injected by Snakemake)
logging.basicConfig(filename=sm.log[0], level=logging.INFO, format="%(asctime)s %(levelname)s %(name)s: %(message)s")
ds = figures.energy_dataset(list(sm.input.runs), list(sm.input.surfaces), n_t=sm.params.n_t,
                            label=sm.params.case, variant=sm.params.variant)
ds.attrs["workflow_version"] = sm.params.version
io.write(ds, sm.output[0])
logging.info("wrote %s: N = %s", sm.output[0], list(ds["N"].values))
