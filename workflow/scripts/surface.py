"""Snakemake script: the level-set surface dataset of one run (rhodsph.levelset)."""
import logging

from rhodsph import levelset

sm = snakemake  # noqa: F821 (injected by Snakemake)
logging.basicConfig(filename=sm.log[0], level=logging.INFO, format="%(asctime)s %(levelname)s %(name)s: %(message)s")
levelset.main_levelset(sm.input[0], sm.output[0])
logging.info("wrote %s", sm.output[0])
