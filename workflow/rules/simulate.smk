# run: integrate one case to t_end with rhodsph.simulate. An unstable run is a valid output (its
# dataset says status="unstable" and keeps the last good state), so the job succeeds and the
# figures show the failure. Every run checkpoints beside its output (run.nc.ckpt/) and resumes
# from there when the job is started again (after a crash, a kill or a SLURM requeue); a run
# longer than the queue's limit (config.wall_limit_minutes) stops before it with a checkpoint,
# exits 3, and is resubmitted (retries) until it is done.


report_segments()


rule run:
    """One production run: case, variant and N. The job builds the case from its parameters,
    writes it to case.nc and integrates it, so that a run has no job before it and the longest
    runs can start first, each on both cores (priority; common.smk, "job order")."""
    output:
        case=out(RUN, "case.nc"),
        run=out(RUN, "run.nc"),
    params:
        t_end=lambda w: float(config["cases"][w.case]["t_end"]),
        snapshots=lambda w: int(config["cases"][w.case]["snapshots"]),
        case=lambda w: case_params(w.case, w.variant),
        N=lambda w: int(w.N),
        version=package_version(),
        max_wall_s=segment_wall_s(),
        checkpoint_minutes=float(config.get("checkpoint_minutes", 10.0)),
    log:
        out(RUN, "logs", "run.log"),
    benchmark:
        out(RUN, "benchmarks", "run.tsv")
    threads: lambda w: threads_for(w.case, w.N, w.variant)
    priority: run_priority()  # the longest first (common.smk, "job order")
    retries: max_segments()
    resources:
        mem_mb=lambda w: run_mem_mb(w.case, w.N, config["cases"][w.case]["snapshots"]),
        runtime=lambda w, threads: run_runtime(
            w.case, w.N, config["cases"][w.case]["t_end"], case_params(w.case, w.variant)["options"], threads
        ),
        # at the threads the job asks a cluster for (a local run caps them at the cores it has)
        segments=lambda w: run_segments(
            w.case, w.N, config["cases"][w.case]["t_end"], case_params(w.case, w.variant)["options"],
            threads_for(w.case, w.N, w.variant)
        ),
    conda:
        "../envs/rhodsph.yaml"
    script:
        "../scripts/run.py"


rule stability_run:
    """The short runs of the stability map of one scene, scheme and N: every (c0, cfl) of the map
    in one process, each built from its parameters and written to its own run.nc (they keep only
    the first and the last state). One job per run would spend more time starting Python and
    loading numba's cache than integrating (docs/performance.md, "The default study's jobs")."""
    output:
        stability_batch_runs(),
    params:
        t_end=lambda w: stability_scenes()[w.case],
        N=lambda w: int(w.N),
        # the physics of every run, so the batch is redone when one of them changes
        cases=lambda w: [case_params(w.case, overrides={"scheme": w.scheme, "c0": float(c0), "cfl": float(cfl)})
                         for c0, cfl in stability_c0_cfl()],
        version=package_version(),
        checkpoint_minutes=float(config.get("checkpoint_minutes", 10.0)),
    log:
        out(STAB_BATCH, "logs", "runs.log"),
    benchmark:
        out(STAB_BATCH, "benchmarks", "runs.tsv")
    threads: 1
    resources:
        mem_mb=lambda w: run_mem_mb(w.case, w.N, 1),
        runtime=lambda w: sum(run_runtime(w.case, w.N, stability_scenes()[w.case],
                                          {"c0": float(c0), "cfl": float(cfl)}, 1)
                              for c0, cfl in stability_c0_cfl()),
    conda:
        "../envs/rhodsph.yaml"
    script:
        "../scripts/stability_runs.py"


rule stability:
    """The stability map dataset of one scene: status of every short run on (scheme, N, c0, cfl)."""
    input:
        stability_runs,
    output:
        out("stability", "{case}", "stability.nc"),
    params:
        schemes=list(config["stability"]["schemes"]),
        N=[int(n) for n in config["stability"]["N"]],
        c0=[float(c) for c in config["stability"]["c0"]],
        cfl=[float(c) for c in config["stability"]["cfl"]],
        t_end=lambda w: stability_scenes()[w.case],
        version=datasets_version(),
    log:
        out("stability", "{case}", "logs", "stability.log"),
    benchmark:
        out("stability", "{case}", "benchmarks", "stability.tsv")
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    conda:
        "../envs/rhodsph.yaml"
    script:
        "../scripts/stability.py"
