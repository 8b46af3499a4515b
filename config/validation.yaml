# The validation study: analytic references through the pipeline at several N, every scheme, and
# the speed-accuracy figure drawn from them:
#   snakemake -j2 validation --configfile config/validation.yaml   (the target before --configfile)
# Laid over config/config.yaml: mappings merge, lists and values replace. The references
# (rhodsph.validation): the inviscid elliptical drop (Monaghan's ODE), the mode-2 capillary
# oscillation (2D Lamb frequency, linear viscous damping), the static drop (Laplace sigma/R).
# The figure here has the validation panels only (paper_scenes: false): the paper scenes' energy
# panels are in the default study's speed-accuracy figure.

results: results/validation   # its own folder

validation:
  N: [10, 16, 24]
  schemes: [rhod, delta-plus, plain]
  references: [elliptical-drop, capillary-oscillation, static-drop]

figures:
  speed_accuracy:
    paper_scenes: false
