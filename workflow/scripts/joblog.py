"""The logging set-up every workflow script shares: records go to the rule's log file
(snakemake.log[0]), and an uncaught exception is written there with its traceback before the
job fails, so the log says why (Snakemake itself keeps only the script's exit status).

    from joblog import setup, set_threads
    log = setup(snakemake)
    threads = set_threads(snakemake, log)   # scripts that run the solver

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


def set_threads(sm, log):
    """Give numba the rule's ``sm.threads`` and return the count it got. Snakemake sets
    OMP_NUM_THREADS, not numba's. Where the environment caps numba lower (NUMBA_NUM_THREADS),
    the job runs on that many and says so in its log instead of failing: the solver's results do
    not depend on the thread count (gather loops, no atomics), only its wall time does."""
    import numba

    cap = int(numba.config.NUMBA_NUM_THREADS)
    threads = min(int(sm.threads), cap)
    if threads < sm.threads:
        log.warning("the rule asks for %d threads; NUMBA_NUM_THREADS=%d caps numba at %d, so the job runs on %d",
                    sm.threads, cap, cap, threads)
    numba.set_num_threads(threads)
    return threads
