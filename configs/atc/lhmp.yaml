# lhmp predict on ATC (1 Hz), the NeMo-paper protocol (docs/predictor.md) — observe 3 s
# (4 positions), Δt = 1 s, predict 60 s — with settings chosen by experiments/predictor_tune.py on
# validation persons of the *training* recordings (ids divisible by 7, NeMo trained by
# configs/atc/nemo.yaml without them; docs/results/predictor.md, "Tuning"); coordinate descent over
# three rounds, each value below the best of the values tried on that validation set:
# - k = 20 rollouts, the k of the noisy constant-velocity baseline (configs/atc/lhmp_cvm_noisy.yaml)
#   so that both are scored on the same number of rollouts (the tuning had kept 40 of 5, 10, 20,
#   40 by an objective with the old KDE bandwidth rule; 20 with the validation map of the config
#   before parameter averaging);
# - heading blending β = 2 (0–4 tried; 1 until the speed decay came in), ramped up over the first
#   3 s (`beta_ramp_s`: 0, 3, 10 tried); velocity window σ = 3 steps (0.5–6 tried);
# - each rollout started with its own heading N(0, 0.15²) rad off the observed one (0, 0.05, 0.15;
#   0 since issue #35, below);
# - the speed decays (third round): every step multiplies it by exp(−Δt / T) with
#   T = 960 s · (ρ_0 / 1 m/s)^16 for the start speed ρ_0 (T: 60–3840 s, exponent 0–32 tried). That is
#   a soft start-speed threshold: a rollout starting at 0.7 m/s stops within seconds (T = 3 s), at
#   0.85 m/s it slows over about a minute (T = 71 s), at 1.1 m/s it keeps its speed (T > 1 h). On the
#   validation persons a third of those still tracked after 60 s end within 12 m of where they
#   started, and they are the slow walkers; relaxing toward the map's speeds (5, 20, 60 s) and start
#   speed noise (0.1 m/s) lost (by an ADE objective with the old KDE bandwidth rule; both are on
#   since issue #35, below);
# - the point prediction `geometric_median` (per step the weighted geometric median of the
#   rollouts, density weights with temperature 1; 0.5–4 tried; equal weights since issue #35).
# KDE-NLL: the standard metric (scipy's gaussian_kde with Scott's rule on the k positions at the
# horizon, log-density clipped at -20) with the one floor of 0.01 m, the data's resolution, the same
# for every method; the growth with the horizon is off (it was chosen on methods' scores).
# A rollout leaving the map's information continues at constant velocity, so every method is
# scored on the same trajectories at every horizon.
# configs/atc/lhmp_published.yaml has the published protocol (k = 5, β = 1, σ = 1.5, stop at the
# edge, the sampled-density ranking).
# 2026-12-24: the group start velocity (the start averaged with the people within 1.5 m walking
# alike, |dv| < 0.6 m/s, weight 0.3), one stage on the same validation persons (1, 1.5, 2 m tried):
# objective 0.6169 -> 0.6117. Its neighbours are everyone in the --data files; the ATC test files
# hold a tenth of the people of each hour, so the goals pass the *_train files of the same hours as
# --context-data (everyone in the mall at the time).
# 2026-12-24, issue #35 item 2: a calibrated distribution of futures, chosen on the same carve
# (validation persons: ids divisible by 7 of the *_train files; the NeMo map trained by
# configs/atc/nemo.yaml on the other persons; k = 20, free space, first windows) by the objective
# of `lhmp calibrate`, J = mean over 10-60 s of ADE / ADE(deterministic cvm) + minADE /
# minADE(noisy cvm) + 0.1 x (KDE-NLL - KDE-NLL(noisy cvm)), coordinate descent, the last values
# by the mean J of three seeds (docs/predictor.md, "A calibrated distribution of futures"):
# J 2.43 -> 1.21 (the noisy constant velocity: 2.08), mean KDE-NLL 13.60 -> 6.99 (8.02).
# - the rollouts were a bundle of one speed: half the windows were at the 20-nat clip. Each now
#   starts with its own speed, rho_0 + 0.26 m/s x N(0, 1) (0.77 x the noisy baseline's
#   sigma; 0.2-0.5 tried), the 20 draws stratified (a Latin hypercube: one in each twentieth of
#   the distribution, so that their median is the observed speed); no start heading noise (the
#   blending and the map carry the heading; 0-0.3 rad tried);
# - component_draw: current_velocity (the flow the person walks with answers; weights lost);
# - stops: each rollout stands still from a time T ~ Exp(0.005 / s) on (0-0.02 tried);
# - speed relaxation toward the map over 30 s (0, 30, 120 s tried);
# - start velocity from the observed displacements with window 3 steps (the columns, 0.75 and
#   1.5 steps tried), with position noise 0.15 m / sqrt(s) (0.1-0.4 tried) so that the
#   rollouts of a person who stands are not stacked on one point;
# - evaluation.weight_temperature: 0 (with speed noise the density weights favour the map's
#   typical speed, and stopped rollouts, over the person's own: 60 s ADE 16.8 m at 1, 11.1 m
#   at 0).
# 2026-12-24, issue #35 item 2, second round (same carve, same objective J, mean over seeds 42,
# 1 and 2; docs/predictor.md, "A calibrated distribution of futures", second round): importance
# resampling, each prediction rolls out 2 x 20 candidates and keeps 20 of them without
# replacement with probability ~ exp(0.5 x the candidate's mean executed log-density under the
# map): J 1.195 -> 1.144, mean KDE-NLL 6.97 -> 6.83 (temperature 0.1, 0.3, 0.5, 1 and factors
# 3, 5, 8 tried; a factor of 2 keeps lhmp predict within twice its time). Tried and not kept: a
# persistent component per rollout (component_draw: persistent, J +0.01), a speed random walk
# (0.02-0.06 m/s/sqrt(s), with start speed noise 0.18-0.26), and on top of the resampling start
# speed noise 0.22 and 0.30, position noise 0.2, start heading noise 0.05, heading noise 0.05,
# beta 1 and 4, stops 0.01, no speed relaxation (none lower by more than the seed-to-seed spread).
predictor:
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
  point_prediction: geometric_median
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
