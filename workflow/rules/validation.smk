# validation: analytic references (rhodsph.validation) run at every configured N and scheme,
# measured against their exact answers; one dataset per reference of error against cost
# (wall time, particle-steps), drawn by the speed-accuracy figure.
#   elliptical-drop        Monaghan's ODE for the semi-axes (inviscid, no surface tension)
#   capillary-oscillation  2D Lamb frequency and linear viscous damping of mode 2
#   static-drop            Laplace pressure sigma/R

from rhodsph.validation import REFERENCES


wildcard_constraints:
    reference="|".join(re.escape(r) for r in REFERENCES),


rule validation_run:
    """The validation runs of one reference scene and scheme: every configured N, one after the
    other in one process (each run takes seconds; a job each would spend as long starting Python
    and loading numba's cache)."""
    output:
        validation_batch_runs(),
    params:
        reference=lambda w: w.reference,
        scheme=lambda w: w.scheme,
        N=[int(n) for n in config["validation"]["N"]],
        options=validation_options(),
        version=validation_version(),
    log:
        out(VAL_BATCH, "logs", "runs.log"),
    benchmark:
        out(VAL_BATCH, "benchmarks", "runs.tsv")
    threads: 1
    resources:
        mem_mb=1000,
        runtime=lambda w: sum(validation_runtime(w.reference, n) for n in config["validation"]["N"]),
    conda:
        "../envs/rhodsph.yaml"
    script:
        "../scripts/validation_run.py"


rule validation_errors:
    """The error dataset of one reference: every scheme and N (dims scheme, N)."""
    input:
        lambda w: validation_runs(w.reference),
    output:
        out("validation", "{reference}", "validation.nc"),
    params:
        version=validation_version(),
    log:
        out("validation", "{reference}", "logs", "validation.log"),
    benchmark:
        out("validation", "{reference}", "benchmarks", "validation.tsv")
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    conda:
        "../envs/rhodsph.yaml"
    script:
        "../scripts/validation.py"
