#pragma once
// Internals of the NeMo trainer (Trainer.hpp), shared by its files: the seeded shuffles and the
// data fingerprint (here), the training data (TrainData.cpp), one step's gradient and the
// validation NLL (TrainStep.cpp), checkpoints (TrainCheckpoint.cpp), the epoch loop of one network
// (Trainer.cpp) and seed ensembles (Ensemble.cpp).

#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <unordered_map>
#include <vector>

#include "lhmp/nemo/Network.hpp"
#include "lhmp/nemo/Trainer.hpp"
#include "lhmp/nn/WorkerPool.hpp"

namespace lhmp::nemo::detail {

using Json = nlohmann::json;

inline std::mt19937_64 seededRng(std::uint64_t a, std::uint64_t b, std::uint64_t c) {
  std::seed_seq seq{static_cast<std::uint32_t>(a), static_cast<std::uint32_t>(a >> 32),
                    static_cast<std::uint32_t>(b), static_cast<std::uint32_t>(b >> 32),
                    static_cast<std::uint32_t>(c)};
  return std::mt19937_64(seq);
}

// Uniform integer in [0, n) by rejection from the raw 64-bit output (portable across libraries).
inline std::uint64_t uniformBelow(std::mt19937_64& rng, std::uint64_t n) {
  const std::uint64_t limit =
      std::numeric_limits<std::uint64_t>::max() - std::numeric_limits<std::uint64_t>::max() % n;
  std::uint64_t r;
  do r = rng();
  while (r >= limit);
  return r % n;
}

template <class Index>
void shuffleWith(std::vector<Index>& v, std::mt19937_64& rng) {
  for (std::size_t i = v.size(); i > 1; --i) std::swap(v[i - 1], v[uniformBelow(rng, i)]);
}

inline std::uint64_t fnv(std::uint64_t h, const void* data, std::size_t bytes) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < bytes; ++i) {
    h ^= p[i];
    h *= 1099511628211ull;
  }
  return h;
}

// Compact training rows (float32, the network's input units), one column per input.
struct CompactRows {
  std::vector<float> x, y, tau, speed, heading;
  std::size_t size() const { return x.size(); }
  void reserve(std::size_t n) {
    x.reserve(n), y.reserve(n), tau.reserve(n), speed.reserve(n), heading.reserve(n);
  }
  void push(float xv, float yv, float tv, float sv, float hv) {
    x.push_back(xv), y.push_back(yv), tau.push_back(tv), speed.push_back(sv), heading.push_back(hv);
  }
  std::size_t bytes() const { return 5 * sizeof(float) * x.capacity(); }
};

// Per-thread state for one mini-batch chunk.
struct ThreadState {
  Network<float>::Workspace ws;
  std::vector<float> x, y, tau, speed, heading, masks;
  AlignedFloats d_out, grad;
  double loss_sum = 0.0;
};

// ---- TrainData.cpp: the training data ----

// Pass 1 over the source: the count, the checks, the time range (linear mode) and what the split
// needs to know.
struct SampleCount {
  std::size_t n = 0;
  double t_lo = 0.0, t_hi = 0.0;
  std::unordered_map<std::int64_t, std::size_t> person_count;  // split: person
  std::size_t n_val_blocks = 0;                                // split: time_blocks
};
SampleCount countSamples(const SampleSource& source, const TrainOptions& opt);

// This rank's rows after the split and pass 2, and the fingerprint of all rows.
struct TrainData {
  std::size_t n = 0, n_train = 0, n_val = 0;
  CompactRows train_rows, val_rows;
  std::uint64_t fingerprint = 1469598103934665603ull;
  std::size_t split_bytes = 0;  // the row split's mask
};

// The split (which samples are validation: the person shuffle, the row shuffle or the time blocks),
// then pass 2: rank `rank` of `ranks` holds training row j and validation row v (in sample order)
// with j mod ranks = rank. Sets result's sample and person counts and rank_train_samples (a
// collective over comm when not null).
TrainData splitAndLoad(const SampleSource& source, const TrainOptions& opt, const Normalization& nz,
                       SampleCount& count, const Communicator* comm, std::size_t ranks,
                       std::size_t rank, TrainResult& result);

