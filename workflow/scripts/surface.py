"""Snakemake script: the level-set surface dataset of one run (rhodsph.levelset)."""
from joblog import setup

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = setup(sm)

from rhodsph import levelset  # noqa: E402 (after the log set-up, so an import error is logged)

levelset.main_levelset(sm.input[0], sm.output[0])
log.info("wrote %s", sm.output[0])
