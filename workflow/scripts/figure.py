"""Snakemake script: draw one figure (rhodsph.figures.draw) in every configured format."""
from joblog import setup

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = setup(sm)

import matplotlib  # noqa: E402 (after the log set-up, so an import error is logged)

matplotlib.use("Agg")
from rhodsph import figures  # noqa: E402

figures.draw(sm.params.name, list(sm.input), list(sm.output), **sm.params.options)
log.info("drew %s", ", ".join(sm.output))
