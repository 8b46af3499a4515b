# Convergence study of the W_sigma gap: both paper scenes with rhod at seven resolutions, a
# quarter of each scene modelled (mirror symmetry, config.yaml's variants):
#   snakemake -j2 convergence --configfile config/convergence.yaml config/convergence-to-80.yaml   (here)
#   snakemake convergence --profile profiles/slurm --configfile config/convergence.yaml   (all N)
# Laid over config/config.yaml: mappings merge, lists and values replace.
# Cost, from the solver's time step (rhodsph.integrate.time_step) and the modelled particles
# (quarter + mirror ghosts), at the 1.5e5 particle-steps/s measured for rhod + CSF on 2 threads:
#   coalescence       N = 20, 30, 40, 60, 80, 120, 160: 2.5e6, 9.1e6, 2.3e7, 8.9e7, 2.3e8, 9.2e8,
#                     2.5e9 particle-steps; the capillary limit dt = 0.25 sqrt(rho0 h^3/(2 pi sigma))
#                     sets every step: 2.5e3 steps at N = 20 to 5.7e4 at N = 160 (~N^1.5)
#   oscillating drop  2.2e6, 6.5e6, 1.4e7, 4.5e7, 1.0e8, 3.8e8, 1.0e9 particle-steps; the acoustic
#                     limit h/(c0 + U_max) from N = 40 to 80 (~N), the capillary one above
# i.e. to N = 80 about 1 h on 2 cores (add config/convergence-to-80.yaml after this file), to
# N = 160 about 10 h: on a cluster each run asks SLURM for twice its estimate, and a run past the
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
