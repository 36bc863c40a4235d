# lhmp predict on ETH/UCY (sgan files, one step = 0.4 s): observe 3.2 s (8 positions), Δt = 0.4 s,
# predict 12 s, scored at 4.8 s (the usual 12-step benchmark horizon) and 12 s. A rollout leaving
# the map's information continues at constant velocity.
# The sampling settings were chosen by experiments/predictor_tune_ethucy.py and a follow-up grid on
# validation persons of the *training* persons (per scene: id % 10 != 0 and id % 7 == 0, maps trained
# or built on the other training persons; test persons never read; docs/results/predictor.md,
# "ETH/UCY tuning"). Fourth round: each validation person also predicted from a window every 0.4 s
# (`lhmp predict --start-stride 0.4`, 2665 windows at 4.8 s against 119 first windows), which shows
# people who stand or turn; the objective was the mean of eight pooled ADE / CVM ratios (first
# windows and every window, NeMo and CLiFF validation maps, 4.8 s and 12 s). k = 20, β = 4 (the
# map's heading within a few steps; 2–16 tried), the last observed velocity (window σ = 0.5 steps),
# no relaxation toward the map's speeds (it sped standing people up: 12 s ratios up to 2–11 on
# biwi_hotel), the speed decaying with T = 30 s for every start speed (15–100 s tried; start-speed
# exponents lost), point prediction `geometric_median`. Mean of the eight: 0.884 (the third round's
# values: 0.974, worst 1.21).
# Fifth round (2026-12-23, the seven folds of experiments/predictor_cv_ethucy.py with fold maps of the
# NeMo configs of that day): the point prediction shrunk toward constant velocity,
# `cvm_blend_time_s: 3` (weight exp(-t / 3 s) on the constant-velocity position t after the start;
# 1, 2, 3, 4, 6 and 8 s tried): mean of the eight 0.902 -> 0.887, worst 0.964 -> 0.938.
# Ninth round (2026-12-24, the same seven folds, rule written first): the start velocity no longer
# sees the first predicted position (the sgan reader's central difference at the last observed
# point used it; it is now the backward difference). Chosen again under that: the windows stay 0.5
# steps (CVM 0.5-3 and the predictor's 0.5-3 tried), cvm_blend_time_s stays 3 s (2, 4 tried),
# beta 4 -> 2 (1, 2, 8 tried; 0.8803 -> 0.8734), and the group start velocity: the start averaged
# with the people within 1 m walking alike (|dv| < 0.6 m/s, weight 0.3; 0.5, 1.5, 2 m and weights
# 0.2, 0.5 tried): 0.8734 -> 0.8646, worst 0.922 -> 0.915.
# Tenth round (2026-12-24): a lab's CLiFF-maps can sit on a much finer grid than ours (0.2 m);
# read one 0.2 m location at a time, they guided the folds far worse. `location_choice: pooled`
# (every location within search_radius_m, weighted by its motion ratio p; NeMo is not affected)
# on the seven folds with the 1 m maps and with grid 0.2 m / radius 0.2 m maps: mean of the
# twelve ratios 0.8870 -> 0.8793 (0.5 and 1.5 m tried: 0.8827, 0.8797), 1 m maps alone 0.8646 ->
# 0.8635.
predictor:
  dt_s: 0.4
  horizon_s: 12.0
  num_rollouts: 20
  beta: 2.0
  velocity_sigma_steps: 0.5
  speed_blending: false
  speed_relaxation_time_s: 0.0
  speed_decay_time_s: 30.0
  speed_decay_exponent: 0.0
  beta_ramp_s: 0.0
  no_information: constant_velocity
  location_choice: pooled   # discrete maps: every location within search_radius_m
  search_radius_m: 1.0
  sqrt_radius: false
  max_occupancy_redraws: 10
  group_radius_m: 1.0   # neighbours: everyone in the --data files at the start time
  group_speed_difference_mps: 0.6
  group_weight: 0.3
evaluation:
  observe_points: 8
  horizons_s: [4.8, 12.0]
  horizon_tolerance_s: 0.01  # sgan timestamps are exact multiples of 0.4 s
  point_prediction: geometric_median
  cvm_blend_time_s: 3.0
# --predictor cvm: the constant-velocity floor with its own start-velocity window, chosen first on
# the same validation persons (0.5, 1, 1.5, 3 steps: pooled 4.8 s ADE 67.8, 71.2, 74.1, 81.5 m
# summed over the trajectories), so the baseline is the strongest we found.
cvm:
  velocity_sigma_steps: 0.5
