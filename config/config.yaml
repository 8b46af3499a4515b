# The default study: both paper scenes at four resolutions (rhod; delta-plus at three), a quarter of
# each scene modelled, plus the stability map and the validation study: `snakemake -j2 figures`
# (results in results/default/). Measured on the 2-core development machine from nothing (fresh
# clone, idle, the greedy scheduler of profiles/default): 28 min 50 s for its 69 jobs on the
# AMD EPYC (21 Dec 2026; every measurement: docs/performance.md, "Wall time of the studies"); the
# N = 60 runs take 7-8 min each. With other jobs on the cores it takes 5-10x longer.
# Larger N costs ~N^3 per run (both scenes: the acoustic step binds up to N ~ 500; config/convergence.yaml
# has the estimates to N = 160).
# numba's parallel loops slow down 5-10x when the cores are oversubscribed: keep -j at the
# number of cores (each solver job asks for `threads` of them).
# Non-dimensional units: R = rho0 = U_ref = 1. Validated against workflow/schemas/config.schema.yaml.
# Other config files (--configfile config/smoke.yaml) are laid over this one: mappings merge,
# lists and values replace.

results: results/default   # every output of this study goes below this folder (each config file has its own)
threads: 2              # numba threads of one solver job (at most: common.smk's threads_for gives small
                        # runs one). Two 1-thread N = 60 runs side by side on this 2-core machine took
                        # 2.9x as long each as one 2-thread run alone (21 Dec): the cores share caches
wall_limit_minutes: 1440  # longest job of the queue: longer runs go in several checkpointed jobs
checkpoint_minutes: 10    # wall time between the checkpoints of a run (run.nc.ckpt/, removed when done)

cases:
  coalescence:          # paper §II: two drops of radius R approaching at U_ref
    Re: 242.0
    We: 0.5857864376269049   # 2 - sqrt(2), by the definition of U_ref (paper Eq. 7)
    N: [20, 30, 40, 60]
    variants: [rhod, delta-plus]
    variant_N: {delta-plus: [20, 30, 40]}   # the comparison scheme stops at 40 (the study's wall time)
    t_end: 6.1          # R/U_ref; contact at t0 = 2/N, so (t - t0) U_ref/R reaches ~6 (Fig. 2)
    snapshots: 61       # level-set instants
  oscillating-drop:     # paper §III: mode-2 oscillation of amplitude a = 1.25 R, break-up
    Re: 194.0
    We: 9.375
    a: 1.25
    mode: 2
    N: [20, 30, 40, 60]
    variants: [rhod, delta-plus]
    variant_N: {delta-plus: [20, 30, 40]}   # the comparison scheme stops at 40 (the study's wall time)
    t_end: 20.0         # R/U_ref, about 2.5 periods of mode 2
    snapshots: 80

variants:               # named numerical settings: a scheme and run-option overrides (rhodsph.cases)
  # both paper scenes are symmetric about x = 0 and y = 0: a quarter of the particles, with mirror
  # ghosts for the rest, carries the whole solution at 0.27-0.29 of the full run's wall time
  # (docs/physics.md §10); symmetry: none is the full domain (an asymmetric break-up needs it)
  rhod: {scheme: rhod, c0: 20.0, cfl: 1.0, symmetry: quarter}
  delta-plus: {scheme: delta-plus, c0: 20.0, cfl: 1.0, symmetry: quarter}
  plain: {scheme: plain, c0: 20.0, cfl: 1.0, symmetry: quarter}

stability:              # short runs, scene x scheme x N x c0 x cfl, for the stability map
  case: [oscillating-drop, coalescence]          # one map each (config/stability.yaml: the full one)
  t_end: {oscillating-drop: 2.0, coalescence: 0.6}   # the coalescence past its contact (t0 = 0.1-0.2)
  N: [10, 20]
  schemes: [rhod, delta-plus, plain]
  c0: [5.0, 10.0, 20.0]
  cfl: [1.0, 2.0, 3.0]   # CFL = 1: 0.4 of each scheme's linear limit; 2.5: the limit (physics.md §6)

validation:             # analytic references (rhodsph.validation), every scheme at every N: the small
  N: [10, 14]           # version of config/validation.yaml: 18 runs, 3.8 min of run time (1 thread each) here
  schemes: [rhod, delta-plus, plain]
  references: [elliptical-drop, capillary-oscillation, static-drop]
  options: {c0: 20.0, cfl: 1.0}   # run options of every validation run

energy:
  n_t: 1001             # common time grid of the energy datasets (all N on one axis)

figures:
  formats: [png, pdf]
  fig1: {case: coalescence, variant: rhod, N: 60}
  fig2: {case: coalescence, variant: rhod, N: 60}
  fig4: {case: oscillating-drop, variant: rhod, N: 60}
  convergence:
    instants:           # R/U_ref; the end time is always added
      coalescence: [0.5, 2.0]
      oscillating-drop: [4.0, 10.0]
  speed_accuracy:
    tolerance: 0.05     # relative error (validation panels), fraction of dE (energy panels)
    cost: particle_steps  # x axis: particle_steps (machine-independent) or wall_time_s
    pysph_results: benchmarks/out/vs_pysph.json  # python benchmarks/vs_pysph.py writes it (pip install -e '.[bench]'); a panel where it exists
