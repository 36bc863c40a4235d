# The second noisy constant-velocity baseline on ATC (issue #35): the sigma of `lhmp cvm-noise` as it
# measured them before the baseline was calibrated, with the start velocity it used then (the
# recording's speed and heading columns, window 1.5 steps): 0.6935 rad, 0.2941 m/s, 20 rollouts.
# configs/atc/lhmp_cvm_noisy.yaml is the calibrated one (its start velocity and sigma chosen on
# validation persons); the goals of issue #35 ask the sampler to beat both.
predictor:
  dt_s: 1.0
  horizon_s: 60.0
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
  observe_points: 4
  horizons_s: [10, 20, 30, 40, 50, 60]
  horizon_tolerance_s: 0.1   # 1 Hz timestamps jitter by a few hundredths of a second
  point_prediction: weighted_mean
  kde_bandwidth_floor_m: 0.01     # the standard KDE-NLL, as configs/atc/lhmp.yaml
  kde_bandwidth_growth_mps: 0.0
  kde_max_nll: 20.0
cvm:
  heading_sigma_rad: 0.6935
  speed_sigma_mps: 0.2941
  rollouts: 20
  velocity_sigma_steps: 1.5
  start_velocity: columns
