"""Snakemake script: the stability-map dataset from the short runs."""
import logging

from rhodsph import figures, io

sm = snakemake  # noqa: F821 (injected by Snakemake)
logging.basicConfig(filename=sm.log[0], level=logging.INFO, format="%(asctime)s %(levelname)s %(name)s: %(message)s")
ds = figures.stability_dataset(list(sm.input), schemes=sm.params.schemes, N=sm.params.N, c0=sm.params.c0,
                              cfl=sm.params.cfl, t_end=sm.params.t_end)
io.write(ds, sm.output[0])
logging.info("wrote %s: %d runs, %d unstable", sm.output[0], int(ds["stable"].size),
             int((ds["stable"] == 0).sum()))
