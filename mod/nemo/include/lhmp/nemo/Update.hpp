#pragma once
// Online NeMo (docs/nemo.md, "Online updates"): continues training a trained model on new
// recordings only, without retraining from scratch. The past is kept in bounded memory by
//   - a replay buffer of at most replay_size velocity samples of the earlier data, balanced over
//     the updates (each batch of data keeps an equal share), stored beside the model
//     (MODEL.replay, first line "# lhmp-nemo-replay 1"), mixed into every update's training set;
//   - an L2-SP penalty λ/2 ‖θ − θ_before‖² towards the parameters before the update;
//   - a fresh Adam at a lower learning rate for a few epochs, the best epoch chosen on held-out
//     persons of the new data and the replay;
//   - optionally (update.ema_decay) a moving average of the parameters that starts from the model
//     being updated, scored and kept instead of the last iterate.
// The model's normalization never changes (its parameters were trained in it): time of day (ATC)
// keeps new hours inside the trained range; on a linear clock new data can lie beyond the trained
// [t_min, t_max], which update.linear_time decides (refused by default). New samples outside the
// spatial normalisation bounds are refused by default too (update.spatial), and an update whose
// best validation NLL is not finite or above the density floor's (−ln 1e−12 = 27.631) is refused
// instead of returned.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "lhmp/mod/Data.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/nemo/ModelFile.hpp"
#include "lhmp/nemo/Trainer.hpp"

namespace lhmp::io {
template <class S>
class Fields;
}

namespace lhmp::nemo {

/// What an update does with new samples outside a linear-time model's [t_min, t_max].
enum class LinearTimePolicy {
  kRefuse,       ///< an error naming the range and the key (the default: nothing silent)
  kClamp,        ///< trained at the nearest trained time (τ clamped to [0, 1])
  kExtrapolate,  ///< trained at their τ beyond [0, 1], as the map is queried there
};
LinearTimePolicy parseLinearTimePolicy(const std::string& name);  ///< refuse | clamp | extrapolate
std::string toString(LinearTimePolicy p);

/// What an update does with new samples outside the model's spatial normalisation bounds
/// [x_min, x_max] × [y_min, y_max] (edges inside): the feature grid's edge cells extrapolate there.
enum class SpatialPolicy {
  kRefuse,       ///< an error naming the count, the bounds and the key (the default)
  kDrop,         ///< left out of the update (the count is reported)
  kClamp,        ///< moved to the nearest point of the bounds (x and y clamped)
  kExtrapolate,  ///< trained where they lie, as `lhmp train` trains the base model's samples
};
SpatialPolicy parseSpatialPolicy(const std::string& name);  ///< refuse | drop | clamp | extrapolate
std::string toString(SpatialPolicy p);

/// True if (x, y) lies inside the normalisation bounds, edges included.
bool insideBounds(const Normalization& nz, double x_m, double y_m);
/// How many samples lie outside the normalisation bounds.
std::size_t countOutsideBounds(const Normalization& nz, const std::vector<VelocitySample>& samples);
/// The refusal under update.spatial = refuse: "update: N of M new samples lie outside ... (WHERE);
/// update.spatial = refuse; ..." (where: e.g. the files and their counts; empty: left out).
std::string outsideBoundsMessage(const Normalization& nz, std::size_t outside, std::size_t total,
                                 const std::string& where = "");

/// The `update:` section of an update config (configs/atc/online_nemo.yaml). The defaults were
/// chosen on held-out persons of the ATC train files (docs/nemo.md, "Online updates").
struct UpdateOptions {
  int epochs = 8;
  int batch_size = 256;
  double learning_rate = 1e-3;
  int replay_size = 20000;      ///< samples of the earlier data kept (0: no replay)
  double penalty_weight = 0.0;  ///< L2-SP λ (0: off)
  /// Parameter averaging during the update (as training.ema_decay; 0: off). The average starts
  /// from the model being updated: it is the first member of the plain mean of the first
  /// 1/(1 − d) steps, then an EMA; validation, the best epoch and the kept model use it.
  double ema_decay = 0.0;
  /// Decoupled weight decay during the update (as training.weight_decay; 0: off).
  double weight_decay = 0.0;
  /// Learning-rate schedule over the update's planned steps (as training.lr_schedule): constant
  /// (default) or half a cosine down to lr_min_fraction × learning_rate.
  LrSchedule lr_schedule = LrSchedule::kConstant;
  double lr_min_fraction = 0.0;  ///< cosine: the last step's rate as a fraction of learning_rate
  double validation_fraction = 0.1;
  std::uint64_t seed = 42;
  int threads = 0;  ///< 0 = all cores; deterministic per seed and thread count
  LinearTimePolicy linear_time = LinearTimePolicy::kRefuse;
  SpatialPolicy spatial = SpatialPolicy::kRefuse;
  /// Throws InvalidArgument "update.key = value; rule".
  void validate() const;
  static const io::Fields<UpdateOptions>& fields();
};

/// Parses an update config (a top-level `update:` map; unknown keys are ParseErrors).
UpdateOptions parseUpdateConfig(const std::string& yaml_text, const std::string& source = "<yaml>");
UpdateOptions loadUpdateConfig(const std::string& path);  ///< throws IoError if unreadable
std::string toYaml(const UpdateOptions& options);

/// A bounded sample of the data a model has been trained on, balanced over batches (updates).
struct ReplayBuffer {
  int capacity = 0;        ///< at most this many samples
  int batches = 0;         ///< batches of data offered so far (base data included)
  std::uint64_t seen = 0;  ///< samples offered so far
  std::vector<VelocitySample> samples;
  std::vector<int> batch;  ///< the batch of each sample (0-based)

