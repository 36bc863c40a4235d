#pragma once
// Long-term motion prediction by sampling a map of dynamics, CLiFF-LHMP style (docs/predictor.md),
// and the constant-velocity floor. Both predictors are const and thread-safe; the generator is
// passed in.

#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "lhmp/mod/Data.hpp"
#include "lhmp/mod/DiscreteMap.hpp"
#include "lhmp/mod/MapOfDynamics.hpp"

namespace lhmp::predictor {

/// Occupancy test used while rolling out: true if (x, y) [m] is free space. An empty function means
/// "everything is free". It is called concurrently from the evaluation's threads (and from every
/// thread that calls a predictor's const methods), so it must be thread-safe: a pure function or
/// one that only reads shared state (OccupancyMap::isFree is).
using FreeSpaceFn = std::function<bool(double x_m, double y_m)>;

/// What a rollout does at a step where the MoD has no information (protocol step 2).
enum class NoInformation {
  kStop,              ///< the rollout ends there (published CLiFF-LHMP behaviour)
  kConstantVelocity,  ///< it continues with its current speed and heading
};

/// Which location of a discrete map answers a query during a rollout.
enum class LocationChoice {
  kNearest,  ///< the nearest valid location within the radius (the lookup used elsewhere)
  kLargestMotionRatio,  ///< the valid location with the largest motion ratio p within the radius
                        ///< (published CLiFF-LHMP); ties go to the earlier location
  /// Every valid location within the radius, pooled into one mixture with location weights ∝
  /// their motion ratio p (the share of the map's samples each was fitted to; equal weights where
  /// no location has a positive p): the same neighbourhood answers whatever the map's grid step,
  /// so a 0.2 m map is not read one noisy cell at a time. A map without discrete locations
  /// (NeMo) answers at the point itself, as with kNearest.
  kPooled,
};

/// Which component of the map's mixture a rollout step draws its velocity from.
enum class ComponentDraw {
  kWeights,  ///< component j with probability w_j (published CLiFF-LHMP)
  /// component j with probability ∝ w_j N_j(ρ_c, θ_c), its posterior given the rollout's current
  /// speed and heading (Mixture::responsibilities): the flow the person is already walking with
  /// answers, not the flows of people walking elsewhere through the same place
  kCurrentVelocity,
  /// A persistent mode per rollout: at its first map step the rollout draws component j from the
  /// posterior given its start velocity (as kCurrentVelocity), and every later step draws from
  /// the same component j, so that each rollout keeps the flow it started with instead of
  /// choosing again at every step. It needs a continuous mixture map whose component j is one
  /// output of the model everywhere (NeMo); a discrete map (a CLiFF-map, STeF) numbers its
  /// components per location, so it is an error there.
  kPersistent,
};

/// Where the start velocity of a prediction comes from (estimateStartState).
enum class StartVelocity {
  /// The recording's velocity of each observed point (the speed and heading columns, or the
  /// reader's differences where it derived them), Gaussian-weighted over the window.
  kColumns,
  /// The displacement of each observed point from the one before, divided by their time
  /// difference, Gaussian-weighted over the window the same way (the first observed point has
  /// none). With a small velocity_sigma_steps (0.3) it is the last observed displacement.
  kDisplacements,
};
/// How the per-rollout draws at the start of a prediction (start heading and speed noise, stop
/// times) are made.
enum class NoiseSampling {
  kRandom,  ///< each rollout draws its own, independently (the default)
  /// Latin hypercube over the k map rollouts: for each quantity the k draws take the quantiles
  /// (π_i + u_i) / k of its distribution, π a random permutation of 0..k−1 (one per quantity) and
  /// u_i uniform on [0, 1). Every draw still has the configured distribution, but the k draws
  /// cover it evenly, so their median and spread are those of the distribution up to 1/k (a
  /// random sample of 20 misses its median by 0.28 σ on average).
  kStratified,
};
/// A `cvm.start_velocity`: the predictor's own choice, or one of StartVelocity.
enum class CvmStartVelocity { kPredictor, kColumns, kDisplacements };

NoInformation parseNoInformation(const std::string& name);  ///< "stop" | "constant_velocity"
std::string toString(NoInformation v);
LocationChoice parseLocationChoice(
    const std::string& name);  ///< "nearest" | "largest_motion_ratio" | "pooled"
std::string toString(LocationChoice v);
ComponentDraw parseComponentDraw(const std::string& name);  ///< "weights" | "current_velocity"
std::string toString(ComponentDraw v);
StartVelocity parseStartVelocity(const std::string& name);  ///< "columns" | "displacements"
std::string toString(StartVelocity v);
NoiseSampling parseNoiseSampling(const std::string& name);  ///< "random" | "stratified"
std::string toString(NoiseSampling v);
/// The standard normal quantile Φ^{-1}(p) for p in (0, 1) (Wichura's AS 241, relative error about
/// 1e−16); −∞ / +∞ at 0 / 1, NaN outside [0, 1].
double normalQuantile(double p);
/// "predictor" | "columns" | "displacements"
CvmStartVelocity parseCvmStartVelocity(const std::string& name);
std::string toString(CvmStartVelocity v);

/// Options of the rollouts. Every default lives here; configs override them.
struct PredictorOptions {
  double dt_s = 1.0;        ///< integration step Δt [s]
  double horizon_s = 60.0;  ///< predict this far ahead [s]; ceil(horizon/dt − 1e−9) steps
  int num_rollouts = 5;     ///< k
  double beta = 1.0;        ///< heading blending λ = exp(−β Δθ²)
  double velocity_sigma_steps = 1.5;  ///< Gaussian weights over the observed window [steps]
  /// The velocities the window averages: the recording's columns or the observed displacements.
  StartVelocity start_velocity = StartVelocity::kColumns;
  bool speed_blending = false;  ///< false: keep the observed speed (published method); true:
                                ///< ρ_new = λ ρ_s + (1 − λ) ρ_c with the same λ
  /// Speed relaxation toward the map (0: off, the speed is kept): each sampled step moves the
  /// speed a fraction α = 1 − exp(−Δt / τ) of the way to the sampled speed, ρ_new = max(0, ρ_c +
  /// α (ρ_s − ρ_c)), so over about τ seconds the rollout takes on the speeds the map has seen
  /// there. Excludes speed_blending.
  double speed_relaxation_time_s = 0.0;
  /// Speed decay (0: off): every step first multiplies the rollout's speed by exp(−Δt / T), so
  /// the step ending at i Δt moves at ρ_0 exp(−i Δt / T), with T = speed_decay_time_s ·
  /// (ρ_0 / 1 m/s)^speed_decay_exponent for the rollout's start speed ρ_0 (a start speed of 0
  /// stays 0). People who are still walking after a minute have slowed down, lingered or turned
  /// back on average, and slow walkers far more often than fast ones; the map's own speeds
  /// describe everyone who passes and so speed slow walkers up instead (speed_relaxation_time_s).
  /// Composes with speed_blending and speed_relaxation_time_s (applied before them).
  double speed_decay_time_s = 0.0;
  double speed_decay_exponent = 0.0;  ///< a of T(ρ_0) above (0: the same T for every speed)
  /// Heading-blending ramp (0: off): the β of the step that ends at τ seconds after the start is
  /// β · min(1, τ / beta_ramp_s), so the rollout follows the observed velocity first and the map
  /// more and more over the first beta_ramp_s seconds.
  double beta_ramp_s = 0.0;
  /// Per-rollout start noise (0: off, no random number drawn): each rollout starts with heading
  /// θ_0 + N(0, start_heading_sigma_rad²) and speed max(0, ρ_0 + N(0, start_speed_sigma_mps²)).
  double start_heading_sigma_rad = 0.0;
  double start_speed_sigma_mps = 0.0;
  /// How a step picks the mixture component it draws from (needs a map answering with mixtures
  /// for kCurrentVelocity). Either way the drawn velocity is then blended with λ = exp(−β Δθ²).
  ComponentDraw component_draw = ComponentDraw::kWeights;
  NoInformation no_information = NoInformation::kStop;
  /// With kStop: drop the step that landed where the map has no information, so that a stopped
  /// rollout ends at its last position with information (the CLiFF-LHMP code keeps no step that
  /// lands outside the map); false keeps that step (the earlier behaviour of this code).
  bool stop_at_last_informed = false;
  LocationChoice location_choice = LocationChoice::kNearest;
  /// Search radius r_s [m] of the discrete lookup when location_choice is kLargestMotionRatio or
  /// kPooled or sqrt_radius is set; otherwise the map's own lookup (its radius) answers.
  double search_radius_m = 1.0;
  /// Reproduce the published slip (a squared distance compared with r_s): search within √r_s.
  bool sqrt_radius = false;
  /// With an occupancy test: how often a step that would end in an obstacle is redrawn before the
  /// rollout keeps its heading and stays in place for that step.
  int max_occupancy_redraws = 10;
  /// Where the map's intensity() (a CLiFF-map's motion ratio p, a NeMo map's coverage: its
  /// training samples per cell and hour over the 95th percentile of the non-empty cells' counts,
  /// capped at 1) is below this, the step has no information and `no_information` applies. 0: off.
  /// A value > 0 with a map without an intensity is an error (checkMinCoverage).
  double min_coverage = 0.0;
  /// Group start velocity (groupStart, lhmp/predictor/Neighbours.hpp): the start velocity v is
  /// averaged with the mean velocity m of the other people within group_radius_m of the start at
  /// the start time whose velocity differs from v by less than group_speed_difference_mps:
  /// (1 − group_weight) v + group_weight m. People walking together move alike, so their mean is
  /// a less noisy estimate of where each is going than one person's last step. 0: off. Needs the
  /// other people of the recording (evaluatePredictor's neighbours); the constant-velocity
  /// baseline never uses it.
  double group_radius_m = 0.0;
  double group_speed_difference_mps = 0.6;
  double group_weight = 0.3;
  /// People slower than this neither take nor give a group velocity (a standing person is not
  /// walking with anyone); 0: no minimum.
  double group_min_speed_mps = 0.0;
  /// A mixture with the noisy constant-velocity baseline (0: off): round(mixture_cvm_share · k)
  /// of the k rollouts (at most k − 1) ignore the map and keep one velocity each, heading
  /// θ_0 + N(0, mixture_heading_sigma_rad²) and speed max(0, ρ_0 + N(0, mixture_speed_sigma_mps²))
  /// from the rollout's own start (ConstantVelocityPredictor with those σ); they are drawn after
  /// the map's rollouts, so the others' random stream is unchanged. They record no map density, so
  /// the density-ranked point predictions (sampled/executed density, weighted mean, geometric
  /// median) stay the map's; the KDE-NLL and minADE see all k. Where the map's flows do not cover
  /// where people go, these rollouts keep the distribution's mass there.
  double mixture_cvm_share = 0.0;
  double mixture_heading_sigma_rad = 0.0;
  double mixture_speed_sigma_mps = 0.0;
  /// How the map rollouts' start noise and stop times are drawn (NoiseSampling): kRandom (the
  /// default) or kStratified (a Latin hypercube over the k rollouts). With neither start noise
  /// nor stops nothing is drawn either way.
  NoiseSampling start_noise_sampling = NoiseSampling::kRandom;
  /// Heading noise per step (0: off, no random number drawn): every step of a map rollout that
  /// moves adds σ √Δt · N(0, 1) to its new heading (after the blending, and on the steps that
  /// continue at constant velocity where the map has no information), a random walk of the
  /// heading that the blending pulls back toward the map's flow where the map has one.
  double heading_noise_rad_per_sqrt_s = 0.0;
  /// Stops (0: off, no random number drawn): each map rollout draws a stop time T ~ Exp(rate)
  /// [1/s] at the start (after the start noise); the step that begins at or after T and every
  /// later one leave it standing where it is (speed 0, no map sample, no density recorded). At
  /// horizon H a share 1 − exp(−rate · H) of the rollouts have stopped somewhere along their way:
  /// people stop to wait, to shop or to talk, which no flow of the map and no symmetric speed
  /// noise describes.
  double stop_rate_per_s = 0.0;
  /// Position noise per step (0: off, no random number drawn): every step of a map rollout, also
  /// a standing one (stop_rate_per_s), adds σ √Δt · N(0, 1) to x and to y (a displacement that
  /// would end in an obstacle is not taken). People who stand shift, and trackers jitter: without
  /// it the rollouts of a person who stands are stacked on one point, and the KDE of a stack puts
  /// the truth a few decimetres away at the clip of the KDE-NLL.
  double position_noise_m_per_sqrt_s = 0.0;
  /// Speed noise per step (0: off, no random number drawn): every step of a map rollout that
  /// moves adds σ √Δt · N(0, 1) to its speed (after the decay and the relaxation, before it
  /// moves; a speed is never below 0), a random walk of the speed. The spread along the track it
  /// gives grows as t^1.5, against t for start_speed_sigma_mps: with it the start noise can be
  /// smaller, for a sharper core at short horizons and the same spread at long ones.
  double speed_noise_mps_per_sqrt_s = 0.0;
  /// Importance resampling (1: off): the predictor rolls out resample_factor · k' candidates (k'
  /// the map rollouts; their start noise and stops drawn over all candidates) and keeps k' of
  /// them, drawn without replacement with probability ∝ exp(resample_temperature · ℓ̄), ℓ̄ the
  /// mean executed log-density of the candidate's steps under the map (Gumbel top-k; a candidate
  /// without any density gets the mean ℓ̄ of the others). Paths that agree with the map along
  /// their whole length are kept more often. Costs resample_factor times the rollouts.
  int resample_factor = 1;
  double resample_temperature = 1.0;
  /// The rollouts mixture_cvm_share gives the constant-velocity component.
  int mixtureCvmRollouts() const;
  /// Throws InvalidArgument naming the field, its value and the rule.
  void validate() const;
  /// Number of integration steps.
  int numSteps() const;
};

/// The state a prediction starts from: last observed position and time, current velocity.
struct StartState {
  double t_s = 0.0;
  double x_m = 0.0;
  double y_m = 0.0;
  double speed_mps = 0.0;
  double heading_rad = 0.0;  ///< [0, 2π)
};

/// Current velocity of an observed window (protocol step 1): Gaussian weights w_i = exp(−d_i² /
/// (2σ²)) with d_i = (n − 1 − i) steps from the most recent point; speed = weighted mean of the
/// points' speeds, heading = weighted circular mean of their headings. Position and time are those
/// of the last point. Throws InvalidArgument on an empty window or σ ≤ 0.
StartState estimateStartState(const std::vector<TrajectoryPoint>& observed, double sigma_steps);
/// The same with the velocities options.start_velocity names and σ = options.velocity_sigma_steps.
/// StartVelocity::kDisplacements replaces the velocity of points 1..n−1 by their displacement from
/// the point before over the time between (a point with no displacement: speed 0 and the previous
/// heading) and leaves point 0 out; a one-point window keeps its columns.
StartState estimateStartState(const std::vector<TrajectoryPoint>& observed,
                              const PredictorOptions& options);

/// One rolled-out trajectory. points[i] is the position at start.t_s + (i + 1)·dt; a rollout that
/// stopped early (NoInformation::kStop) has fewer points than the predictor's step count.
struct Rollout {
  struct Point {
    double t_s = 0.0;
    double x_m = 0.0;
    double y_m = 0.0;
    /// Floored MoD log-density of the velocity sampled for the step that led here (the sampled
    /// (ρ, θ), before blending); NaN if the step drew no sample (constant-velocity continuation or
    /// a step blocked by an obstacle after all redraws).
    double log_density = std::numeric_limits<double>::quiet_NaN();
    /// Floored MoD log-density of the velocity the rollout actually moved with on that step (speed
    /// and blended heading), under the map's answer at the position and time it moved from; NaN
    /// where log_density is NaN.
    double executed_log_density = std::numeric_limits<double>::quiet_NaN();
  };
  std::vector<Point> points;
  bool stopped = false;  ///< true if it ended early because the MoD had no information
};

/// All rollouts of one prediction.
/// The modes of a mixture forecast (the learned mixture forecaster's K trajectory modes), for
/// pictures (`lhmp predict --png-modes`): nothing scores them.
struct MixtureModes {
  std::vector<double> weights;                      ///< π_k, summing to 1
  std::vector<std::vector<Eigen::Vector2d>> means;  ///< [k][step]: absolute positions [m], 1..H
  /// [k][step]: σ_k,i (laplace: the scale b; correlated: one step's marginal √(b² + σ²)) [m]
  std::vector<std::vector<double>> spreads;
  bool laplace = false;  ///< per-axis Laplace densities instead of isotropic Gaussians
};

struct Prediction {
  StartState start;
  std::vector<Rollout> rollouts;
  /// The predictor's own point forecast at steps 1..H (the learned mixture's most likely mode;
  /// `point_prediction: model`); empty for predictors without one.
  std::vector<Eigen::Vector2d> point;
  /// The exact NLL of position (x, y) at step i (0-based) where the predictor has a density (the
  /// learned mixture forecaster); empty otherwise.
  std::function<double(int step, double x_m, double y_m)> nll_at;
  /// The mixture's modes (the learned mixture forecaster); null for predictors without.
  std::shared_ptr<const MixtureModes> modes;
};

/// What a predictor sees of one person: the start state and the observed window it came from
/// (the points up to and including the start, sorted by time; may be empty where only a start
/// state is known).
struct Observation {
  StartState start;
  std::vector<TrajectoryPoint> observed;
};

/// Interface shared by the MoD-sampling predictor, the constant-velocity floor and the learned
/// forecasters (Forecaster.hpp).
class Predictor {
 public:
  virtual ~Predictor() = default;
  /// Predicts from a start state with the caller's generator.
  virtual Prediction predict(const StartState& start, Rng& rng) const = 0;
  /// Predicts from the observed window; by default predict(observation.start, rng). Predictors
  /// that read the whole window (the learned forecasters) override it.
  virtual Prediction predictObserved(const Observation& observation, Rng& rng) const {
    return predict(observation.start, rng);
  }
  virtual const PredictorOptions& options() const = 0;
  virtual std::string name() const = 0;
};

/// predictor.min_coverage > 0 needs a map with an intensity (MapOfDynamics::hasIntensity): throws
/// InvalidArgument "predictor.min_coverage = V; ..." naming `map_name` (a path, or the type) when
/// the map has none, instead of running as if the option were off.
void checkMinCoverage(const MapOfDynamics& map, const PredictorOptions& options,
                      const std::string& map_name);

/// The CLiFF-LHMP-style sampling predictor on any MoD backend (protocol steps 2–3). Per step and
/// rollout: query the MoD at the current (x, y, t), draw a velocity (ρ_s, θ_s), record its floored
/// log-density, blend θ_new = circular mean of θ_s (weight λ) and θ_c (weight 1 − λ), keep the
/// current speed (or blend it), move by ρ (cos θ_new, sin θ_new) Δt. Heading-only backends (NaN
/// sampled speed) keep the current speed; their log-density is evaluated at the current speed.
class MoDPredictor final : public Predictor {
 public:
  /// Throws InvalidArgument on a null map, invalid options, or a discrete-lookup option
  /// (largest_motion_ratio / sqrt_radius) on a map that is not a DiscreteMap or a MapSequence of
  /// them.
  MoDPredictor(std::shared_ptr<const MapOfDynamics> map, PredictorOptions options,
               FreeSpaceFn is_free = {});
  Prediction predict(const StartState& start, Rng& rng) const override;
  const PredictorOptions& options() const override { return options_; }
  std::string name() const override { return "mod"; }

