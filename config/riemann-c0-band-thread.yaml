# The default study's rhod runs with riemann_beta: c0-band-thread and the opt-in CSF correction
# "balanced" (laid over config/config.yaml): c0-band (beta = c0 on the surface band's pairs, the
# Zhang-Hu-Adams limiter on the others) with the pairs of a thread left to the limiter, a thread
# particle being a face particle (lambda <= THREAD_LAMBDA) with a face neighbour back to back in
# its support, moving slower than THREAD_MACH c0 relative to its piece of fluid (docs/physics.md
# §2). Single runs part the N = 60 break-up at 5.75-6.00 in three trajectories (c0-band + balanced
# 7.75) and keep the N = 60 coalescence's max W_sigma at 1.32 dE (c0-band + balanced 1.28;
# docs/reproduction.md, "c0-band-thread pairs two faces"). This config ranks it through the
# pipeline as the other variants were ranked (three trajectories: cfl 1.0, 0.99, 0.98, each a
# copy of this file with its cfl and results changed: the coalescence of c0-band + balanced, the
# break-up's claims in 11 of 12 readings; the candidate default for rhod, docs/reproduction.md
# "The third trajectory"). Both scenes at N = 20-60, quarter symmetry, rhod only.
#   snakemake -j2 surfaces energies --configfile config/riemann-c0-band-thread.yaml
#   python benchmarks/claims.py results/riemann-c0-band-thread

results: results/riemann-c0-band-thread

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
    riemann_beta: c0-band-thread
    csf_corrections: [band, renormalise, thin-thread, isolated, surface-offset, same-face, zero-net-force, strand-tension, balanced]
