# configs/atc/forecaster.yaml on the peer's windows (docs/forecaster.md, issue 40): every test
# track resampled to its exact 1 s grid from its first point, one window per track (its first 4
# grid points observed), ADE over steps 1..h for the tracks whose grid reaches h. The standard
# KDE-NLL, as configs/atc/lhmp.yaml.
predictor:
  dt_s: 1.0
  horizon_s: 60.0
  num_rollouts: 20
evaluation:
  observe_points: 4
  window_rule: peer
  horizons_s: [10, 20, 30, 40, 50, 60]
  horizon_tolerance_s: 0.1
  point_prediction: model
  kde_bandwidth_floor_m: 0.01   # the standard KDE-NLL, as configs/atc/lhmp.yaml
  kde_bandwidth_growth_mps: 0.0
  kde_max_nll: 20.0
