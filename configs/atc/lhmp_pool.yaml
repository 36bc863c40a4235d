# lhmp predict on ATC (1 Hz) as a pool of two predictors' rollouts (docs/predictor.md, "A pool of
# sampler and forecaster"): of the k = 20 rollouts, round(0.25 x 20) = 5 are independent draws of
# the map-conditioned mixture forecaster (`lhmp train-forecaster --map M`, docs/forecaster.md) and
# the other 15 the MoD sampler's with every setting of configs/atc/lhmp.yaml (copied below, so the
# two configs' sampler sections must stay the same), both on the same NeMo map; the point forecast
# is the forecaster's own (its L1 point head). A mixture of the two distributions with weights
# 0.25 and 0.75.
# Chosen by experiments/predictor_tune_pool.py on validation persons of the *training* recordings
# (ids divisible by 7 of the *_train files; the NeMo map of configs/atc/nemo.yaml and the
# forecaster trained on the other persons), by the objective of `lhmp calibrate`, J = mean over
# 10-60 s of ADE / ADE(deterministic cvm) + minADE / minADE(noisy cvm) + 0.1 x (KDE-NLL -
# KDE-NLL(noisy cvm)), the mean over seeds 42, 1 and 2, among the sampler alone (J 1.144), the
# forecaster alone (1.147) and pools of share 0.25, 0.5, 0.75 with the forecaster's point forecast
# or the geometric median of the pooled rollouts: share 0.25 with the forecaster's point, J 0.922
# (0.5: 0.942; 0.75: 1.003; the geometric median 1.09-1.24). Rerun with K = 6 modes (the default
# since 2026-12-24, evening): the same choice, J 0.901 (0.5: 0.906; 0.75: 0.933).
# The model is not part of the config: give it on the command line,
#   lhmp predict --map NEMO.nemo --forecaster F.lhmpf --config configs/atc/lhmp_pool.yaml --data ...
# where F.lhmpf was trained with --map NEMO.nemo (the map check compares content hashes).
predictor:
  type: pool
  dt_s: 1.0
  horizon_s: 60.0
  num_rollouts: 20
  beta: 2.0
  velocity_sigma_steps: 3.0
  start_velocity: displacements
  speed_blending: false
  no_information: constant_velocity
  location_choice: nearest
  search_radius_m: 1.0
  sqrt_radius: false
  max_occupancy_redraws: 10
  group_radius_m: 1.5
  group_speed_difference_mps: 0.6
  group_weight: 0.3
  min_coverage: 0.0   # off: every threshold scored worse on the validation persons (docs/predictor.md)
  beta_ramp_s: 3.0
  start_heading_sigma_rad: 0.0
  start_speed_sigma_mps: 0.26
  start_noise_sampling: stratified
  component_draw: current_velocity
  stop_rate_per_s: 0.005
  position_noise_m_per_sqrt_s: 0.15
  speed_relaxation_time_s: 30.0
  speed_decay_time_s: 960.0
  speed_decay_exponent: 16.0
  resample_factor: 2
  resample_temperature: 0.5
evaluation:
  observe_points: 4
  horizons_s: [10, 20, 30, 40, 50, 60]
  horizon_tolerance_s: 0.1   # 1 Hz timestamps jitter by a few hundredths of a second
  point_prediction: geometric_median
  weight_temperature: 0.0   # equal weights (issue #35 item 2, above)
  kde_bandwidth_floor_m: 0.01   # the standard KDE-NLL (docs/predictor.md)
  kde_bandwidth_growth_mps: 0.0
  kde_max_nll: 20.0
# --predictor cvm with this config is the deterministic constant-velocity floor (the ADE baseline)
# with its own start velocity: the observed displacements with window σ = 0.75 steps, the best for
# it on the validation persons (experiments/predictor_cvm_baseline_atc.py: mean ADE 8.63 m against
# 9.94 m with the speed/heading columns and the earlier σ = 1.5); configs/atc/lhmp_cvm_noisy.yaml
# is the noisy floor with the same start velocity.
cvm:
  heading_sigma_rad: 0.0
  speed_sigma_mps: 0.0
  rollouts: 1
  velocity_sigma_steps: 0.75
  start_velocity: displacements
forecaster:
  pool_share: 0.25
  pool_point: model
