#pragma once
// ADE/FDE evaluation of long-term predictions (docs/predictor.md, protocol step 4): observe the
// first points of a trajectory, predict the rest, score per horizon against the ground truth
// interpolated linearly in time at the predicted timestamps.

#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <vector>

#include "lhmp/mod/Data.hpp"
#include "lhmp/predictor/Neighbours.hpp"
#include "lhmp/predictor/Predictor.hpp"

namespace lhmp::predictor {

/// How a rollout that stopped early (no MoD information, `no_information: stop`) is scored at a
/// horizon it did not reach.
enum class StoppedRollouts {
  kHold,      ///< it holds its last position (or the start) for the missing steps (our default)
  kTruncate,  ///< it is left out of that horizon (CLiFF-LHMP's code); a trajectory with no rollout
              ///< reaching the horizon is left out of it too (counted in HorizonMetrics::truncated)
};
std::string toString(StoppedRollouts s);
/// "hold" | "truncate"; throws InvalidArgument naming the value and the choices.
StoppedRollouts parseStoppedRollouts(const std::string& s);

/// Which single future a prediction's point estimate is (scored by ade_mean / fde_mean).
enum class PointPrediction {
  kSampledDensity,   ///< the rollout with the largest mean log-density of its sampled velocities
                     ///< (before blending; the published ranking)
  kExecutedDensity,  ///< the rollout with the largest mean log-density of the velocities it moved
                     ///< with, at the place and time it moved
  kMean,             ///< per step, the mean position over the rollouts that reach that step
  kMedoid,           ///< the rollout with the smallest summed ADE-distance to the others
  kWeightedMean,     ///< per step, the mean position over the rollouts that reach that step,
                     ///< weighted by exp(τ (mean executed log-density − its maximum))
  kGeometricMedian,  ///< per step, the weighted geometric median (Weiszfeld) of the same
                     ///< positions with the same weights: the point of least weighted summed
                     ///< distance, the ADE-optimal summary
  kModel,  ///< the predictor's own point forecast (Prediction::point: the learned mixture's most
           ///< likely mode); predictors without one: kMean
};
inline constexpr std::size_t kNumPointPredictions = 7;
/// Every choice, in enum order (the order of HorizonScore::by_point).
const std::array<PointPrediction, kNumPointPredictions>& allPointPredictions();
std::string toString(PointPrediction p);
/// "sampled_density" | "executed_density" | "mean" | "medoid" | "weighted_mean" |
/// "geometric_median"; throws
/// InvalidArgument naming the value and the choices.
PointPrediction parsePointPrediction(const std::string& s);

/// Which windows are predicted and scored (docs/forecaster.md).
enum class WindowRule {
  kProduct,  ///< the recorded points as they are (observe the first observe_points rows)
  /// Every trajectory resampled to an exact predictor.dt_s grid from its first point
  /// (resampleToGrid, Forecaster.hpp), one window per trajectory: its first observe_points grid
  /// points observed, the truth the later grid points (the learned MLP peer's scoring)
  kPeer,
};
std::string toString(WindowRule r);
/// "product" | "peer"; throws InvalidArgument naming the value and the choices.
WindowRule parseWindowRule(const std::string& s);

struct EvaluationOptions {
  /// Positions in the observed part; the prediction starts from the last of them.
  int observe_points = 4;
  /// Horizons [s] scored; each must be a whole number of predictor steps and ≤ its horizon.
  std::vector<double> horizons_s = {10.0, 20.0, 30.0, 40.0, 50.0, 60.0};
  /// A trajectory covers a horizon H if its last point is at or after t0 + H − tolerance; the
  /// ground truth in that last sliver is its last position. Absorbs the timestamp jitter of 1 Hz
  /// data.
  double horizon_tolerance_s = 0.1;
  /// Published CLiFF-LHMP filter (off with 0): skip a trajectory if any two of its points
  /// `idle_window_points` rows apart are less than `idle_min_distance_m` apart (someone who pauses
  /// anywhere). Reproduces the published trajectory selection; not part of the protocol.
  int idle_window_points = 0;
  /// The same filter with the window in seconds (off with 0): skip a trajectory if some point and
  /// the first point at least `idle_window_s` later are less than `idle_min_distance_m` apart. The
  /// CLiFF-LHMP code's 10 rows are 4 s of its 2.5 Hz data. Either window (or both) may be on.
  double idle_window_s = 0.0;
  double idle_min_distance_m = 1.0;
  /// Prediction starts along each trajectory (0: off, one prediction per trajectory from its
  /// beginning). With S > 0 every trajectory is cut into windows that begin at its first point at
  /// or after t_first + j S (j = 0, 1, ...) and run to its end; a window is predicted if it has
  /// observe_points + 1 points and its ground truth reaches the first horizon (the usual ETH/UCY
  /// protocol of every 20-frame window, with S = Δt for every frame). Windows of one person
  /// overlap, so their errors are correlated: test across persons, not windows. The idle filter
  /// applies to each window.
  double start_stride_s = 0.0;
  /// Which windows are scored (kPeer: one per trajectory on its resampled grid; excludes
  /// start_stride_s > 0).
  WindowRule window_rule = WindowRule::kProduct;
  /// `lhmp predict`: resample the recording's trajectories to predictor.dt_s when their median
  /// time step is more than 10 % off it (resampleTrajectories), as `lhmp calibrate` chose its
  /// settings on (it writes true). false: the recording is used as it is.
  bool resample_to_step = false;
  /// Scoring of stopped rollouts at horizons they did not reach.
  StoppedRollouts stopped_rollouts = StoppedRollouts::kHold;
  /// The point prediction scored as ade_mean / fde_mean.
  PointPrediction point_prediction = PointPrediction::kSampledDensity;
  /// KDE-NLL (the standard metric of the trajectory-prediction literature): bandwidth matrix
  /// H = m^(−1/3) Σ̂ + floor² I, Scott's rule in 2-D exactly as scipy's gaussian_kde, plus an
  /// isotropic floor [m] at the data's resolution so that one rollout or stacked / collinear
  /// rollouts (a standing person) still give a finite density. The same for every method; never
  /// chosen on a method's score.
  double kde_bandwidth_floor_m = 0.01;
  /// The floor grows with the horizon H: f(H) = kde_bandwidth_floor_m + kde_bandwidth_growth_mps ·
  /// H [m]; 0 (the standard metric, every shipped config) keeps the fixed floor. A non-zero growth
  /// is no longer the standard KDE-NLL.
  double kde_bandwidth_growth_mps = 0.0;
  /// Temperature τ of the density weights of weighted_mean and geometric_median: rollout r weighs
  /// exp(τ (ℓ_r − max ℓ)); 1 = the densities themselves, 0 = equal weights.
  double weight_temperature = 1.0;
  /// Shrinkage of the point prediction toward constant velocity (0: off): the point at step time
  /// t (from the start) becomes w c(t) + (1 − w) p(t), w = exp(−t / τ), c(t) the start position
  /// plus t times the start velocity (no decay). The rollouts and the KDE-NLL are unchanged.
  double cvm_blend_time_s = 0.0;
  /// The KDE bandwidth floor at horizon h [s].
  double kdeFloorAt(double h) const { return kde_bandwidth_floor_m + kde_bandwidth_growth_mps * h; }
  /// KDE-NLL values above this [nats] are clipped to it (Trajectron++'s log-pdf lower bound −20).
  double kde_max_nll = 20.0;
  /// Throws InvalidArgument naming the field; checks the horizons against the predictor's options.
  void validate(const PredictorOptions& predictor) const;
};

/// Ground-truth position at time t by linear interpolation between the bracketing points (sorted
/// by time). Times within `tolerance_s` outside [t_first, t_last] take the end position; farther
/// out: std::nullopt. Duplicate timestamps take the later point.
std::optional<Eigen::Vector2d> interpolatePosition(const std::vector<TrajectoryPoint>& points,
                                                   double t_s, double tolerance_s = 0.0);

/// Errors of one rollout at one horizon: ADE = mean over steps 1..n of ‖p_i − g(t_i)‖, FDE = the
/// step-n distance. With StoppedRollouts::kHold a rollout with fewer than n points (stopped) holds
/// its last position (or the start) for the remaining steps.
struct Displacement {
  double ade_m = 0.0;
  double fde_m = 0.0;
};

/// Mean floored log-density over the rollout's sampled steps among its first n points; −∞ if none.
/// executed: of the executed velocities (Rollout::Point::executed_log_density) instead of the
/// sampled ones.
double meanLogDensity(const Rollout& rollout, int n, bool executed = false);

/// Index of the most likely rollout for the first n steps: the largest meanLogDensity, ties and
/// all-−∞ to the lowest index. Requires a non-empty prediction.
std::size_t mostLikelyRollout(const Prediction& prediction, int n, bool executed = false);
/// The same among the rollouts listed in `candidates` (non-empty, indices into the prediction).
std::size_t mostLikelyRollout(const Prediction& prediction, int n,
                              const std::vector<std::size_t>& candidates, bool executed = false);

/// Position of rollout r at steps 1..n; a rollout with fewer points holds its last one (or the
/// start).
std::vector<Eigen::Vector2d> heldPositions(const Prediction& prediction, std::size_t r, int n);

/// A point prediction over the first n steps.
struct PointPath {
  std::vector<Eigen::Vector2d> positions;  ///< steps 1..n
  std::optional<std::size_t> rollout;      ///< the rollout it is (none for PointPrediction::kMean)
};
/// The point prediction among `candidates` (non-empty). kMean averages, at step i, the candidates
/// that reach step i (hold the previous mean, or the start, where none does); kWeightedMean does
/// the same with weights exp(ℓ_r − max ℓ), ℓ_r = meanLogDensity(r, n, executed) (rollouts with
/// ℓ = −∞ weigh 0 unless all do, then all weigh 1); kMedoid minimises Σ_b ADE(a, b) over the held
/// positions, ties to the lower index.
/// kGeometricMedian: per step the weighted geometric median of the positions kWeightedMean
/// averages (Weiszfeld iterations from the weighted mean). weight_temperature: τ of the weights.
PointPath pointPrediction(const Prediction& prediction, int n, PointPrediction which,
                          const std::vector<std::size_t>& candidates,
                          double weight_temperature = 1.0);
/// The same among all rollouts.
PointPath pointPrediction(const Prediction& prediction, int n, PointPrediction which,
                          double weight_temperature = 1.0);

/// `path` shrunk toward constant velocity from `start` (EvaluationOptions::cvm_blend_time_s = τ):
/// position i (time (i + 1) Δt) becomes w c + (1 − w) p with w = exp(−(i + 1) Δt / τ) and c the
/// start position plus that time times the start velocity. τ = 0 returns `path` unchanged;
/// otherwise the result is no single rollout (`rollout` empty).
PointPath blendWithConstantVelocity(PointPath path, const StartState& start, double dt_s,
                                    double tau_s);

/// The configured point prediction over all rollouts: options.point_prediction with
/// options.weight_temperature, shrunk by options.cvm_blend_time_s (steps of dt_s).
PointPath pointPrediction(const Prediction& prediction, int n, const EvaluationOptions& options,
                          double dt_s);

/// Weighted geometric median of points (non-empty, weights ≥ 0 with a positive sum): the point x
/// minimising Σ w_j ‖x − p_j‖, by Weiszfeld iterations from the weighted mean (at most 100, until a
/// step is below 1e−6 m).
Eigen::Vector2d geometricMedian(const std::vector<Eigen::Vector2d>& points,
                                const std::vector<double>& weights);

/// Negative log-likelihood of `truth` under the Gaussian KDE of `samples` (non-empty) with
/// bandwidth matrix H = m^(−1/3) Σ̂ + floor_m² I (Σ̂: sample covariance with m − 1, 0 for one
/// sample), clipped to max_nll.
double kdeNll(const std::vector<Eigen::Vector2d>& samples, const Eigen::Vector2d& truth,
              double floor_m, double max_nll);

/// The KDE of kdeNll at one horizon, with its calibration: is the sample covariance singular, and
/// does the truth lie inside the KDE's 50 % / 90 % highest-density regions?
struct KdeScore {
  double nll = 0.0;         ///< kdeNll
  bool degenerate = false;  ///< Σ̂ singular (one sample, or all on a line): only the floor spreads
  bool in_50 = false;       ///< truth inside the 50 % highest-density region
  bool in_90 = false;       ///< truth inside the 90 % highest-density region
};
/// Cells a side of the grid of kdeScore's highest-density regions (at most).
inline constexpr int kKdeRegionCells = 64;
/// kdeNll and the calibration of the same KDE. The highest-density regions are built as
/// viz::kdeContours builds its outlines: the unnormalised density on a grid of square cells over
/// the samples ± 4 bandwidths (kKdeRegionCells cells along the longer side), the cells ranked by
/// density, the region of mass α the highest cells whose summed density first reaches α of the
/// grid's total; the truth is inside if its own density is at least that of the region's last
/// cell. Σ̂ is singular when det Σ̂ ≤ 1e−12 (tr Σ̂ / 2)² (or Σ̂ = 0).
KdeScore kdeScore(const std::vector<Eigen::Vector2d>& samples, const Eigen::Vector2d& truth,
                  double floor_m, double max_nll);

/// Scores of one trajectory at one horizon.
struct HorizonScore {
  bool covered = false;             ///< ground truth reaches this horizon (and, with
                                    ///< StoppedRollouts::kTruncate, some rollout does)
  bool truncated = false;           ///< ground truth reaches it but every rollout stopped before
  std::size_t scored_rollouts = 0;  ///< rollouts scored at this horizon
  /// Rollout the configured point prediction is, for this horizon (kNoRollout for kMean).
  std::size_t most_likely = 0;
  Displacement most_likely_error;  ///< of the configured point prediction
  /// Errors of every point prediction, in allPointPredictions() order.
  std::array<Displacement, kNumPointPredictions> by_point{};
  double kde_nll = 0.0;  ///< KDE-NLL of the true position at the horizon under the scored rollouts
  /// The predictor's exact NLL of the true position at the horizon (Prediction::nll_at); NaN
  /// where it has no density.
  double model_nll = std::numeric_limits<double>::quiet_NaN();
  bool kde_degenerate = false;  ///< their covariance is singular (KdeScore::degenerate)
  bool kde_in_50 = false;       ///< the truth is inside their KDE's 50 % highest-density region
  bool kde_in_90 = false;       ///< ... and its 90 % one
  double ade_min_k_m = 0.0;     ///< min over rollouts of ADE
  double fde_min_k_m = 0.0;     ///< min over rollouts of FDE (minimised separately)
  double ade_avg_k_m = 0.0;     ///< mean over rollouts of ADE (what CLiFF-LHMP's code reports)
  double fde_avg_k_m = 0.0;     ///< mean over rollouts of FDE
};

inline constexpr std::size_t kNoRollout = static_cast<std::size_t>(-1);

/// Everything about one evaluated trajectory.
struct TrajectoryResult {
  std::size_t trajectory_index = 0;  ///< index into the evaluated trajectory list
  std::int64_t person_id = 0;
  StartState start;
  std::vector<HorizonScore> horizons;  ///< one per EvaluationOptions::horizons_s
  std::size_t rollouts = 0;            ///< rollouts of the prediction
  std::size_t rollout_points = 0;      ///< points over all its rollouts
  std::size_t stopped_rollouts = 0;    ///< rollouts that ended early (no MoD information)
  /// Rollout points reached without a MoD sample (no information: constant velocity; or a step
  /// blocked by an obstacle).
  std::size_t unsampled_points = 0;
  std::optional<Prediction> prediction;  ///< kept only when asked for
};

/// Scores one prediction against a trajectory whose observed part ends at point observe_points − 1.
TrajectoryResult scorePrediction(const Prediction& prediction, const Trajectory& trajectory,
                                 const EvaluationOptions& options, double dt_s);

/// Aggregates over trajectories at one horizon (population std, like numpy's default).
struct HorizonMetrics {
  double horizon_s = 0.0;
  std::size_t n = 0;                ///< trajectories covering this horizon
  std::size_t truncated = 0;        ///< left out: every rollout stopped before (kTruncate only)
  std::size_t scored_rollouts = 0;  ///< rollouts scored over the n trajectories
  double ade_mean = 0.0, ade_std = 0.0, fde_mean = 0.0, fde_std = 0.0;  ///< most-likely rollout
  double ade_min_k = 0.0, ade_min_k_std = 0.0, fde_min_k = 0.0, fde_min_k_std = 0.0;
  double ade_avg_k = 0.0, fde_avg_k = 0.0;  ///< mean over trajectories of the mean over rollouts
  double kde_nll_mean = 0.0, kde_nll_std = 0.0;
  /// Mean exact NLL of the predictor's density (NaN unless every covered trajectory has one).
  double model_nll_mean = std::numeric_limits<double>::quiet_NaN();
  /// Shares of the n trajectories whose rollouts' covariance is singular, and whose truth lies
  /// inside the 50 % / 90 % highest-density region of their KDE (calibrated: 0.5 / 0.9).
  double kde_degenerate_fraction = 0.0, kde_coverage_50 = 0.0, kde_coverage_90 = 0.0;
  /// Mean ADE / FDE of every point prediction, in allPointPredictions() order.
  std::array<double, kNumPointPredictions> ade_by_point{}, fde_by_point{};
};

struct EvaluationRun {
  std::vector<TrajectoryResult> trajectories;  ///< evaluated ones, in input order
  /// With EvaluationOptions::start_stride_s > 0: the windows predicted (predictionStarts of the
  /// input), which TrajectoryResult::trajectory_index then indexes; empty otherwise (it indexes
  /// the input).
  std::vector<Trajectory> windows;
  bool windowed = false;  ///< start_stride_s > 0: windows were cut (possibly none)
  std::vector<HorizonMetrics> horizons;
  std::size_t input_trajectories = 0;  ///< trajectories given (before the windows are cut)
  std::size_t skipped_short = 0;       ///< fewer than observe_points + 1 points
  std::size_t skipped_idle = 0;        ///< removed by the idle filter (idle_window_points > 0)
  std::size_t rollouts = 0;
  std::size_t rollout_points = 0;  ///< points produced over all rollouts
  std::size_t stopped_rollouts = 0;
  std::size_t unsampled_points = 0;
  /// With the group start velocity (PredictorOptions::group_radius_m > 0): the predictions whose
  /// start was averaged with at least one co-moving neighbour.
  std::size_t group_starts = 0;
  double seconds = 0.0;  ///< wall time of the prediction loop
};

/// Called with (done, total) from one thread at a time, at most about every 1 % of the work.
using ProgressFn = std::function<void(std::size_t done, std::size_t total)>;

/// Predicts and scores every trajectory long enough to observe. Trajectory i uses its own
/// generator seeded with trajectorySeed(seed, i), so results depend on the seed only, not on the
/// thread count. threads: as lhmp::resolveThreads. keep_predictions stores every Prediction.
/// neighbours: the people of the recording (all of them, not only the evaluated ones) for the
/// group start velocity; required when the predictor's options set group_radius_m > 0 (throws
/// InvalidArgument otherwise), not read when they do not. Neighbours are looked up causally: each
/// one's latest point within one step (predictor.dt_s) before the start time, never a point after
/// it.
EvaluationRun evaluatePredictor(const Predictor& predictor,
                                const std::vector<Trajectory>& trajectories,
                                const EvaluationOptions& options, std::uint64_t seed, int threads,
                                bool keep_predictions = false, const ProgressFn& progress = {},
                                const NeighbourIndex* neighbours = nullptr);

/// The first `count` points of a trajectory as a predictor observes them (what evaluatePredictor
/// and the noise estimate start from). Where the reader differentiated the velocities from the
/// positions (Trajectory::velocities_from_positions), the last point's velocity was a central
/// difference with the next, unobserved position; it becomes the backward difference of the last
/// two observed positions (with no displacement: speed 0, the previous point's heading). Throws
/// InvalidArgument if count is 0 or above the point count, or if count is 1 for such a trajectory
/// (no velocity can be had from one position without the next).
std::vector<TrajectoryPoint> observedWindow(const Trajectory& trajectory, std::size_t count);

/// The prediction windows of EvaluationOptions::start_stride_s (see there), in input order and
/// by start time within a trajectory; each keeps its person id and velocities_from_positions.
/// With start_stride_s = 0: a copy of
/// the input. Points must be sorted by time (as the readers give them).
std::vector<Trajectory> predictionStarts(const std::vector<Trajectory>& trajectories,
                                         const EvaluationOptions& options);
/// The trajectories run.trajectories[i].trajectory_index indexes: run.windows if windows were
/// cut (EvaluationRun::windowed), else `input` (the list given to evaluatePredictor).
const std::vector<Trajectory>& evaluatedTrajectories(const EvaluationRun& run,
                                                     const std::vector<Trajectory>& input);

/// True if the idle filter removes the trajectory (see EvaluationOptions::idle_window_points).
bool isIdle(const Trajectory& trajectory, int window_points, double min_distance_m);
/// True if the time-window idle filter removes it (EvaluationOptions::idle_window_s; points sorted
/// by time).
bool isIdleSeconds(const Trajectory& trajectory, double window_s, double min_distance_m);
/// True if either idle filter of the options removes it.
bool isIdle(const Trajectory& trajectory, const EvaluationOptions& options);

/// Spread of the constant-velocity error at one horizon (or pooled over all): per trajectory the
/// constant velocity that would end exactly at the true position g(t_0 + H) has heading
/// atan2(g − p_0) and speed ‖g − p_0‖ / H; the errors are their differences from the start state's
/// heading (wrapped to (−π, π]) and speed.
struct CvmNoiseHorizon {
  double horizon_s = 0.0;              ///< 0 for the pooled row
  std::size_t n = 0;                   ///< speed errors (trajectories covering the horizon)
  std::size_t n_heading = 0;           ///< heading errors (displacement ≥ min_displacement_m)
  double heading_rms_rad = 0.0;        ///< √(mean Δθ²)
  double speed_rms_mps = 0.0;          ///< √(mean Δρ²)
  double heading_mad_sigma_rad = 0.0;  ///< 1.4826 · median |Δθ| (robust σ)
  double speed_mad_sigma_mps = 0.0;    ///< 1.4826 · median |Δρ − median Δρ|
  double speed_bias_mps = 0.0;         ///< mean Δρ
};
struct CvmNoiseEstimate {
  std::vector<CvmNoiseHorizon> horizons;  ///< one per EvaluationOptions::horizons_s
  CvmNoiseHorizon pooled;                 ///< over every (trajectory, horizon) pair
  std::size_t trajectories = 0;           ///< evaluated (long enough, not idle; windows if cut)
};
/// Estimates the noise of the constant-velocity predictor (CvmOptions) from recordings, with the
/// same observation window, start state, prediction windows and idle filter as evaluatePredictor.
CvmNoiseEstimate estimateCvmNoise(const std::vector<Trajectory>& trajectories,
                                  const EvaluationOptions& options,
                                  const PredictorOptions& predictor,
                                  double min_displacement_m = 0.5);

/// Median time between consecutive points over all trajectories [s]. Throws InvalidArgument if
/// no trajectory has two points with increasing times.
double medianStepS(const std::vector<Trajectory>& trajectories);

/// Trajectories resampled to a fixed step: points at t_first + j step_s up to the last point,
/// positions linearly interpolated between the bracketing points, speed linearly and heading along
/// the shorter arc. A gap longer than three median steps of the recording splits a trajectory (the
/// parts keep the person id); parts with fewer than two points are dropped. Keeps person id, source
/// and velocities_from_positions.
std::vector<Trajectory> resampleTrajectories(const std::vector<Trajectory>& trajectories,
                                             double step_s);

/// Aggregates per-trajectory results into per-horizon metrics.
std::vector<HorizonMetrics> aggregate(const std::vector<TrajectoryResult>& results,
                                      const std::vector<double>& horizons_s);

}  // namespace lhmp::predictor
