"""What the workflow's run scripts share: one case from the workflow's case parameters
(common.smk's case_params: scene, Re, We, scene_args, options), its case file, and a run that
resumes from its checkpoints."""
import logging

import rhodsph
from rhodsph import cases, checkpoint

log = logging.getLogger("rhodsph.workflow")


def build(p, N):
    """The case of parameters ``p`` at resolution ``N`` (rhodsph.cases.build)."""
    return cases.build(p["scene"], N=int(N), Re=p["Re"], We=p["We"], **p["scene_args"], **p["options"])


def write_case(case, path, version):
    """The case file of a production run (what `rhodsph case` writes), with the workflow's version."""
    case.write(path, workflow_version=version)


def simulate_resuming(case, path, **kw):
    """rhodsph.simulate(case, path=path, resume=True, **kw): continues from the newest valid
    checkpoint beside ``path``; checkpoints left by a run with other parameters are discarded
    (the job reruns because they changed) and the run starts from t = 0."""
    try:
        return rhodsph.simulate(case, path=path, resume=True, **kw)
    except checkpoint.Mismatch as exc:
        log.warning("%s; discarding those checkpoints and starting from t = 0", exc)
        checkpoint.remove(path)
        return rhodsph.simulate(case, path=path, resume=True, **kw)
