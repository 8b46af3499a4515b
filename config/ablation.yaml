# The CSF ablation study: both paper scenes at one N with every default surface-tension correction,
# with each switched off in turn and with none (bare Eq. 4): what each correction changes, and
# whether the claims still hold without it (rhodsph.ablation; docs/reproduction.md).
#   snakemake -j2 ablation --configfile config/ablation.yaml
# -> results/ablation/figures/ablation.{png,pdf} and results/ablation/ablation.md.
# Laid over config/config.yaml: mappings merge, lists and values replace. The variants are
# generated from `ablation.base` (rhodsph.ablation.variants: default, no-<correction>, bare), so
# the list of corrections is the package's own. Cost at N = 20 (quarter): 10 variants x 2 scenes,
# about 10 min on 2 cores.

results: results/ablation

ablation: {base: rhod}

cases:
  coalescence:
    N: [20]
    t_end: 6.1
    snapshots: 61
  oscillating-drop:
    N: [20]
    t_end: 20.0
    snapshots: 80

figures:
  fig1: {case: coalescence, variant: default, N: 20}
  fig2: {case: coalescence, variant: default, N: 20}
  fig4: {case: oscillating-drop, variant: default, N: 20}
