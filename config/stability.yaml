# The full stability map: scene x scheme x N x (c0, CFL), each scene run through the events that
# break methods (the default study keeps a small version: config/config.yaml):
#   oscillating drop  to t = 14: the stretching (negative pressure from t ~ 0.5: plain's tensile
#                     clumping), the thread's pinch-off (t ~ 4.75) and the bulbs' reconnection
#                     (t ~ 13.25 at N = 40; docs/reproduction.md)
#   coalescence       to t = 2: the contact (t0 = 2/N) and the bridge's first spreading, where
#                     delta-plus tripped the density guard before the equal-margin step rule
#   snakemake -j2 stability_map --configfile config/config.yaml config/stability.yaml
# Laid over config/config.yaml: mappings merge, lists and values replace.
# Cost: 2 x 3 x 2 x 4 x 6 = 288 short runs in the full domain (a failure shows where symmetry
# would hide it); the N = 40 runs dominate: an oscillating drop at c0 = 20, CFL = 1 (rhod) is
# ~6.5e7 particle-steps, ~7 min on 2 threads at 1.7e5 particle-steps/s, and the grid's sum over
# c0 (x 3.8) and CFL (x 4.9) makes ~8 h for the whole map on 2 cores (unstable runs stop early,
# delta-plus and plain take ~0.45x rhod's steps): a cluster's job (profiles/slurm) runs them side
# by side. Measured: the N = 20 half (config `stability: {N: [20]}`, 144 runs in 6 jobs) took
# 28 min 44 s on one core (-j1, 24 Dec 2026; the jobs' run time 715 s rhod, 270 s delta-plus,
# 257 s plain on the oscillating drop, 263 / 91 / 105 s on the coalescence): docs/stability_full_N20.png.

results: results/stability

stability:
  case: [oscillating-drop, coalescence]
  t_end: {oscillating-drop: 14.0, coalescence: 2.0}
  N: [20, 40]
  schemes: [rhod, delta-plus, plain]
  c0: [5.0, 10.0, 20.0, 40.0]
  cfl: [0.5, 1.0, 1.5, 2.0, 2.5, 3.0]   # CFL = 2.5: each scheme's linear RK4 limit (physics.md §6)
