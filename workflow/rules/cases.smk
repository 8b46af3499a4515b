# case: build a scene (particles, scene constants, run options) and write it to case.nc.


wildcard_constraints:
    case="|".join(re.escape(c) for c in config["cases"]),
    variant="|".join(re.escape(v) for v in config["variants"]),
    scheme="|".join(re.escape(s) for s in SCHEMES),
    N=r"\d+",
    c0=r"[0-9.e+-]+",
    cfl=r"[0-9.e+-]+",


rule case:
    """The initial particles of one case, variant and resolution."""
    output:
        out(RUN, "case.nc"),
    params:
        case=lambda w: case_params(w.case, w.variant),
        N=lambda w: int(w.N),
        version=package_version(),
    log:
        out(RUN, "logs", "case.log"),
    benchmark:
        out(RUN, "benchmarks", "case.tsv")
    threads: 1
    resources:
        mem_mb=lambda w: int(500 + n_particles(w.case, w.N) * 1e-3),
        runtime=5,
    conda:
        "../envs/rhodsph.yaml"
    script:
        "../scripts/case.py"
