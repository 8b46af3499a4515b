"""The logging set-up every workflow script shares: records go to the rule's log file
(snakemake.log[0]), and an uncaught exception is written there with its traceback before the
job fails, so the log says why (Snakemake itself keeps only the script's exit status).

    from joblog import setup
    log = setup(snakemake)

Snakemake puts this folder on sys.path for the scripts in it.
"""
import logging
import sys

FORMAT = "%(asctime)s %(levelname)s %(name)s: %(message)s"


def setup(sm, level=logging.INFO):
    """Log to ``sm.log[0]`` and send uncaught exceptions there; returns the script's logger."""
    logging.basicConfig(filename=sm.log[0], level=level, format=FORMAT, force=True)
    logging.getLogger("matplotlib").setLevel(logging.WARNING)
    previous = sys.excepthook

    def log_uncaught(kind, value, tb):
        if not issubclass(kind, KeyboardInterrupt):
            logging.getLogger("rhodsph.workflow").critical("uncaught exception, the job fails",
                                                           exc_info=(kind, value, tb))
        previous(kind, value, tb)

    sys.excepthook = log_uncaught
    return logging.getLogger("rhodsph.workflow")
