#pragma once
// Learned forecasters (docs/forecaster.md): the map-free MLP baseline ("the peer" of issue 40,
// kind "mlp") and the map-conditioned mixture of trajectory modes (kind "mixture"), trained by
// `lhmp train-forecaster` and served by `lhmp predict --predictor forecaster`.
//
//   tracks resampled to an exact Δt grid from their first point        -> resampleToGrid
//   training windows every `window_stride_steps` grid steps            -> forecasterWindows
//   input [x̂, ŷ (bounds → [−1, 1]), observed step displacements [m],
//          sin, cos of 2π (t mod 86400) / 86400]                        -> forecasterInput
//   output: the H future offsets from the last observed position [m]
//   loss: Σ |Δx| + |Δy| over the coordinates the truth reaches / their count in the batch
//   Adam, mini-batches (the last partial batch kept), shuffled per epoch -> trainForecaster
//
// The mixture kind adds to the input the map's answers (MapOfDynamics::query, a fixed-size
// encoding per point: mapFeatures) at the last position and along the constant-velocity
// extrapolation at map_times_s (map_path cv; map_path flow: along the path the map's own flow
// leads to, plus the path point's offset), and outputs K modes (H offsets and H spreads each) and K
// weights, trained by the exact NLL of the reached future (mixtureNll) under the mode density of
// header.density: an isotropic Gaussian per step (gaussian, the default), a product of two 1-D
// Laplace densities of one scale per step (laplace; with K = 1 and a fixed scale its NLL is the
// peer's L1 loss up to constants), or an isotropic Gaussian per step plus a loading per step on
// one latent offset shared by all steps of a draw (correlated: y_i = μ_i + b_i a + s_i ε_i,
// a, ε_i ~ N(0, I), coherent draws; H · K more outputs, the loadings, after all others).
//
// The network is an lhmp::nn::Mlp (Linear → ReLU → … → Linear) with PyTorch's default
// initialisation.

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "lhmp/mod/Data.hpp"
#include "lhmp/mod/MapOfDynamics.hpp"
#include "lhmp/predictor/Evaluation.hpp"
#include "lhmp/predictor/Predictor.hpp"

