# Hourly CLiFF-maps of ATC (docs/classical.md): one batch map per local hour (UTC+9), each built from
# that hour's training samples. Used by: lhmp build --type cliff --config configs/atc/cliff_hourly.yaml
type: cliff
cliff:
  grid_step_m: 1.0        # grid locations at integer multiples of 1 m
  radius_m: 1.0           # samples within 1 m (inclusive) go to a location
  min_samples: 3          # a location needs more than 2 samples
  min_cluster_size: 5     # mean-shift clusters with fewer points are dropped
  min_variance: 1.0e-4    # EM removes components with a variance below this
  max_condition: 1.0e10   # ... or a covariance condition number above this
  mean_shift:
    tolerance: 1.0e-5
    max_iterations: 100
    merge_distance: 1.0   # modes closer than 1 bandwidth merge
    valley_ratio: 0.5     # ... and so do modes with no density valley below 50 % between them
    bin_fraction: 0.125   # mean-shift data binned at 1/8 bandwidth
    seed_bin_width: 2.0   # one mean-shift seed per 2 × 2 bandwidth bin
  em:
    tolerance: 1.0e-5
    max_iterations: 100
sequence:
  time_base: hour_of_day
  utc_offset_h: 9         # ATC local time is UTC+9
  interval_s: 3600
