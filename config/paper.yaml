# The paper's resolutions (N = R/dx = 400 and 800), for a cluster:
#   snakemake figures --profile profiles/slurm --configfile config/paper.yaml   (the target before --configfile)
# Laid over config/config.yaml: mappings merge, lists and values replace.
# Cost (physics.md §6: the acoustic step 0.4 L h/(c0 + U_max) binds for rhod up to N ~ 500, the
# capillary one 1.12 sqrt(rho0 h^3/(2 pi sigma)) above; h = 2/N), a quarter of each scene modelled
# (config.yaml's variants: mirror symmetry): the coalescence at N = 800 holds 4.0e6 particles,
# 1.0e6 of them computed, and needs ~1.4e5 steps to t = 6.1, i.e. ~1.4e11 particle-steps, ~9e4 s
# (25 h) on 32 threads at 5e4 particle-steps/s per thread; N = 400 needs ~1/9 of that (3 h). The
# oscillating drop to t = 40 (rhod, acoustic): ~4e5 steps, 5e10 particle-steps, 9 h at N = 400.
# A run longer than the queue's limit (wall_limit_minutes) goes in checkpointed segments, each
# resubmitted.
# The rule resources ask SLURM for twice these estimates: check your queue's time limit.

results: results/paper  # its own folder
threads: 32

cases:
  coalescence:
    N: [100, 200, 400, 800]
    variants: [rhod, delta-plus]
    variant_N: {delta-plus: [100, 200, 400, 800]}  # replaces the default study's list
    t_end: 6.1
    snapshots: 121
  oscillating-drop:
    N: [100, 200, 400]
    variants: [rhod, delta-plus]
    variant_N: {delta-plus: [100, 200, 400]}
    t_end: 40.0         # the long-time evolution of the paper's Fig. 4
    snapshots: 400

stability:
  case: oscillating-drop
  t_end: 2.0
  N: [20, 40, 80]
  schemes: [rhod, delta-plus, plain]
  c0: [5.0, 10.0, 20.0, 40.0]
  cfl: [0.5, 1.0, 1.5, 2.0, 2.5, 3.0]

energy:
  n_t: 4001

figures:
  fig1: {case: coalescence, variant: rhod, N: 800}
  fig2: {case: coalescence, variant: rhod, N: 800}
  fig4: {case: oscillating-drop, variant: rhod, N: 400}
