# lhmp predict on ATC (1 Hz): the calibrated distribution of futures (issue #35, "Calibration";
# docs/predictor.md, "The forecaster in a predict config"): the k = 20 rollouts are independent
# draws of an equal-weight ensemble of two map-conditioned mixture forecasters of ten modes
# (`lhmp train-forecaster --map M --modes 10 --seed 0` and `--seed 1`, their other defaults:
# Gaussian modes and the L1 point head; docs/forecaster.md; one model until 2026-12-25, the K = 6
# default's before that; each draw from a uniformly picked member) served with the spread of step
# i of H = 60 multiplied by forecaster.spread_scale (i / H)^-spread_exponent = 0.35 (i / 60)^-0.3
# (a temperature: 0.35 at 60 s, 0.60 at 10 s; the draws, per-step NLL and modes alike); the point
# forecast is the members' mean point forecast (point_prediction: model).
# Chosen by experiments/predictor_tune_spread.py on validation persons of the *training*
# recordings (ids divisible by 7 of the *_train files; the NeMo map of configs/atc/nemo.yaml and
# the forecaster trained on the other persons), with the issue's ATC distribution goals as
# conditions (KDE-NLL 1.5 nats below the better noisy CVM, minADE20 at most 0.80x its, the 50 % /
# 90 % regions holding 40-60 % / 80-95 % of the truths, at every horizon 10-60 s, the mean over
# seeds 42, 1, 2), among the sampler alone, pools of share 0.25 / 0.5 / 0.75 and the forecaster
# alone at spread scales 1 / 0.85 / 0.7 / 0.55, with Gaussian and with correlated modes: the
# forecaster alone at 0.55 met all but 3 of the 24 cells (all at 10 s: KDE-NLL 1.02 below, minADE
# 0.88x, 90 % region 0.74), every other candidate more (configs/atc/lhmp_pool.yaml's pool, the
# lowest J: 8). Rerun with K = 6 modes (lhmp train-forecaster's default since 2026-12-24,
# evening): the same choice, 3 cells unmet, all at 10 s (KDE-NLL 1.31 below, minADE 0.81x, 90 %
# region 0.78). Rerun with ten modes as candidates too (2026-12-25; Laplace modes: 3 cells, J
# 0.914): the forecaster of K = 10 alone at 0.55 met all but 2 cells (KDE-NLL 1.41 below at 10 s,
# the 50 % region 0.62 at 60 s), J 0.842 against K = 6's 0.891: its model is this config's.
# Rerun with ten modes at spread scales 0.45 / 0.5 / 0.55 and a per-horizon temperature
# (forecaster.spread_exponent 0 / 0.1 / 0.2 / 0.3) as candidates too (2026-12-25): K = 10 alone
# at 0.45, exponent 0, met all but 2 cells (KDE-NLL 1.25 below and the 90 % region 0.77 at 10 s),
# J 0.830 against 0.842 at 0.55 (also 2 cells): this config's scale since then (0.55 before).
# Two-seed ensembles of the K = 10 model (--forecaster A --forecaster B) at 0.45 / 0.5 / 0.55 as
# candidates too (2026-12-25): lower J (0.797-0.811) but 3-4 cells (their 50 % regions over-cover
# at 60 s): not chosen. Then the ensemble at 0.35 / 0.4 / 0.45 x a per-horizon exponent 0.1 / 0.2
# / 0.3 (2026-12-25, amended in before its run): at 0.35 with exponent 0.3 it met all 24 cells
# (the only candidate to; KDE-NLL 1.50-2.66 below the better noisy CVM, minADE20 0.47-0.78x, 50 %
# regions 55-59 %, 90 % 82-88 %), J 0.818: this config's settings since then.
# The sampler sections below are configs/atc/lhmp.yaml's (unused by the forecaster);
# --predictor cvm with this config is that file's deterministic constant velocity.
# The models are not part of the config: give both on the command line,
#   lhmp predict --map NEMO.nemo --forecaster F0.lhmpf --forecaster F1.lhmpf \
#     --config configs/atc/lhmp_calibrated.yaml --data ...
# where F0 / F1.lhmpf were trained with --map NEMO.nemo --modes 10 --seed 0 / 1 (the map check
# compares content hashes; one model, or a model of another K, is served too, with the
# temperature chosen for the two-seed ensemble of ten modes).
predictor:
  type: forecaster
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
  point_prediction: model   # the forecaster's own point forecast (its L1 point head)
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
  spread_scale: 0.35
  spread_exponent: 0.3
