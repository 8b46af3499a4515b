# config/kernel-5.yaml with riemann_beta: c0-band-thread (c0-band with a thread's pairs left to
# the limiter, docs/physics.md §2), laid over config/config.yaml: R_W = 5 dx, the opt-in CSF
# correction "balanced", both scenes at N = 20-60, quarter symmetry, rhod only. The kernel-5
# variant loses the break-up to c0-band's dissipation on the thread (docs/reproduction.md, "What
# holds the thread back is c0-band"); single runs of this one free it at every N and lost the
# N = 60 coalescence to the contact's fast sheet (docs/reproduction.md, "c0-band-thread at
# R_W = 5dx") until the thread test asked for a slow particle (1.30 dE then) and two faces
# ("c0-band-thread pairs two faces"). This config ranks it through the pipeline, as the other
# variants were ranked (three trajectories: cfl 1.0, 0.99, 0.98; the first, cfl 1.0: max W_sigma
# below dE at every N to 60, every break-up claim from N = 30 on, the N = 20 drop a spray).
#   snakemake -j2 surfaces energies --configfile config/kernel-5-thread.yaml
#   python benchmarks/claims.py results/kernel-5-thread

results: results/kernel-5-thread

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
    kernel_ratio: 5.0
    csf_corrections: [band, renormalise, thin-thread, isolated, surface-offset, same-face, zero-net-force, strand-tension, balanced]
