"""Snakemake script: the animation of one run (rhodsph.movie, as `rhodsph movie`)."""
from joblog import setup

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = setup(sm)

from rhodsph.movie import movie  # noqa: E402 (after the log set-up, so an import error is logged)

info = movie(sm.input[0], sm.output[0], colour=sm.params.colour, progress=False)
if info["output"] != sm.output[0]:
    raise RuntimeError(f"movie written to {info['output']}, not {sm.output[0]}")
log.info("wrote %s: %d frames (%s)", info["output"], info["frames"], info["format"])
