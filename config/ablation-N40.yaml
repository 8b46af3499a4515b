# The CSF ablation at N = 40 (laid over config/ablation.yaml, after it): where the thin-thread,
# net-force and offset corrections show what they do (the bulbs of the break-up scene reconnect
# only from N = 40 on). About 40 min on 2 cores (20 runs, quarter symmetry).
#   snakemake -j2 ablation --configfile config/ablation.yaml config/ablation-N40.yaml

results: results/ablation-N40

cases:
  coalescence:
    N: [40]
  oscillating-drop:
    N: [40]

figures:
  fig1: {case: coalescence, variant: default, N: 40}
  fig2: {case: coalescence, variant: default, N: 40}
  fig4: {case: oscillating-drop, variant: default, N: 40}
