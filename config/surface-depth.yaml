# The default study's rhod runs at N = 20-40 with the opt-in CSF correction "surface-depth"
# added to the default set (laid over config/config.yaml): each band particle's curvature moved
# out to the surface by its own depth (from lambda), not by dx/2 for every row (docs/physics.md,
# "What we changed"; docs/reproduction.md, "surface-depth: a variant study"). Both scenes,
# quarter symmetry, rhod only.
#   snakemake -j2 surfaces energies --configfile config/surface-depth.yaml
#   python benchmarks/claims.py results/surface-depth

results: results/surface-depth

cases:
  coalescence:
    N: [20, 30, 40]
    variants: [rhod]
  oscillating-drop:
    N: [20, 30, 40]
    variants: [rhod]

variants:
  rhod:
    scheme: rhod
    c0: 20.0
    cfl: 1.0
    symmetry: quarter
    csf_corrections: [band, renormalise, thin-thread, isolated, surface-offset, same-face, zero-net-force, strand-tension, surface-depth]

figures:                # the study stops at N = 40
  fig1: {case: coalescence, variant: rhod, N: 40}
  fig2: {case: coalescence, variant: rhod, N: 40}
  fig4: {case: oscillating-drop, variant: rhod, N: 40}
