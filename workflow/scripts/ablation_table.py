"""Snakemake script: the CSF ablation table as markdown (rhodsph.ablation)."""
from joblog import setup

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = setup(sm)

import os  # noqa: E402 (after the log set-up, so an import error is logged)
from pathlib import Path  # noqa: E402

from rhodsph import ablation  # noqa: E402
from rhodsph.figures import _classify  # noqa: E402

found = _classify(list(sm.input))
out = Path(sm.output[0])
tmp = out.with_name(out.name + ".part")  # written whole, then renamed: never a half-written table
tmp.write_text(ablation.markdown(ablation.table(found["energy"], found["run"])))
os.replace(tmp, out)
log.info("wrote %s", out)
