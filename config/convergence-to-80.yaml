# The convergence study on a small machine: laid over config/convergence.yaml, it stops at N = 80
# (about 1 h on 2 cores; see that file's header):
#   snakemake -j2 convergence --configfile config/convergence.yaml config/convergence-to-80.yaml

cases:
  coalescence:
    N: [20, 30, 40, 60, 80]
  oscillating-drop:
    N: [20, 30, 40, 60, 80]

figures:
  fig1: {case: coalescence, variant: rhod, N: 80}
  fig2: {case: coalescence, variant: rhod, N: 80}
  fig4: {case: oscillating-drop, variant: rhod, N: 80}
