# lhmp predict on ETH/UCY (sgan files, one step = 0.4 s): observe 3.2 s (8 positions), Δt = 0.4 s,
# predict 12 s, scored at 4.8 s (the usual 12-step benchmark horizon) and 12 s. A rollout leaving
# the map's information continues at constant velocity. The sampling settings are those tuned on
# ATC validation persons (configs/atc/lhmp.yaml: k = 20, β = 1, velocity window σ = 3 steps,
# point prediction weighted_mean), carried over unchanged: nothing was tuned on ETH/UCY.
predictor:
  dt_s: 0.4
  horizon_s: 12.0
  num_rollouts: 20
  beta: 1.0
  velocity_sigma_steps: 3.0
  speed_blending: false
  no_information: constant_velocity
  location_choice: nearest
  search_radius_m: 1.0
  sqrt_radius: false
  max_occupancy_redraws: 10
evaluation:
  observe_points: 8
  horizons_s: [4.8, 12.0]
  horizon_tolerance_s: 0.01  # sgan timestamps are exact multiples of 0.4 s
  point_prediction: weighted_mean
# --predictor cvm keeps the constant-velocity floor's earlier start-velocity window (1.5 steps).
cvm:
  velocity_sigma_steps: 1.5
