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
# would hide it), 12 jobs (one per scene, scheme and N); the N = 40 runs dominate. Measured on
# this project's 2-core AMD EPYC without AVX-512 (24-25 Dec 2026, one core a job, ~1e5
# particle-steps/s): the N = 20 half 29 min; at N = 40 delta-plus / plain 67 / 76 min on the
# oscillating drop and 23 / 19 min on the coalescence; rhod's oscillating drop ~3.2 h (17 / 28 /
# 47 / 100 min at c0 = 5 / 10 / 20 / 40) and its coalescence ~1 h (0.3 / 15 / 17 / 29 min).
# So ~8 h on one core, ~4 h with -j2, bounded below by the rhod N = 40 oscillating-drop job: a
# cluster (profiles/slurm) runs the 12 jobs side by side. On a small machine run it in pieces
# (each a file with its own `results:` and a subset of this grid) and put them together with
# benchmarks/stability_merge.py (docs/reproduction.md, "Stability": docs/stability_full.png).

results: results/stability

stability:
  case: [oscillating-drop, coalescence]
  t_end: {oscillating-drop: 14.0, coalescence: 2.0}
  N: [20, 40]
  schemes: [rhod, delta-plus, plain]
  c0: [5.0, 10.0, 20.0, 40.0]
  cfl: [0.5, 1.0, 1.5, 2.0, 2.5, 3.0]   # CFL = 2.5: each scheme's linear RK4 limit (physics.md §6)
