# Smoke study (CI and first contact): tiny resolutions and short times: 55 jobs, 89 s on the
# 2-core machine with numba's cache warm (21 Dec 2026; docs/performance.md has every measurement).
#   snakemake -j2 figures --configfile config/smoke.yaml     (the target before --configfile)
# Laid over config/config.yaml: mappings merge, lists and values replace.

results: results/smoke  # its own folder: never overwrites the default study's results/default

threads: 1

cases:
  coalescence:
    N: [10, 12]
    variants: [rhod, delta-plus]
    variant_N: {delta-plus: [10, 12]}  # replaces the default study's list (an overlay must)
    t_end: 1.2
    snapshots: 12
  oscillating-drop:
    N: [10, 12]
    variants: [rhod, delta-plus]
    variant_N: {delta-plus: [10, 12]}  # replaces the default study's list (an overlay must)
    t_end: 4.0
    snapshots: 16

stability:
  case: oscillating-drop
  t_end: 0.5
  N: [10]
  schemes: [rhod, delta-plus, plain]
  c0: [10.0, 20.0]
  cfl: [1.0, 3.0]

validation:
  N: [10]

energy:
  n_t: 201

figures:
  fig1: {case: coalescence, variant: rhod, N: 12}
  fig2: {case: coalescence, variant: rhod, N: 12}
  fig4: {case: oscillating-drop, variant: rhod, N: 12}
  convergence:
    instants:
      coalescence: [0.5]
      oscillating-drop: [2.0]
