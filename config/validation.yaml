# The validation study: analytic references through the pipeline at several N, every scheme, and
# the speed-accuracy figure drawn from them:
#   snakemake -j2 validation --configfile config/validation.yaml   (the target before --configfile)
# Laid over config/config.yaml: mappings merge, lists and values replace. The references
# (rhodsph.validation): the inviscid elliptical drop (Monaghan's ODE), the mode-2 capillary
# oscillation (2D Lamb frequency, linear viscous damping), the static drop (Laplace sigma/R).
# Cost, measured on the shared 2-core machine (load ~8 from other jobs): 8.1 min for the 27 runs
# at -j2 (sum of the runs' wall times 12.4 min: N = 10 / 14 / 20 took 1.0 / 2.8 / 8.6 min);
# particle-steps grow ~N^3.3 (capillary oscillation 2.8e5 / 8.9e5 / 3.1e6), so N = 32 adds ~30 min.
# The figure here has the validation panels only (paper_scenes: false): the paper scenes' energy
# panels are in the default study's speed-accuracy figure.

results: results/validation   # its own folder

validation:
  N: [10, 14, 20]
  schemes: [rhod, delta-plus, plain]
  references: [elliptical-drop, capillary-oscillation, static-drop]

figures:
  speed_accuracy:
    paper_scenes: false