// ---- TrainStep.cpp: one step's gradient, the validation NLL ----

// This rank's samples of one step: their local rows and their columns in the step (for the masks).
struct StepRows {
  std::vector<std::uint32_t> rows, cols;
};

// Forward and backward of this rank's samples of a step of m samples on the pool's threads: one
// contiguous chunk per thread (W = 1, the published step) or W data-parallel micro-batches. Adds
// to every thread's gradient and sets its loss_sum; masks (kDropoutSites × m) is null without
// dropout. Returns how many thread buffers hold a part of the gradient.
int stepGradients(const Network<float>& net, const float* params, const CompactRows& train_rows,
                  const StepRows& step, int m, const float* masks, int W, int threads,
                  nn::WorkerPool& pool, std::vector<ThreadState>& ts);

// A distributed step: sums the `used` thread gradients into ts[0] (zeroing the others), then over
// the ranks, so that Adam sees one buffer, the gradient of the whole global step. Returns 1.
int sumOverRanks(const Communicator& comm, std::size_t P, int used, nn::WorkerPool& pool,
                 std::vector<ThreadState>& ts);

// The learning rate of Adam step `step` (1-based): training.learning_rate, or with
// lr_schedule: cosine half a cosine over the planned steps down to lr_min_fraction of it.
double stepLearningRate(const TrainOptions& opt, std::int64_t step, std::size_t n_train,
                        std::size_t step_samples);

// Mean NLL of the rows with the parameters at p (no dropout), deterministic per thread count (and
// rank count: each rank scores its share, the sums are added over comm); n_total is the rows of
// all ranks (NaN for none).
double validationNll(const Network<float>& net, const float* p, const CompactRows& rows,
                     std::size_t n_total, int threads, nn::WorkerPool& pool,
                     std::vector<ThreadState>& ts, const Communicator* comm);

// ---- TrainCheckpoint.cpp: checkpoints ----

Json toJson(const EpochRecord& e);
Json trainingJson(const TrainOptions& t);

// What a checkpoint holds beyond the config: the optimiser state and the run so far.
struct TrainState {
  AlignedFloats params, adam_m, adam_v, best_params;
  AlignedFloats average;  // training.ema_decay: the parameter average; empty when off
  std::int64_t step = 0;
  int epoch_done = 0;
  double best_val = std::numeric_limits<double>::infinity();
  int best_epoch = 0;
  std::vector<EpochRecord> history;
};

// Restores state from the checkpoint at path; throws ParseError/InvalidArgument naming the file if
// it is no checkpoint or belongs to another architecture, normalisation, training options
// (train_json), averaging or data (fingerprint).
// steps_per_epoch: Adam steps in one epoch of this run (the checkpoint's step must be its epochs'
// steps). Refuses a checkpoint of another run, one holding more epochs than this run trains, and
// one whose counters are out of range or disagree with its history (ParseError naming the field).
void restoreCheckpoint(const std::string& path, const NemoConfig& config, const Json& train_json,
                       std::uint64_t data_fingerprint, bool averaging, std::size_t P,
                       std::int64_t steps_per_epoch, TrainState& state);

// Writes the checkpoint of state to path (atomically).
void writeCheckpoint(const std::string& path, const NemoConfig& config, const Json& train_json,
                     std::uint64_t data_fingerprint, const TrainState& state, bool averaging);

// ---- Trainer.cpp ----

// One network (training.ensemble_members is ignored; trainStreaming runs the members).
TrainResult trainNetwork(const NemoConfig& config_in, const SampleSource& source,
                         const TrainRunOptions& run);

// ---- Ensemble.cpp ----

TrainResult trainEnsembleMembers(const NemoConfig& config, const SampleSource& source,
                                 const TrainRunOptions& run);

}  // namespace lhmp::nemo::detail
