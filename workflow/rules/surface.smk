# surface: the level set of every snapshot of a run -> free-surface length L_F, E_sigma = sigma L_F,
# n_drops and the gap between W_sigma and E_sigma0 - E_sigma (rhodsph.levelset, physics.md §7).


rule surface:
    """The surface dataset of one run."""
    input:
        out(RUN, "run.nc"),
    output:
        out(RUN, "surface.nc"),
    params:
        version=package_version(),
    log:
        out(RUN, "logs", "surface.log"),
    benchmark:
        out(RUN, "benchmarks", "surface.tsv")
    threads: 1
    resources:
        mem_mb=lambda w: surface_mem_mb(w.case, w.N),
        runtime=lambda w: surface_runtime(w.case, w.N, config["cases"][w.case]["snapshots"]),
    conda:
        "../envs/rhodsph.yaml"
    script:
        "../scripts/surface.py"
