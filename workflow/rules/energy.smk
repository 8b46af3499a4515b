# energy: one dataset per case and variant, every N along a dimension N: the energy series on a
# common time grid, the level-set series on the snapshot times, and the cost and closure of each run.


rule energy:
    """The energy dataset of one case and variant (all N)."""
    input:
        runs=lambda w: expand(out(RUN, "run.nc"), case=w.case, variant=w.variant, N=case_N(w.case, w.variant)),
        surfaces=lambda w: expand(
            out(RUN, "surface.nc"), case=w.case, variant=w.variant, N=case_N(w.case, w.variant)
        ),
    output:
        out("{case}", "{variant}", "energy.nc"),
    params:
        N=lambda w: case_N(w.case, w.variant),
        n_t=int(config["energy"]["n_t"]),
        case=lambda w: w.case,
        variant=lambda w: w.variant,
        version=datasets_version(),
    log:
        out("{case}", "{variant}", "logs", "energy.log"),
    benchmark:
        out("{case}", "{variant}", "benchmarks", "energy.tsv")
    threads: 1
    resources:
        mem_mb=lambda w: int(1000 + sum(n_particles(w.case, n) for n in case_N(w.case, w.variant)) * 2e-3),
        runtime=10,
    conda:
        "../envs/rhodsph.yaml"
    script:
        "../scripts/energy.py"
