# The default study's rhod runs with riemann_beta: c0-band (laid over config/config.yaml): beta = c0
# in p* on the pairs of the surface-tension band (either particle at lambda < BAND_LAMBDA, the
# three rows that can carry the CSF force) and the Zhang-Hu-Adams limiter on every other pair:
# the linear dissipation where the coalescence's CSF work runs ahead of the level set's release,
# the low dissipation in the bulk (docs/physics.md, "The coalescence's drift is on the merged
# drop"; docs/reproduction.md, "The Riemann dissipation's limiter: variant studies"). Both scenes
# at N = 20-60, quarter symmetry, rhod only.
#   snakemake -j2 surfaces energies --configfile config/riemann-c0-band.yaml
#   python benchmarks/claims.py results/riemann-c0-band

results: results/riemann-c0-band

cases:
  coalescence:
    variants: [rhod]
  oscillating-drop:
    variants: [rhod]

variants:
  rhod: {scheme: rhod, c0: 20.0, cfl: 1.0, symmetry: quarter, riemann_beta: c0-band}