 private:
  struct Draw {
    bool found = false;
    Velocity v;
    double log_density = 0.0;
    const Mixture* mixture = nullptr;  ///< the answering mixture, when the lookup has one
    /// kPooled: the locations that answered and their weights (the executed velocity is scored
    /// under the same pooled mixture); empty otherwise.
    std::vector<CandidateLocation> pool;
    std::vector<double> pool_weights;
  };
  /// Floored log-density of the executed velocity (speed, heading) at the step's query point.
  double executedLogDensity(const Draw& d, double x_m, double y_m, double t_s, double speed_mps,
                            double heading_rad) const;
  Draw draw(double x_m, double y_m, double t_s, const Velocity& current, Rng& rng) const;
  Draw drawDiscrete(const MapOfDynamics& map, double x_m, double y_m, double t_s,
                    const Velocity& current, Rng& rng) const;
  /// search_radius_m, or its square root with sqrt_radius.
  double lookupRadius() const {
    return options_.sqrt_radius ? std::sqrt(options_.search_radius_m) : options_.search_radius_m;
  }
  /// Floored log-density of (speed, heading) under the pooled mixture of the candidates.
  double pooledLogDensity(const std::vector<CandidateLocation>& candidates,
                          const std::vector<double>& weights, double speed_mps,
                          double heading_rad) const;
  /// One velocity from the mixture, its component chosen by options_.component_draw; `mode` is
  /// the rollout's persistent component (kPersistent; −1 before its first draw).
  Velocity drawFrom(const Mixture& m, const Velocity& current, int& mode, Rng& rng) const;
  /// k map rollouts (no constant-velocity mixture, no resampling).
  Prediction rollOut(const StartState& start, int k, Rng& rng) const;
  // True if the map has an intensity at (x, y, t) and it is below options_.min_coverage.
  bool lowCoverage(double x_m, double y_m, double t_s) const;

