#pragma once
// Configuration of the neural map of dynamics (NeMo, docs/nemo.md): the network architecture, the
// input normalisation and the training options. Every default lives here; YAML is read into these
// structs (NemoYaml.hpp) with these values as defaults.

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace lhmp::io {
template <class S>
class Fields;
}

namespace lhmp::nemo {

/// How time enters the network (the main model and its ablations, docs/nemo.md).
enum class TimeEncoding {
  kSiren,  ///< SIREN branch 1 → H_t → F, fused into the spatial features by FiLM (the main model)
  kGrid,  ///< learnable periodic grid of K bins × F_t features, linearly interpolated, concatenated
  kFourier,  ///< [sin(2π 2ⁿ τ), cos(2π 2ⁿ τ)], n = 0..F−1, concatenated
  /// No time input: a static map, the spatial MLP [x̂, ŷ, f_s] straight into the head (the
  /// official MoDGMMFeatureModel). Needs normalization.time_mode: static.
  kNone,
};
TimeEncoding parseTimeEncoding(const std::string& name);  ///< "siren" | "grid" | "fourier" | "none"
std::string toString(TimeEncoding e);

/// How the feature grid is indexed from the normalised position x̂, ŷ ∈ [−1, 1].
enum class GridIndex {
  /// u = (x̂ + 1)/2 · (W − 1), v = (ŷ + 1)/2 · (H − 1): the grid's corner points on the bounds
  /// (every model lhmp trains, and the official SIREN / time-grid / Fourier classes).
  kCentered,
  /// u = x̂ · (W − 1), v = ŷ · (H − 1): the official MoDGMMFeatureModel, written for [0, 1] inputs
  /// but fed [−1, 1] by its own inference code, so x̂ < 0 (ŷ < 0) extrapolates from the first two
  /// columns (rows) and only x̂, ŷ ∈ [0, 1] interpolates. For importing that class exactly.
  kUnit,
};
GridIndex parseGridIndex(const std::string& name);  ///< "centered" | "unit"
std::string toString(GridIndex g);

/// The network architecture. The defaults are the published main (ATC) model.
struct NetworkConfig {
  int grid_height = 64;    ///< H: rows of the feature grid (indexed by y)
  int grid_width = 64;     ///< W: columns of the feature grid (indexed by x)
  int grid_features = 32;  ///< C: features per grid cell
  int spatial_hidden = 128;
  int spatial_out = 64;  ///< also the width of the FiLM-modulated features fed to the head
  TimeEncoding time_encoding = TimeEncoding::kSiren;
  int siren_hidden = 128;         ///< first SIREN layer width (its output is spatial_out wide)
  double siren_omega_first = 30;  ///< ω0 of the first SIREN layer
  double siren_omega_hidden = 1;  ///< ω0 of the second SIREN layer
  int time_grid_bins = 24;        ///< K of the time-grid ablation
  int time_grid_features = 16;    ///< features per time-grid bin
  int fourier_frequencies = 4;    ///< F of the Fourier ablation (2F features)
  int components = 3;             ///< J: mixture components
  /// ETH/UCY variant: dropout probability of whole samples (rows) at each dropout site (0 = off)
  /// and LayerNorm after each spatial layer and after the SIREN output.
  double dropout = 0.0;
  bool layer_norm = false;
  GridIndex grid_index = GridIndex::kCentered;  ///< feature-grid lookup (kUnit: imports only)

