"""Snakemake script: build one case from params and write case.nc (as `rhodsph case` does)."""
import logging

from rhodsph import cases, io

sm = snakemake  # noqa: F821 (injected by Snakemake)
logging.basicConfig(filename=sm.log[0], level=logging.INFO, format="%(asctime)s %(levelname)s %(message)s")
p = sm.params.case
case = cases.build(p["scene"], N=sm.params.N, Re=p["Re"], We=p["We"], **p["scene_args"], **p["options"])
ds = io.stamp(case.to_dataset(), f"rhodsph case: {case.name}, N = {case.N}")
ds.attrs["workflow_version"] = sm.params.version
io.write(ds, sm.output[0])
logging.info("wrote %s: %s N=%d, %d particles, Re=%g We=%g, options %s", sm.output[0], case.name, case.N,
             case.n, case.Re, case.We, p["options"])