  std::shared_ptr<const MapOfDynamics> map_;
  PredictorOptions options_;
  FreeSpaceFn is_free_;
  bool discrete_lookup_ = false;
  bool mixtures_ = true;
  std::shared_ptr<const Predictor> mixture_cvm_;  ///< the constant-velocity component, if any
};

/// Noise of the constant-velocity predictor (config section `cvm`). Each rollout keeps one
/// velocity for the whole horizon: heading θ_0 + N(0, heading_sigma_rad²), speed max(0, ρ_0 +
/// N(0, speed_sigma_mps²)). The defaults (0, 0, 1) are the deterministic constant-velocity floor.
struct CvmOptions {
  double heading_sigma_rad = 0.0;
  double speed_sigma_mps = 0.0;
  int rollouts = 1;
  /// The constant-velocity predictor's own observation window σ [steps] for the start velocity
  /// (estimateStartState); 0 = predictor.velocity_sigma_steps. Lets the baseline keep the window
  /// that is best for it when the MoD predictor's is tuned.
  double velocity_sigma_steps = 0.0;
  /// Its own start velocity source (kPredictor: predictor.start_velocity).
  CvmStartVelocity start_velocity = CvmStartVelocity::kPredictor;
  /// The MoD predictor's speed decay (PredictorOptions::speed_decay_time_s and
  /// speed_decay_exponent) for the baseline too (0: off, the velocity is constant): a comparison
  /// that shows how much of the MoD predictor's gain is the speed model and how much the map.
  double speed_decay_time_s = 0.0;
  double speed_decay_exponent = 0.0;
  /// Throws InvalidArgument naming the key (cvm.*), its value and the rule.
  void validate() const;
  /// `predictor` with velocity_sigma_steps and start_velocity replaced by these when they are set,
  /// and the group start velocity off (PredictorOptions::group_radius_m = 0).
  PredictorOptions apply(PredictorOptions predictor) const;
};

/// Constant-velocity floor: rollouts moving with the start velocity (no map), one by default; with
/// CvmOptions noise, each rollout draws its own constant velocity. With an occupancy test, a step
/// that would enter an obstacle is not taken (the rollout stays in place for that step, as the MoD
/// predictor does after its redraws), so the floor sees the same walls.
class ConstantVelocityPredictor final : public Predictor {
 public:
  explicit ConstantVelocityPredictor(PredictorOptions options, FreeSpaceFn is_free = {},
                                     CvmOptions cvm = {});
  Prediction predict(const StartState& start, Rng& rng) const override;
  const PredictorOptions& options() const override { return options_; }
  const CvmOptions& cvmOptions() const { return cvm_; }
  std::string name() const override { return "cvm"; }

 private:
  PredictorOptions options_;
  FreeSpaceFn is_free_;
  CvmOptions cvm_;
};

/// The per-trajectory generator seed: a SplitMix64 mix of (seed, index), so that results do not
/// depend on how trajectories are split over threads.
std::uint64_t trajectorySeed(std::uint64_t seed, std::uint64_t index);

}  // namespace lhmp::predictor
