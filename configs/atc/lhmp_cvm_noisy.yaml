# The noisy constant-velocity floor on ATC (the KDE-NLL baseline of docs/predictor.md): the
# protocol of configs/atc/lhmp.yaml, and `lhmp predict --predictor cvm` draws 20 straight rollouts,
# each with its own constant heading θ_0 + N(0, σ_θ²) and speed max(0, ρ_0 + N(0, σ_ρ²)). σ_θ and
# σ_ρ are the pooled RMS errors that `lhmp cvm-noise` measures on the ATC *_train recordings
# (persons not divisible by 7; 0.925 rad, 0.392 m/s); scripts/predictor_tune.py compared 0.5, 0.75,
# 1 and 1.5 times them on the validation persons by KDE-NLL with the KDE bandwidth rule of
# configs/atc/lhmp.yaml (floor 0.1 m + 0.2 m/s · H) and kept 0.75 (mean validation KDE-NLL 8.31,
# 8.16, 8.27, 8.60 nats; with the earlier fixed 0.1 m floor 1 × was best).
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
  velocity_sigma_steps: 1.5   # the deterministic floor's window (configs/atc/lhmp.yaml)
