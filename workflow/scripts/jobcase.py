"""One case from the workflow's case parameters (common.smk's case_params: scene, Re, We,
scene_args, options), as the case and stability_run scripts both build it."""
from rhodsph import cases


def build(p, N):
    """The case of parameters ``p`` at resolution ``N`` (rhodsph.cases.build)."""
    return cases.build(p["scene"], N=int(N), Re=p["Re"], We=p["We"], **p["scene_args"], **p["options"])