namespace lhmp::predictor {

/// A trajectory resampled to t_first + k Δt (k = 0, 1, … while ≤ t_last + 1e−9 s), positions
/// interpolated linearly in time; velocities are differences of the grid positions (central
/// inside, one-sided at the ends; velocities_from_positions is set). Person id and source are
/// kept. A trajectory with one point gives one point.
Trajectory resampleToGrid(const Trajectory& trajectory, double dt_s);

/// The windows of evaluation.window_rule = peer: every trajectory resampled to dt_s (input order;
/// the idle filter and the short-trajectory skip of evaluatePredictor then apply as usual).
std::vector<Trajectory> peerWindows(const std::vector<Trajectory>& trajectories, double dt_s);

/// What a forecaster file holds besides its parameters.
struct ForecasterHeader {
  std::string kind = "mlp";       ///< "mlp": the map-free MLP baseline; "mixture": map-conditioned
  double dt_s = 1.0;              ///< grid step [s]
  int observe_points = 4;         ///< observed grid points (the last is the prediction's start)
  int horizon_steps = 60;         ///< predicted steps
  Bounds bounds;                  ///< position scaling to [−1, 1]
  std::string time_mode = "day";  ///< sin, cos of t mod 86400 s in the data's time base
  std::vector<int> widths;        ///< the MLP's layer widths (input … output)
  std::string map_type;           ///< "" for the map-free kind
  std::string map_hash;           ///< content hash of the map file ("" for the map-free kind)
  int modes = 0;                  ///< mixture: K trajectory modes
  std::vector<double> map_times_s;  ///< mixture: map queried at last + v τ, t + τ for these τ
  bool map_zero = false;            ///< mixture: map inputs set to 0 (the ablation; no map read)
  /// mixture: the modes' density, "gaussian", "laplace" or "correlated" (ForecasterDensity). Files
  /// without the field are gaussian (the models before 2026-12-24); the field is written for
  /// laplace and correlated only, so a gaussian model's file is the one earlier builds wrote.
  std::string density = "gaussian";
  /// mixture: an auxiliary point head, H more offsets after the logits trained by the masked L1
  /// loss beside the NLL (pointHeadL1); it is the served point forecast (Prediction::point). Files
  /// without the field have none; the field is written where it is true only.
  bool point_head = false;
  /// mixture: where the map is asked, "cv" (last + v τ, the constant-velocity line) or "flow"
  /// (the flow-following path of mapFeatures, two more features per point: the path point's
  /// offset). Files without the field are cv (the models before 2026-12-24); the field is written
  /// for flow only, so a cv model's file is the one earlier builds wrote.
  std::string map_path = "cv";
  /// The frame of the observed displacements, the map's velocities and the predicted offsets:
  /// "world" (the data's axes) or "heading" (rotated so that the last observed displacement
  /// points along +x: forecasterFrameAngle; the last position and the time stay absolute, the
  /// served offsets are rotated back). Either kind. Files without the field are world (the models
  /// before 2026-12-25); the field is written for heading only.
  std::string frame = "world";
  /// What the network's offsets are measured from: "last" (the last observed position: the
  /// future offsets themselves, the peer's) or "cv" (the constant-velocity extrapolation: the
  /// network predicts the future's deviation from last + v i Δt, v the last observed displacement
  /// over its time; the served offsets add v i Δt back: forecasterCvOffsets). Either kind. Files
  /// without the field are last (the models before 2026-12-25); the field is written for cv only.
  std::string target = "last";
  /// Whether the last observed position is an input: "absolute" (scaled to [−1, 1] by the
  /// bounds: the peer's) or "none" (the two inputs held at 0: the network knows the place only
  /// through the map's answers, so that what it learns of people's motion is not tied to the
  /// recording's coordinates). Either kind. Files without the field are absolute (the models
  /// before 2026-12-25); the field is written for none only.
  std::string position = "absolute";
  /// mixture: the lookup radius [m] its discrete map (a CLiFF-map, a sequence) answered with in
  /// training, which serving uses too; written where it is not the default 1 m only, so files of
  /// the default radius are the ones earlier builds wrote.
  double map_radius_m = 1.0;
  bool mixture() const { return kind == "mixture"; }
  bool laplace() const { return density == "laplace"; }
  bool correlated() const { return density == "correlated"; }
  bool flow_path() const { return map_path == "flow"; }
  bool heading_frame() const { return frame == "heading"; }
  bool cv_target() const { return target == "cv"; }
  bool position_input() const { return position != "none"; }
  /// Map features per map time: kMapFeaturesPerPoint (cv) or kFlowMapFeaturesPerPoint (flow).
  int map_features_per_point() const {
    return flow_path() ? kFlowMapFeaturesPerPoint : kMapFeaturesPerPoint;
  }
  /// The index of the first of the correlated density's K · H loadings in the output (after the
  /// modes, the logits and the point head: the other densities' layout is unchanged).
  int loadings_offset() const {
    return modes * 3 * horizon_steps + modes + (point_head ? 2 * horizon_steps : 0);
  }
  int input_dim() const {
    return 2 + 2 * (observe_points - 1) + 2 +
           (mixture() ? static_cast<int>(map_times_s.size()) * map_features_per_point() : 0);
  }
  int output_dim() const {
    return mixture() ? loadings_offset() + (correlated() ? modes * horizon_steps : 0)
                     : 2 * horizon_steps;
  }
  int output_dim_targets() const { return 2 * horizon_steps; }  ///< targets and mask per window
  static constexpr int kMapFeaturesPerPoint = 9;
  static constexpr int kFlowMapFeaturesPerPoint = kMapFeaturesPerPoint + 2;
};

/// Features per map point: [answered, Σ w ρ cos θ, Σ w ρ sin θ, then for the two heaviest
/// components w, ρ cos θ, ρ sin θ] (zeros where the map has no answer or no second component);
/// map_path flow appends the path point's offset p(τ) − p₀ [m] (kFlowMapFeatures in all). In the
/// heading frame every velocity and offset pair is rotated by −φ (forecasterFrameAngle); the
/// map is asked at the same world points.
inline constexpr int kMapFeatures = ForecasterHeader::kMapFeaturesPerPoint;
inline constexpr int kFlowMapFeatures = ForecasterHeader::kFlowMapFeaturesPerPoint;
/// Spreads are σ = kMinSpread + softplus(u) [m] (the Laplace scale b likewise).
inline constexpr double kMinSpread = 0.05;

/// The mixture modes' per-step density of an offset y around the mode's μ with spread s:
///   kGaussian: N(y; μ, s² I), NLL log 2π + 2 log s + |y − μ|² / (2 s²);
///   kLaplace:  Laplace(y_x; μ_x, s) Laplace(y_y; μ_y, s), NLL 2 log 2s + (|Δx| + |Δy|) / s;
///   kCorrelated: over the reached steps jointly, per coordinate c (x, y independent) N(μ_c,
///     C = b bᵀ + diag(s²)), b the mode's per-step loadings on one shared latent offset: with
///     w_i = 1/s_i², D = 1 + Σ b_i² w_i, r_ci = y_ci − μ_ci, P_c = Σ b_i w_i r_ci, NLL
///     n log 2π + Σ log s_i² + log D + ½ Σ_c (Σ w_i r_ci² − P_c² / D); one step's marginal is
///     N(μ_i, (b_i² + s_i²) I).
enum class ForecasterDensity { kGaussian, kLaplace, kCorrelated };
/// "gaussian" | "laplace" | "correlated"; throws InvalidArgument "KEY = 'value'; must be one of:
/// gaussian, laplace, correlated" otherwise.
ForecasterDensity parseForecasterDensity(const std::string& name, const std::string& key);

/// "cv" | "flow"; throws InvalidArgument "KEY = 'value'; must be one of: cv, flow" otherwise.
void checkMapPath(const std::string& name, const std::string& key);
/// "world" | "heading"; throws InvalidArgument "KEY = 'value'; must be one of: world, heading".
void checkForecasterFrame(const std::string& name, const std::string& key);

/// "last" | "cv"; throws InvalidArgument "KEY = 'value'; must be one of: last, cv" otherwise.
void checkForecasterTarget(const std::string& name, const std::string& key);

/// "absolute" | "none"; throws InvalidArgument "KEY = 'value'; must be one of: absolute, none".
void checkForecasterPosition(const std::string& name, const std::string& key);

/// Thrown by trainForecaster when the map answers no query along any training window (the map
/// inputs would all be 0: a heading-only STeF-map, a map of another place or time base).
class MapAnswersNothing : public InvalidArgument {
 public:
  using InvalidArgument::InvalidArgument;
};

/// The numeric limits every model meets, checked by training before its first epoch and by
/// loadForecaster (a ParseError naming the file, line 3 and the field there): dt_s in
/// [kMinForecasterDt, kMaxForecasterDt]; observe_points in [2, 1000]; horizon_steps in
/// [1, 100000]; bounds finite with both extents ≥ kMinForecasterExtent; at most 64 map times, each
/// in [0, 1e6] s, and for map_path flow at most 100000 grid steps to the last; widths from the
/// input width to the output width, every layer 1 to kMaxForecasterWidth units (the output of K
/// modes over H steps included). Without them a hand-edited or fuzzed header made the network's
/// inputs overflow (NaN forecasts), the flow path ask for 10^300 steps, or training ran for hours
/// to write a model no build would load. Throws InvalidArgument "forecaster: FIELD = value; rule
/// (the setting it comes from)".
inline constexpr double kMinForecasterDt = 1e-3;
inline constexpr double kMaxForecasterDt = 3600.0;
inline constexpr double kMinForecasterExtent = 1e-3;
inline constexpr int kMaxForecasterWidth = 1 << 14;
void checkForecasterHeader(const ForecasterHeader& header);

/// The forecaster's horizon in steps of its grid: horizon_s / dt_s, which must be a whole number
/// (a model of 0.5 s at 1 s steps was rounded to 1 step, and then refused its own config).
/// Throws InvalidArgument "predictor.horizon_s = H; must be a whole number of predictor.dt_s = D".
int forecasterHorizonSteps(double dt_s, double horizon_s);

/// The per-step offset of the constant-velocity extrapolation in the model's frame (rotated by
/// −φ of forecasterFrameAngle): v Δt, v the last observed displacement over its time (0 where
/// that time is 0), so that step i's is i v Δt; zero unless header.target is "cv". Training
/// subtracts i v Δt from the targets, serving adds it to the network's offsets.
Eigen::Vector2d forecasterCvStep(const ForecasterHeader& header, const TrajectoryPoint* observed);

/// The heading frame's angle φ [rad] of one window (0 in the world frame): the direction of the
/// last observed displacement, or of the first-to-last one where the last is shorter than 1 mm,
/// or 0 where that is too. A world vector v is v' = R(−φ) v in the heading frame.
double forecasterFrameAngle(const ForecasterHeader& header, const TrajectoryPoint* observed);

/// The map features of one window (map_times_s.size() × header.map_features_per_point() values):
/// velocity v from the last two observed points (p₀ the last, t₀ its time); zeros with a null map
/// or header.map_zero.
///   cv: the map's answer at (p₀ + v τ, t₀ + τ) for every τ of map_times_s;
///   flow: the path p_0 = p₀, v_0 = v; for j = 1 … ceil(max τ / Δt): the map asked at (p_{j−1},
///     t₀ + jΔt); where it answers, v becomes the mean velocity ρ (cos θ, sin θ) of its component
///     nearest the current v (Euclidean; the first of equally near ones), else v is kept;
///     p_j = p_{j−1} + v Δt. p(τ) is p_j at τ = jΔt, linear between grid steps; per τ the map's
///     answer at (p(τ), t₀ + τ) (the nine cv numbers) and the offset p(τ) − p₀ [m].
void mapFeatures(const ForecasterHeader& header, const MapOfDynamics* map,
                 const TrajectoryPoint* observed, float* out);

/// The NLL of one window's reached future under the mixture output `out` (K modes × 3H then K
/// logits; mode k: offsets [x1, y1, …] then H spread parameters u): −log Σ_k π_k Π_i p(y_i; μ_ki,
/// s_ki) over the steps with mask > 0, p the density (Gaussian N(μ, s² I) by default, or the
/// product of two Laplace densities of scale s); kCorrelated: −log Σ_k π_k p_k(y) with p_k the
/// joint density of the reached steps (ForecasterDensity), the loadings b_ki at out[loadings_at +
/// k H + i] (loadings_at < 0: 3HK + K, right after the logits; a model with a point head has them
/// at header.loadings_offset()). Adds d(NLL)/d(out) to grad when not null.
template <class T>
T mixtureNll(const T* out, const float* target, const float* mask, int K, int H, T* grad,
             ForecasterDensity density = ForecasterDensity::kGaussian, int loadings_at = -1);

/// The auxiliary point head's loss: weight · Σ |Δx| + |Δy| over the reached steps (mask > 0) of
/// the H offsets `point` ([x1, y1, …], out + 3HK + K of the mixture output); adds its gradient
/// weight · sign(point − target) to grad when not null.
template <class T>
T pointHeadL1(const T* point, const float* target, const float* mask, int H, T weight, T* grad);
/// The weight of the point head's L1 [nats per m] beside the NLL.
inline constexpr double kPointHeadWeight = 1.0;

/// A decoded mixture forecast (offsets from the last observed position).
struct MixtureForecast {
  std::vector<double> weights;                      ///< π_k
  std::vector<std::vector<Eigen::Vector2d>> means;  ///< [k][step]
  std::vector<std::vector<double>> spreads;         ///< σ_k,step (Laplace: the scale b) [m]
  /// correlated: b_k,step, the loadings on the shared latent offset [m] (empty otherwise)
  std::vector<std::vector<double>> loadings;
  ForecasterDensity density = ForecasterDensity::kGaussian;
  /// The spread of one step's marginal: σ_k,step, or √(b² + σ²) for the correlated density.
  double marginalSpread(std::size_t k, int step) const;
  /// −log Σ_k π_k p(offset; μ_k,step, s_k,step), the exact NLL of a position at one step (the
  /// correlated density: its marginal N(μ, (b² + σ²) I)).
  double nllAt(int step, const Eigen::Vector2d& offset) const;
  std::size_t mostLikelyMode() const;
  /// Σ_k π_k μ_k,step: the mixture's mean offset at a step.
  Eigen::Vector2d meanAt(int step) const;
};
/// loadings_at: as mixtureNll's (kCorrelated only).
MixtureForecast decodeMixture(const float* out, int K, int H,
                              ForecasterDensity density = ForecasterDensity::kGaussian,
                              int loadings_at = -1);

/// The input of one window (header.input_dim() values) from its observed points
/// (header.observe_points of them, sorted by time).
void forecasterInput(const ForecasterHeader& header, const TrajectoryPoint* observed, float* out);

/// The trajectories' extent (the position scaling without --scale-bounds or --bounds); throws
/// InvalidArgument "KEY: the trajectories span no area; give HINT" when they span none.
Bounds trajectoryExtent(const std::vector<Trajectory>& trajectories, const std::string& key,
                        const std::string& hint);
/// The mixture's default map times: the horizon × 0, 1/12, 1/6, 1/3, 2/3.
std::vector<double> defaultMapTimes(const ForecasterHeader& header);

/// Training settings (`lhmp train-forecaster`); every default is the peer.
struct ForecasterTraining {
  int hidden_width = 256;
  int hidden_layers = 2;
  int epochs = 40;
  int batch_size = 512;
  double learning_rate = 1e-3;
  double beta1 = 0.9, beta2 = 0.999, epsilon = 1e-8;
  int window_stride_steps = 3;  ///< a training window starts every this many grid steps
  /// At least this many optimiser steps (mini-batches): the epochs are raised to
  /// ceil(min_steps / batches per epoch) where `epochs` gives fewer (small recordings; 0: off).
  int min_steps = 0;
  /// The learning rate over the training's T = epochs × batches per epoch optimiser steps:
  /// `constant` (the default; the MLP peer's) learning_rate at every step; `cosine`
  /// learning_rate · ½ (1 + cos(π (t − 1) / T)) at step t = 1 … T, from learning_rate at the
  /// first step down to nearly 0 at the last (learningRateAt).
  std::string lr_schedule = "constant";
  /// AdamW's decoupled weight decay λ (≥ 0): every step multiplies the parameters by 1 − lr·λ
  /// before Adam's update (0, the default: plain Adam, the peer's).
  double weight_decay = 0.0;
  /// The mixture's point head: the weight of its L1 loss [nats per m] beside the NLL (> 0;
  /// kPointHeadWeight, 1, by default).
  double point_head_weight = kPointHeadWeight;
  std::uint64_t seed = 0;
  int threads = 0;  ///< 0: all cores (lhmp::resolveThreads); results depend on the count
  /// Mixture: mode k's offsets start at the k-th k-means centre of the training windows'
  /// full-horizon futures (the output layer's bias), so that the modes start apart and do not
  /// collapse onto one wide mode; false: PyTorch's initialisation only (the models before
  /// 2026-12-24).
  bool mode_anchors = true;
  /// Throws InvalidArgument naming the key (`forecaster.<key> = value; rule`).
  void validate() const;
};

/// The epochs a training of `windows` windows runs: max(epochs, ceil(min_steps / ceil(windows /
/// batch_size))) (epochs where min_steps is 0).
int trainingEpochs(const ForecasterTraining& training, std::size_t windows);

/// The learning rate of optimiser step `step` (from 1) of `total` under training.lr_schedule.
double learningRateAt(const ForecasterTraining& training, std::int64_t step, std::int64_t total);

/// Throws InvalidArgument (`what = 'value'; must be one of: constant, cosine`) for another name.
void checkLrSchedule(const std::string& name, const std::string& what);

/// Training windows: every track resampled to header.dt_s, a window starting at every
/// window_stride_steps-th grid point that has observe_points points and at least one future
/// point. inputs: input_dim × n, targets: output_dim × n (offsets from the last observed point,
/// [x1, y1, x2, y2, …]), mask: 1 where the truth reaches the coordinate, else 0.
struct ForecasterWindows {
  std::vector<float> inputs, targets, mask;
  std::vector<std::int64_t> person_ids;  ///< per window
  std::size_t n = 0;
};

/// The maps of a mixture forecaster's training: `map` is the one it is served with; fold[f],
/// where given, answers the windows of the persons with id ≡ f (mod 2) and must have been built
/// without them (cross-fitting: fold[0] from `--persons train --person-modulus 2`, the odd ids;
/// fold[1] from `--persons test --person-modulus 2`, the even ids).
struct ForecasterMaps {
  std::shared_ptr<const MapOfDynamics> map;
  std::shared_ptr<const MapOfDynamics> fold[2];
};

/// Windows of the mixture kind carry the map features of `maps` (cross-fitted where fold maps are
/// given; zeros with header.map_zero).
ForecasterWindows forecasterWindows(const ForecasterHeader& header,
                                    const std::vector<Trajectory>& trajectories,
                                    int window_stride_steps, const ForecasterMaps* maps = nullptr);

/// A trained forecaster: header and parameters.
struct ForecasterModel {
  ForecasterHeader header;
  std::vector<float> params;
};

/// One line per epoch: (epoch from 1, epochs, mean training loss of the epoch, seconds so far).
using ForecasterProgressFn = std::function<void(int, int, double, double)>;

/// Where training keeps its state between epochs (empty path: no checkpoint): written after the
/// last epoch and, before it, after the first epoch that ends 10 s or more after the last write.
/// With resume and an existing checkpoint, training continues after the epoch it holds; the result
/// is bitwise the one of an uninterrupted run (same settings and thread count).
struct ForecasterCheckpoint {
  std::string path;
  bool resume = false;
  /// Before the last epoch a checkpoint is written after an epoch that ends at least this many
  /// seconds of training after the last write (0: after every epoch); always after the last.
  double every_s = 10.0;
};

/// Trains the MLP on the windows of `trajectories`. header gives dt, observed points, horizon,
/// bounds and time mode; its widths are set from the training settings. Deterministic for a seed
/// and thread count. Throws InvalidArgument when there are no windows.
ForecasterModel trainForecaster(ForecasterHeader header,
                                const std::vector<Trajectory>& trajectories,
                                const ForecasterTraining& training,
                                const ForecasterCheckpoint& checkpoint = {},
                                const ForecasterProgressFn& progress = {},
                                const ForecasterMaps* maps = nullptr);

/// Writes the model file atomically (magic line, version, JSON header line, float32 parameters).
void saveForecaster(const ForecasterModel& model, const std::string& path);
/// Reads a model file; throws ParseError naming the file, the line and the field on anything
/// malformed (wrong magic, an unknown version, a missing or out-of-range field, a parameter count
/// that does not match the widths, a truncated or corrupted parameter block).
ForecasterModel loadForecaster(const std::string& path);

/// The forecaster as a Predictor. Needs the observed window (predictObserved); predict(StartState)
/// throws InvalidArgument. options() carries the model's dt and horizon.
///   mlp: one rollout, the MLP's H offsets added to the last observed position (steps t + i Δt;
///   target cv: to the constant-velocity points last + i v Δt, and so the mixture's means and
///   point head's offsets);
///   mixture: `rollouts` independent draws from the mixture (a mode by its weight, then every
///   step μ + σ N(0, I); laplace: μ + b (L_x, L_y), L independent standard Laplace draws;
///   correlated: one a ~ N(0, I) per draw, then every step μ + b a + σ N(0, I)),
///   Prediction::point the most likely mode's mean (with a point head: the head's offsets) and
///   Prediction::nll_at the exact NLL. The map
///   must be the one the model was trained with (the caller checks its hash). `spread_scale`
///   (forecaster.spread_scale, > 0) multiplies the mixture's spreads (and the correlated
///   density's loadings, so its whole covariance by scale²) after decoding: the draws,
///   nll_at and the modes then describe the same tempered density (1: the model as trained).
///   `spread_exponent` β (forecaster.spread_exponent, in [−1, 1]) makes the factor of step i
///   (1-based, of H) spread_scale · (i / H)^(−β) (0: spread_scale at every step).
class ForecasterPredictor final : public Predictor {
 public:
  explicit ForecasterPredictor(std::shared_ptr<const ForecasterModel> model,
                               std::shared_ptr<const MapOfDynamics> map = nullptr, int rollouts = 1,
                               double spread_scale = 1.0, double spread_exponent = 0.0);
  Prediction predict(const StartState& start, Rng& rng) const override;
  Prediction predictObserved(const Observation& observation, Rng& rng) const override;
  const PredictorOptions& options() const override { return options_; }
  std::string name() const override { return "forecaster"; }
  const ForecasterModel& model() const { return *model_; }