  /// Throws InvalidArgument "network.key = value; rule".
  void validate() const;
  /// The `network:` section's keys, docs and rules (lhmp/io/ConfigBinding.hpp).
  static const io::Fields<NetworkConfig>& fields();
  bool usesFilm() const { return time_encoding == TimeEncoding::kSiren; }
  /// Time features concatenated to the MLP input (with τ itself): the grid and Fourier ablations.
  bool concatenatesTime() const {
    return time_encoding == TimeEncoding::kGrid || time_encoding == TimeEncoding::kFourier;
  }
  /// False for time_encoding none: the network's output does not depend on time.
  bool hasTimeInput() const { return time_encoding != TimeEncoding::kNone; }
};

/// How time is normalised to τ ∈ [0, 1] (docs/math.md, Conventions).
enum class TimeMode {
  kDay,     ///< τ = ((t + utc_offset) mod 86400) / 86400
  kLinear,  ///< τ = (t − t_min) / (t_max − t_min) over the training data's range
  kStatic,  ///< τ = 0.5 for every time: one static map (the time branch sees a constant)
};
TimeMode parseTimeMode(const std::string& name);  ///< "day" | "linear" | "static"
std::string toString(TimeMode m);

/// Input normalisation, stored in the model file.
struct Normalization {
  double x_min = -60.0, x_max = 80.0, y_min = -40.0, y_max = 20.0;  ///< published ATC bounds [m]
  TimeMode time_mode = TimeMode::kDay;
  double utc_offset_s = 0.0;        ///< day mode: added to t before taking the time of day
  double t_min = 0.0, t_max = 1.0;  ///< linear mode: set from the training data when training
  void validate() const;
  /// The `normalization:` section (bounds, time_mode, utc_offset_s; t_min/t_max come from data).
  static const io::Fields<Normalization>& fields();
  double xHat(double x) const { return 2.0 * (x - x_min) / (x_max - x_min) - 1.0; }
  double yHat(double y) const { return 2.0 * (y - y_min) / (y_max - y_min) - 1.0; }
  /// τ ∈ [0, 1] for day mode; (t − t_min)/(t_max − t_min) (may leave [0, 1]) for linear mode.
  double tau(double t_s) const;
};

/// The rule that joins the two sections: a network without a time input (time_encoding none) needs
/// normalization.time_mode: static, so that the map, its coverage and every reader agree that it
/// is static. Throws InvalidArgument "normalization.time_mode = day; rule".
void checkTimeInput(const NetworkConfig& network, const Normalization& normalization);

/// How the training data is split into train and validation parts.
enum class SplitMode {
  kPerson,  ///< a seeded fraction of the persons (default; validation sees unseen people)
  kRow,     ///< a seeded fraction of the rows (the published code)
  /// whole time blocks: floor(t / block_s) mod block_modulus = block_modulus − 1 (raw time base)
  kTimeBlocks,
};
SplitMode parseSplitMode(const std::string& name);  ///< "person" | "row" | "time_blocks"
std::string toString(SplitMode m);

/// Learning-rate schedule over the planned training (docs/nemo.md, "Regularisation").
enum class LrSchedule {
  kConstant,  ///< the published fixed rate
  kCosine,    ///< half a cosine from learning_rate to lr_min_fraction × learning_rate over the
              ///< planned steps (epochs × steps per epoch); decoupled weight decay follows it
};
LrSchedule parseLrSchedule(const std::string& name);  ///< "constant" | "cosine"
/// The names of the schedules (io::Choices), shared by training.lr_schedule and update.lr_schedule.
const std::vector<std::pair<std::string, LrSchedule>>& lrScheduleChoices();
std::string toString(LrSchedule s);

/// Adam and the training loop (docs/nemo.md, "The published model").
struct TrainOptions {
  int epochs = 100;
  int batch_size = 256;
  double learning_rate = 1e-3;
  double beta1 = 0.9, beta2 = 0.999, epsilon = 1e-8;
  double validation_fraction = 0.1;
  SplitMode split = SplitMode::kPerson;
  double block_s = 60.0;   ///< time_blocks split: block length in the data's time base [s]
  int block_modulus = 10;  ///< time_blocks split: every block_modulus-th block is validation
  /// Regularisation (docs/nemo.md, "Regularisation"); every default is off, as published.
  double weight_decay = 0.0;     ///< decoupled (AdamW): p ← p − lr·wd·p each step
  double grid_smoothness = 0.0;  ///< λ of the Laplacian penalty (λ/2) Σ_edges ‖G_a − G_b‖²
  int patience = 0;  ///< stop after this many epochs without a new best validation NLL (0: off)
  LrSchedule lr_schedule = LrSchedule::kConstant;
  double lr_min_fraction = 0.0;  ///< cosine: the last step's rate as a fraction of learning_rate
  /// Parameter averaging d (0: off): after Adam step t the average A ← A + a_t·(θ − A) with
  /// a_t = emaWeight(d, t) (Trainer.hpp; the plain mean of the first 1/(1 − d) steps, then an
  /// exponential moving average). Validation, the best epoch and the model use A.
  double ema_decay = 0.0;
  std::uint64_t seed = 42;
  int threads = 0;  ///< 0 = all cores; results are deterministic for a seed and a thread count
  /// Data-parallel workers (docs/scaling.md): each Adam step takes data_parallel_workers ×
  /// batch_size samples, each worker one micro-batch of batch_size, the gradients averaged (the
  /// mean loss of the whole step); the learning rate is not scaled. 1 (default): the published
  /// step of batch_size samples, split across the threads.
  int data_parallel_workers = 1;
  /// Seed ensemble K (docs/nemo.md, "Ensembles"): K members trained one after another with seeds
  /// seed, seed + 1, …, seed + K − 1 (each its own initialisation, shuffle and validation persons);
  /// the model answers with the equal-weight mixture of their mixtures. 1 (default): one network.
  int ensemble_members = 1;
  void validate() const;
  static const io::Fields<TrainOptions>& fields();  ///< the `training:` section
};

/// A whole training config file (configs/atc/nemo.yaml).
struct NemoConfig {
  NetworkConfig network;
  Normalization normalization;
  TrainOptions training;
  /// The whole file: the three sections above.
  static const io::Fields<NemoConfig>& fields();
  void validate() const {
    network.validate();
    normalization.validate();
    checkTimeInput(network, normalization);
    training.validate();
  }
};

}  // namespace lhmp::nemo
