# Picked up automatically by `snakemake` from the repository root (Snakemake >= 8).
cores: 2                    # this laptop: two cores; the solver jobs declare their threads
keep-going: true            # one failed job does not stop the independent ones
printshellcmds: true
rerun-incomplete: true
rerun-triggers: [mtime, params, input, code, software-env]   # params: Re, We, c0, N, version...
latency-wait: 5
