# SLURM profile for the snakemake-executor-plugin-slurm (pip install snakemake-executor-plugin-slurm,
# or pip install -e '.[slurm]'). Not run in CI. Use from the repository root on the login node:
#   snakemake figures --profile profiles/slurm --configfile config/paper.yaml
# Every solver job asks for its own threads (--cpus-per-task; do not set cpus_per_task here, it
# would override them), mem_mb (--mem) and runtime (--time, minutes), derived in
# workflow/rules/common.smk from its particle count and time-step estimate; the values below are
# the defaults for the rest. A run longer than config.wall_limit_minutes (24 h by default) asks
# for the limit, checkpoints before it, exits 3 and is resubmitted until done: the dry run lists
# such runs with the number of jobs each takes. Aggregation and plots (energy, stability,
# figure) are localrules and run on the submitting host.
executor: slurm
jobs: 100                   # jobs queued or running at once
latency-wait: 60            # shared file systems are slow to show new files
keep-going: true
rerun-incomplete: true
rerun-triggers: [mtime, params, input, code, software-env]
printshellcmds: true
retries: 1                  # a job killed by the node (not by the solver) is tried once more;
                            # a long run's rule asks for one retry per segment on top (common.smk)
slurm-requeue: true         # sbatch --requeue: a pre-empted or failed-node job goes back to the queue,
                            # and the requeued job resumes from its checkpoint (run.nc.ckpt/)
default-resources:
  slurm_partition: "compute"     # change to your cluster's partition
  # slurm_account: "myproject"   # where your cluster requires an account
  runtime: 30                    # minutes
  mem_mb: 4000
