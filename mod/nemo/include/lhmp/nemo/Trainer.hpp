#pragma once
// Training of the NeMo map (docs/nemo.md): Adam on shuffled mini-batches of the semi-wrapped NLL, a
// seeded train/validation split (by person by default), the best-validation parameters kept,
// an atomic checkpoint after every epoch and an exact resume. Deterministic for a seed and a thread
// count: the split, every epoch's shuffle and dropout masks derive from (seed, epoch) only, each
// mini-batch is split into fixed per-thread chunks and the gradients are summed in thread order.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "lhmp/io/DataReaders.hpp"
#include "lhmp/mod/Data.hpp"
#include "lhmp/nemo/ModelFile.hpp"
#include "lhmp/nemo/NemoConfig.hpp"

namespace lhmp::nemo {

/// One epoch's numbers.
struct EpochRecord {
  int epoch = 0;                ///< 1-based
  double train_nll = 0.0;       ///< mean mini-batch NLL over the epoch (dropout on)
  double validation_nll = 0.0;  ///< mean NLL on the validation part (NaN without one)
  double seconds = 0.0;         ///< wall time of the epoch (training + validation)
  double samples_per_s = 0.0;   ///< training samples per second
  bool best = false;            ///< the best validation NLL so far
};

/// Collective operations of a distributed run (docs/scaling.md; `lhmp train --distributed` gives
/// MPI's). The trainer library itself does not link MPI. Every function is called by all ranks in
/// the same order.
struct Communicator {
  int rank = 0, size = 1;
  std::function<void(float* data, std::size_t n)> sum_floats;    ///< in place, over all ranks
  std::function<void(double* data, std::size_t n)> sum_doubles;  ///< in place, over all ranks
};

/// A training set read on demand: calling it passes every sample to the function, in chunks, in
/// the same order on every call (io::forEachSample over recordings or a data cache). The trainer
/// calls it once, or twice in linear time mode or for the person and row splits (to count before
/// it allocates), and keeps only its compact rows.
using SampleSource = std::function<void(const io::SampleChunkFn& fn)>;

/// One seed-ensemble member's run (trainStreaming with training.ensemble_members > 1).
struct EnsembleMemberResult {
  std::uint64_t seed = 0;
  std::string checkpoint_path;
  std::string message;
  int epochs_completed = 0, best_epoch = 0;
  double best_validation_nll = 0.0;
  std::size_t train_samples = 0, validation_samples = 0;
  double seconds = 0.0;
  bool stopped_early = false;
  std::vector<EpochRecord> history;
};

struct TrainResult {
  enum class Status { kCompleted, kNothingToDo };
  Status status = Status::kCompleted;
  std::string message;
  int epochs_completed = 0;  ///< including epochs restored from a checkpoint
  int best_epoch = 0;
  double best_validation_nll = 0.0;
  std::size_t train_samples = 0, validation_samples = 0;
  std::size_t train_persons = 0, validation_persons = 0;
  double seconds = 0.0;        ///< wall time of this run (restored epochs not included)
  bool stopped_early = false;  ///< training.patience ended the run before training.epochs
  std::vector<EpochRecord> history;
  NemoModel model;  ///< the best-validation parameters (their average with training.ema_decay)
  /// Bytes the trainer held per sample of its share for the data (rows and indices), at its peak.
  double data_bytes_per_sample = 0.0;
  /// The communicator's size (1 without one): a distributed run whose processes each came up as
  /// a world of their own shows 1 here.
  int world_size = 1;
  /// The training rows each rank held (rank order; one entry in a one-process run); they sum to
  /// train_samples.
  std::vector<std::size_t> rank_train_samples;
  /// training.ensemble_members K > 1: every member's run, in order (the fields
  /// above are member 1's, except seconds, the sum, and status, kNothingToDo only if no member
  /// trained). Empty for one network.
  std::vector<EnsembleMemberResult> members;
};

struct TrainRunOptions {
  std::string checkpoint_path;  ///< written atomically after every epoch; empty: none
  bool resume = false;          ///< continue from checkpoint_path if it exists
  std::function<void(const EpochRecord&, double eta_s)> on_epoch;  ///< progress
  std::function<void(const std::string&)> on_message;              ///< info lines
  /// A seed ensemble (training.ensemble_members = K > 1): called as member (0-based) of K, with
  /// its seed, starts; its epochs then count from 1 again.
  std::function<void(int member, int members, std::uint64_t seed)> on_member;
  /// Continued training (lhmp update, Update.hpp): start from these parameters instead of a seeded
  /// initialisation (empty: initialise). They also anchor the penalty below, and with
  /// training.ema_decay they are the average's first member: after Adam step t the average is
  /// emaUpdate(…, t + 1) of the iterates, starting from these parameters (the plain mean of them
  /// and the first iterates, then an EMA), instead of emaUpdate(…, t) starting from step 1's
  /// iterate.
  std::vector<float> initial_params;
  /// L2-SP penalty weight λ: adds λ/2 ‖θ − θ_initial‖² to every mini-batch's mean loss (0: off;
  /// needs initial_params).
  double anchor_weight = 0.0;
  /// Keep config.normalization as given (linear mode: t_min/t_max are not reset from the data, so
  /// τ may leave [0, 1]); a model's normalization must stay the one its parameters were trained in.
  bool keep_normalization = false;
  /// Distributed data-parallel run (docs/scaling.md): this rank holds the training rows j with
  /// j mod size = rank, every step's gradient is summed over the ranks, and only rank 0 writes the
  /// checkpoint. Null: one process.
  const Communicator* communicator = nullptr;
};

/// Normalised training rows (float32, the network's input units).
struct TrainingRows {
  std::vector<float> x_hat, y_hat, tau, speed, heading;
  std::vector<std::int64_t> person;
  std::vector<double> t_s;  ///< raw time (for the time_blocks split)
  std::size_t size() const { return x_hat.size(); }
};

/// Normalises samples; in linear time mode first sets normalization.t_min/t_max from them.
/// Throws InvalidArgument if a sample is not finite or linear mode has a zero time range.
TrainingRows prepareRows(const std::vector<VelocitySample>& samples, Normalization& normalization);

/// Trains on samples with config (config.training.threads workers). Throws InvalidArgument for a
/// bad config or an empty data set, ParseError/InvalidArgument if a checkpoint to resume does not
/// belong to this config and data.
TrainResult train(const NemoConfig& config, const std::vector<VelocitySample>& samples,
                  const TrainRunOptions& run = {});

/// train() reading the samples from a source (memory: about 24 bytes per sample for
/// the rows and the shuffle, docs/scaling.md). Identical results to the overload above on the same
/// samples.
///
/// A seed ensemble (training.ensemble_members = K > 1; docs/nemo.md "Ensembles"): K runs one after
/// another, member k (0-based) with training.seed + k and the checkpoint
/// ensembleCheckpointPath(run.checkpoint_path, k), each resumable on its own; the model holds every
/// member's best parameters (NemoModel::ensemble_params) and the ensemble's config. Not with
/// run.initial_params or a communicator (InvalidArgument naming the key).
TrainResult trainStreaming(const NemoConfig& config, const SampleSource& source,
                           const TrainRunOptions& run = {});

/// Member k's checkpoint: the path itself for k = 0, PATH.member<k+1> after it (empty stays empty).
std::string ensembleCheckpointPath(const std::string& path, int k);

/// The time_blocks validation split: floor(t / block_s) mod modulus = modulus − 1.
bool isValidationBlock(double t_s, double block_s, int modulus);

/// The feature-grid smoothness penalty (training.grid_smoothness; docs/nemo.md): returns
/// R = (λ/2) Σ ‖G_a − G_b‖² over horizontally and vertically adjacent cells of the H × W × C grid
/// (row-major, features contiguous) and, if grad is not null, adds ∂R/∂G to it.
template <class T>
double gridSmoothnessPenalty(const T* grid, int height, int width, int features, T lambda, T* grad);

/// Parameter averaging (training.ema_decay = d > 0; docs/nemo.md): the weight of Adam step t's
/// parameters (t = 1, 2, … over the whole run) in the average, a_t = 1 − min(d, (t − 1)/t). The
/// first 1/(1 − d) steps are averaged with equal weights (a_t = 1/t; step 1 copies the
/// parameters), later ones exponentially (a_t = 1 − d), so the average never holds the random
/// initialisation and needs no bias correction.
double emaWeight(double decay, std::int64_t step);

/// One averaging step over n values: average[i] += a·(params[i] − average[i]), a =
/// emaWeight(decay, step) (the trainer runs the same update inside its Adam loop).
void emaUpdate(float* average, const float* params, std::size_t n, double decay, std::int64_t step);

/// A fixed-seed Fisher–Yates shuffle (portable: uses only the generator's raw output).
void shuffleIndices(std::vector<std::size_t>& v, std::uint64_t seed_a, std::uint64_t seed_b);

}  // namespace lhmp::nemo
