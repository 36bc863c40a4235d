# lhmp predict on ETH/UCY (sgan files, one step = 0.4 s): observe 3.2 s (8 positions), Δt = 0.4 s,
# predict 12 s, scored at 4.8 s (the usual 12-step benchmark horizon) and 12 s. A rollout leaving
# the map's information continues at constant velocity.
# The sampling settings were chosen by scripts/predictor_tune_ethucy.py on validation persons of
# the *training* persons (per scene: id % 10 != 0 and id % 7 == 0, NeMo maps trained on the other
# training persons; the five scenes pooled, 119 validation trajectories at 4.8 s; test persons
# never read; docs/results/predictor.md, "ETH/UCY tuning"): k = 20, β = 8 (the map's heading almost
# at once: 0.5–16 tried), the last observed velocity (window σ = 0.5 steps; 0.5–6 tried), the
# speed relaxed toward the map's over τ = 30 s (1, 3, 10, 30 tried; 10 ties), no β ramp, and the
# point prediction `geometric_median` (per step the density-weighted geometric median of the
# rollouts). Third round (as on ATC): the rollout speed decays with T = 100 s, the same for
# every start speed (`speed_decay_time_s`: 10, 30, 100, 300, 1000 tried; `speed_decay_exponent`
# 4, 8, 16 lost: the ATC start-speed threshold does not carry over to these scenes). Pooled
# validation ADE at 4.8 s: 0.921 × constant velocity (0.932 × without the decay; the ATC values
# gave 1.166 ×).
predictor:
  dt_s: 0.4
  horizon_s: 12.0
  num_rollouts: 20
  beta: 8.0
  velocity_sigma_steps: 0.5
  speed_blending: false
  speed_relaxation_time_s: 30.0
  speed_decay_time_s: 100.0
  speed_decay_exponent: 0.0
  beta_ramp_s: 0.0
  no_information: constant_velocity
  location_choice: nearest
  search_radius_m: 1.0
  sqrt_radius: false
  max_occupancy_redraws: 10
evaluation:
  observe_points: 8
  horizons_s: [4.8, 12.0]
  horizon_tolerance_s: 0.01  # sgan timestamps are exact multiples of 0.4 s
  point_prediction: geometric_median
# --predictor cvm: the constant-velocity floor with its own start-velocity window, chosen first on
# the same validation persons (0.5, 1, 1.5, 3 steps: pooled 4.8 s ADE 67.8, 71.2, 74.1, 81.5 m
# summed over the trajectories), so the baseline is the strongest we found.
cvm:
  velocity_sigma_steps: 0.5
