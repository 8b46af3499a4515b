# The default study's rhod runs with riemann_beta: c0-approaching (laid over config/config.yaml):
# beta = c0 in p* on approaching pairs and 0 on separating ones, instead of the Zhang-Hu-Adams
# limiter (docs/physics.md, "The Riemann dissipation's limiter"; docs/reproduction.md, "The
# Riemann dissipation's limiter: variant studies"). Both scenes at N = 20-60, quarter
# symmetry, rhod only; 34 min 34 s on 2 cores (19 Dec; its pair loop is the general one, slower
# than the van Leer instances the limiter and c0 get).
#   snakemake -j2 surfaces energies --configfile config/riemann-c0-approaching.yaml
#   python benchmarks/claims.py results/riemann-c0-approaching

results: results/riemann-c0-approaching

cases:
  coalescence:
    variants: [rhod]
  oscillating-drop:
    variants: [rhod]

variants:
  rhod: {scheme: rhod, c0: 20.0, cfl: 1.0, symmetry: quarter, riemann_beta: c0-approaching}
