# lhmp predict --predictor forecaster on ATC (1 Hz; docs/forecaster.md): the NeMo-paper protocol
# of configs/atc/lhmp.yaml (observe 3 s = 4 positions, Δt = 1 s, 60 s) with k = 20 rollouts and the
# same KDE rule, the standard KDE-NLL (scipy's gaussian_kde with Scott's rule on the k positions at
# the horizon, log-density clipped at -20, the one floor of 0.01 m, no growth), on the product's
# windows. (Before 2026-12-24 these two configs set the old floor rule, 0.1 m + 0.2 m/s · H.)
# point_prediction: model is the mixture's own point forecast (its L1 point head, or without one its
# most likely mode); another rule named here is kept (e.g. geometric_median of the k draws). The MLP
# gives one rollout.
# configs/atc/forecaster_peer.yaml: the same on the peer's windows (evaluation.window_rule: peer).
predictor:
  dt_s: 1.0
  horizon_s: 60.0
  num_rollouts: 20
evaluation:
  observe_points: 4
  horizons_s: [10, 20, 30, 40, 50, 60]
  horizon_tolerance_s: 0.1
  point_prediction: model
  kde_bandwidth_floor_m: 0.01   # the standard KDE-NLL, as configs/atc/lhmp.yaml
  kde_bandwidth_growth_mps: 0.0
  kde_max_nll: 20.0