  /// Adds a batch: every batch keeps an equal share (capacity / batches, the remainder to the
  /// oldest) — the first of its samples, which are kept in a seeded random order, so each share
  /// is a uniform subsample of its batch. Deterministic for (seed, batches).
  void add(const std::vector<VelocitySample>& batch_samples, std::uint64_t seed);
  std::size_t size() const { return samples.size(); }
};

/// The replay file beside a model: MODEL.replay.
std::string replayPathFor(const std::string& model_path);
/// Writes atomically. Throws IoError.
void saveReplay(const std::string& path, const ReplayBuffer& buffer);
/// Reads a replay file. Throws IoError if unreadable, ParseError "file:line: ..." if malformed.
ReplayBuffer loadReplay(const std::string& path);

struct UpdateRunOptions {
  std::string checkpoint_path;  ///< after every epoch; empty: none
  bool resume = false;
  std::function<void(const EpochRecord&, double eta_s)> on_epoch;
  std::function<void(const std::string&)> on_message;
  /// An ensemble model: called as member (0-based) of K, with its seed, starts (as
  /// TrainRunOptions::on_member).
  std::function<void(int member, int members, std::uint64_t seed)> on_member;
  /// Recorded in the history entry.
  std::vector<std::string> data_files;
  std::string base_map;
  std::string updated_at;  ///< a UTC time stamp (left out of the history when empty)
};

struct UpdateResult {
  NemoModel model;       ///< the updated parameters; info_json gains an "update_history" entry
  ReplayBuffer replay;   ///< the buffer with the new data added
  TrainResult training;  ///< the update's training run
  std::size_t new_samples = 0, replay_samples = 0, outside_time_range = 0;
  std::size_t outside_bounds =
      0;  ///< new samples outside the spatial bounds (before update.spatial)
  std::string history_entry_json;
};

/// The refusal of an update that ran but whose result is no model (its best validation NLL is not
/// finite or above the density floor's): nothing of it is to be written.
class UpdateRefused : public InvalidArgument {
 public:
  using InvalidArgument::InvalidArgument;
};

/// Updates a model with new samples and the replay buffer (empty: none). Throws InvalidArgument
/// for bad options, no new samples (none left after update.spatial = drop), new samples outside
/// the spatial bounds under spatial = refuse or outside a linear model's time range under
/// linear_time = refuse, and for an update whose best validation NLL (the training NLL without
/// validation persons; each member's for an ensemble) is not finite or above
/// DensityFloors::kMaxNll (27.631), with both numbers in the message (UpdateRefused).
UpdateResult update(const NemoModel& model, const ReplayBuffer& replay,
                    const std::vector<VelocitySample>& new_samples, const UpdateOptions& options,
                    const UpdateRunOptions& run = {});

}  // namespace lhmp::nemo
