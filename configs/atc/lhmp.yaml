# lhmp predict on ATC (1 Hz): the NeMo-paper protocol (DESIGN §8) — observe 3 s (4 positions),
# Δt = 1 s, predict 60 s, k = 5 rollouts, most likely by mean log-density — except that a rollout
# leaving the map's information continues at constant velocity, so every method is scored on the
# same trajectories at every horizon. configs/atc/lhmp_published.yaml has the published stop.
predictor:
  dt_s: 1.0
  horizon_s: 60.0
  num_rollouts: 5
  beta: 1.0
  velocity_sigma_steps: 1.5
  speed_blending: false
  no_information: constant_velocity
  location_choice: nearest
  search_radius_m: 1.0
  sqrt_radius: false
  max_occupancy_redraws: 10
evaluation:
  observe_points: 4
  horizons_s: [10, 20, 30, 40, 50, 60]
  horizon_tolerance_s: 0.1   # 1 Hz timestamps jitter by a few hundredths of a second
