"""Snakemake script: draw one figure (rhodsph.figures.draw) in every configured format."""
import logging

import matplotlib

matplotlib.use("Agg")
from rhodsph import figures  # noqa: E402

sm = snakemake  # noqa: F821 (injected by Snakemake)
logging.basicConfig(filename=sm.log[0], level=logging.INFO, format="%(asctime)s %(levelname)s %(name)s: %(message)s")
logging.getLogger("matplotlib").setLevel(logging.WARNING)
figures.draw(sm.params.name, list(sm.input), list(sm.output), **sm.params.options)
logging.info("drew %s", ", ".join(sm.output))
