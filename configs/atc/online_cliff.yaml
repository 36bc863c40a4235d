# Online CLiFF-map of ATC (docs/classical.md): stochastic EM fed one local hour (UTC+9) at a time; the
# map after each hour answers that hour. Used by:
#   lhmp build --type online-cliff --config configs/atc/online_cliff.yaml
type: online-cliff
cliff:
  grid_step_m: 1.0
  radius_m: 1.0
  min_samples: 3
  min_cluster_size: 5
  min_variance: 1.0e-4
  max_condition: 1.0e10
  mean_shift: {tolerance: 1.0e-5, max_iterations: 100, merge_distance: 1.0, valley_ratio: 0.5, bin_fraction: 0.125, seed_bin_width: 2.0}
  em: {tolerance: 1.0e-5, max_iterations: 100}
online:
  decay: 0.5               # λ: importance s ← λ s before each batch
  novelty_threshold: 0.1   # η on the summed unnormalised density of the batch
  min_eigenvalue: 1.0e-6   # Σ kept positive definite
sequence:
  time_base: hour_of_day
  utc_offset_h: 9
  interval_s: 3600
