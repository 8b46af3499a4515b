# The workflow profile: Snakemake >= 8 reads profiles/default/ beside the Snakefile (or in the
# working directory) for every command, before --profile (profiles/slurm) and the command line;
# the run says "Using workflow specific profile profiles/default". It sets only what holds on a
# laptop and on a cluster alike: the cores are the command's (-j2), the file-system wait the
# cluster profile's.
keep-going: true            # one failed job does not stop the independent ones
printshellcmds: true
rerun-incomplete: true
rerun-triggers: [mtime, params, input, code, software-env]   # params: Re, We, c0, N, version...
scheduler: greedy           # highest priority first among the jobs that fit the free cores, so the
                            # runs start in the order of common.smk's run_priority; the default ILP
                            # scheduler maximises the summed priority of the jobs it starts, so two
                            # 1-thread jobs beat one 2-thread run of larger priority and the 2-thread
                            # runs wait to the end (docs/performance.md, "The default study's jobs")
