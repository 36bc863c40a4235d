# The noisy constant-velocity floor on ATC (the KDE-NLL baseline of docs/predictor.md): the
# protocol of configs/atc/lhmp.yaml, and `lhmp predict --predictor cvm` draws 20 straight rollouts
# (k = predictor.num_rollouts of configs/atc/lhmp.yaml), each with its own constant heading
# θ_0 + N(0, σ_θ²) and speed max(0, ρ_0 + N(0, σ_ρ²)). Given its best shot first (issue #35,
# experiments/predictor_cvm_baseline_atc.py) on validation persons of the *_train recordings (ids
# divisible by 7; the *_test files never read):
# - its start velocity: the observed displacements with window σ = 0.75 steps, the lowest
#   validation point ADE of the deterministic constant velocity (mean over 10-60 s: 8.63 m, against
#   9.94 m for the speed/heading columns with the earlier 1.5 steps; columns 0.3-3 and
#   displacements 0.3-3 steps tried);
# - σ_θ, σ_ρ: the pooled RMS errors that `lhmp cvm-noise` measures with that start velocity on the
#   other training persons (0.8855 rad, 0.3396 m/s), scale 1 of 0.5, 0.75, 1, 1.5 by the lowest
#   validation KDE-NLL under the standard metric (mean 8.84, 8.05, 8.02, 8.32 nats).
# The σ of `lhmp cvm-noise` before (0.6935 rad, 0.2941 m/s, columns, window 1.5) is the second
# baseline the results score against (docs/results/predictor.md).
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
  heading_sigma_rad: 0.8855
  speed_sigma_mps: 0.3396
  rollouts: 20
  velocity_sigma_steps: 0.75
  start_velocity: displacements
