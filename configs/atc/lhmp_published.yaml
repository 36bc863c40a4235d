# lhmp predict on ATC as published by CLiFF-LHMP: like configs/atc/lhmp.yaml, but a rollout stops
# where the map has no location within r_s (its remaining steps hold the last position when
# scored), and discrete maps answer with the location of largest motion ratio p within r_s = 1 m.
# (The published √r_s slip makes no difference at r_s = 1 m; set sqrt_radius: true to reproduce it.)
predictor:
  dt_s: 1.0
  horizon_s: 60.0
  num_rollouts: 5
  beta: 1.0
  velocity_sigma_steps: 1.5
  speed_blending: false
  no_information: stop
  location_choice: largest_motion_ratio
  search_radius_m: 1.0
  sqrt_radius: false
  max_occupancy_redraws: 10
evaluation:
  observe_points: 4
  horizons_s: [10, 20, 30, 40, 50, 60]
  horizon_tolerance_s: 0.1
  point_prediction: sampled_density   # the published ranking (mean log-density of the draws)
