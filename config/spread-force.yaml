# The default study's rhod runs with the opt-in CSF correction "spread-force" added to the default
# set (laid over config/config.yaml), under the default Riemann dissipation limiter: each
# particle's CSF force is spread over its kernel support, so that it does no work on the
# kernel-scale part of the velocity (docs/physics.md, "What we changed"; docs/reproduction.md,
# "spread-force: a variant study"). Both scenes at N = 20-60, quarter symmetry, rhod only;
# ~20 min on 2 cores.
#   snakemake -j2 surfaces energies --configfile config/spread-force.yaml
#   python benchmarks/claims.py results/spread-force

results: results/spread-force

cases:
  coalescence:
    variants: [rhod]
  oscillating-drop:
    variants: [rhod]

variants:
  rhod:
    scheme: rhod
    c0: 20.0
    cfl: 1.0
    symmetry: quarter
    csf_corrections: [band, renormalise, thin-thread, isolated, surface-offset, same-face, zero-net-force, strand-tension, spread-force]
