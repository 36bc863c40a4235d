# lhmp predict on ATC with everything the CLiFF-LHMP reference code does (trajectory_predictor.py,
# which the NeMo paper's prediction results also used), on top of configs/atc/lhmp_published.yaml
# (a rollout stops where the map has no location within r_s = 1 m; discrete maps answer with the
# location of largest motion ratio p):
# - a stopped rollout is left out of every horizon it did not reach, instead of holding its last
#   position; a trajectory whose rollouts all stopped before a horizon is left out of that horizon
#   (counted as "truncated" in the JSON);
# - trajectories in which the person moves less than 1 m between two points 10 rows apart are
#   skipped (the code's idle filter). The code's data are 2.5 Hz, so its 10 rows are 4 s
#   (`idle_window_s: 4` applies that); here 10 rows of 1 Hz ATC data are 10 s, as the table D
#   numbers of docs/results/predictor.md were made. `stop_at_last_informed: true` would also end a
#   stopped rollout at its last position with information, as the code does.
# Methods are then scored on different trajectories at each horizon, and only rollouts that stay
# inside the map for the whole horizon count: see docs/results/predictor.md.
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
  stopped_rollouts: truncate
  idle_window_points: 10
  idle_min_distance_m: 1.0
  point_prediction: sampled_density   # the published ranking (mean log-density of the draws)
