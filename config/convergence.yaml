# Convergence study of the W_sigma gap: both paper scenes with rhod at seven resolutions, a
# quarter of each scene modelled (mirror symmetry, config.yaml's variants):
#   snakemake -j2 convergence --configfile config/convergence.yaml config/convergence-to-80.yaml   (here)
#   snakemake convergence --profile profiles/slurm --configfile config/convergence.yaml   (all N)
# Laid over config/config.yaml: mappings merge, lists and values replace.
# Cost, from the solver's time step (rhodsph.integrate.time_step) and the modelled particles
# (quarter + mirror ghosts), at the 1.7e5 particle-steps/s measured for rhod + CSF on 2 threads:
#   coalescence       N = 20, 30, 40, 60, 80, 120, 160: 3.0e6, 8.8e6, 1.9e7, 6.1e7, 1.4e8, 4.4e8,
#                     1.1e9 particle-steps; the acoustic limit 0.4 L h/(c0 + U_max) (physics.md §6)
#                     sets every step up to N ~ 500: 3.0e3 steps at N = 20 to 2.4e4 at N = 160 (~N)
#   oscillating drop  4.9e6, 1.5e7, 3.1e7, 1.0e8, 2.2e8, 7.2e8, 1.7e9 particle-steps; acoustic too
# i.e. to N = 80 about 1 h on 2 cores (add config/convergence-to-80.yaml after this file), to
# N = 160 about 8 h: on a cluster each run asks SLURM for twice its estimate, and a run past the
# queue's time limit goes in checkpointed segments.

results: results/convergence

cases:
  coalescence:
    N: [20, 30, 40, 60, 80, 120, 160]
    variants: [rhod]
    t_end: 6.1
    snapshots: 61
  oscillating-drop:
    N: [20, 30, 40, 60, 80, 120, 160]
    variants: [rhod]
    t_end: 20.0
    snapshots: 80

figures:
  fig1: {case: coalescence, variant: rhod, N: 160}
  fig2: {case: coalescence, variant: rhod, N: 160}
  fig4: {case: oscillating-drop, variant: rhod, N: 160}