 private:
  std::shared_ptr<const ForecasterModel> model_;
  std::shared_ptr<const MapOfDynamics> map_;
  PredictorOptions options_;
  double spread_scale_ = 1.0;
  std::vector<double> step_scale_;  ///< per step, spread_scale · (i / H)^(−β); empty: all 1
  /// The parameters in a buffer aligned as the trainer's: Eigen's kernels then do bitwise the
  /// trainer's arithmetic, whatever the alignment of model_->params.
  std::vector<float, Eigen::aligned_allocator<float>> params_;
};

/// The point rule the forecaster is scored with (lhmp predict, Python's predict): for the mixture,
/// its most likely mode (`model`) where the config leaves evaluation.point_prediction at the
/// library's default (`sampled_density`, what a config without the key gets), else the rule the
/// config names (e.g. `geometric_median` of the draws); the MLP keeps the config's (its one
/// rollout is every rule).
PointPrediction forecasterPointPrediction(const ForecasterHeader& header,
                                          PointPrediction configured);

/// FNV-1a of a file's bytes, as hex (the map's content hash in the model file).
std::string fileContentHash(const std::string& path);

/// Checks that a predict config agrees with the model: predictor.dt_s, predictor.horizon_s and
/// evaluation.observe_points; throws InvalidArgument "key = value; rule" otherwise.
void checkForecasterConfig(const ForecasterHeader& header, double dt_s, double horizon_s,
                           int observe_points, const std::string& model_path);

}  // namespace lhmp::predictor
