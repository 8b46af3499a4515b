"""Snakemake script: build one case from params and write case.nc (as `rhodsph case` does)."""
from joblog import setup

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = setup(sm)

import jobcase  # noqa: E402 (after the log set-up, so an import error is logged)
from rhodsph import io  # noqa: E402

p = sm.params.case
case = jobcase.build(p, sm.params.N)
ds = io.stamp(case.to_dataset(), f"rhodsph case: {case.name}, N = {case.N}")
ds.attrs["workflow_version"] = sm.params.version
io.write(ds, sm.output[0])
log.info("wrote %s: %s N=%d, %d particles, Re=%g We=%g, options %s", sm.output[0], case.name, case.N,
         case.n, case.Re, case.We, p["options"])
