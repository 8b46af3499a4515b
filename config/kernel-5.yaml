# The default study's rhod runs with a wider kernel, R_W = 5 dx (kernel_ratio: 5; the default is
# 4), under riemann_beta: c0-band and the opt-in CSF correction "balanced" (laid over
# config/config.yaml). Under c0-band + balanced the capillary mode's residual pumping is set by
# the particles across the kernel, not by N (docs/physics.md §9), and the wider kernel lowers it;
# docs/reproduction.md, "R_W = 5dx under c0-band + balanced: a variant study", compares it with
# the default and with c0-band + balanced at R_W = 4 dx in three rounding trajectories (it stays a
# variant: the coalescence gains, the break-up loses). Both scenes at N = 20-60,
# quarter symmetry, rhod only.
#   snakemake -j2 surfaces energies --configfile config/kernel-5.yaml
#   python benchmarks/claims.py results/kernel-5

results: results/kernel-5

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
    riemann_beta: c0-band
    kernel_ratio: 5.0
    csf_corrections: [band, renormalise, thin-thread, isolated, surface-offset, same-face, zero-net-force, strand-tension, balanced]
