#include "lhmp/nemo/Trainer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <unordered_map>

#include "lhmp/mod/Angles.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/Format.hpp"
#include "lhmp/mod/Parallel.hpp"
#include "lhmp/mod/Validate.hpp"
#include "lhmp/nemo/Loss.hpp"
#include "lhmp/nemo/NemoYaml.hpp"
#include "lhmp/nemo/Network.hpp"
#include "lhmp/nn/Adam.hpp"
#include "lhmp/nn/WorkerPool.hpp"

namespace lhmp::nemo {
namespace {

using Json = nlohmann::json;
using Clock = std::chrono::steady_clock;
constexpr int kEvalSubBatch = 1024;

std::mt19937_64 seededRng(std::uint64_t a, std::uint64_t b, std::uint64_t c) {
  std::seed_seq seq{static_cast<std::uint32_t>(a), static_cast<std::uint32_t>(a >> 32),
                    static_cast<std::uint32_t>(b), static_cast<std::uint32_t>(b >> 32),
                    static_cast<std::uint32_t>(c)};
  return std::mt19937_64(seq);
}

// Uniform integer in [0, n) by rejection from the raw 64-bit output (portable across libraries).
std::uint64_t uniformBelow(std::mt19937_64& rng, std::uint64_t n) {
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

std::uint64_t fnv(std::uint64_t h, const void* data, std::size_t bytes) {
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

Json toJson(const EpochRecord& e) {
  return Json{{"epoch", e.epoch},
              {"train_nll", e.train_nll},
              {"validation_nll", std::isfinite(e.validation_nll) ? Json(e.validation_nll) : Json()},
              {"seconds", e.seconds},
              {"samples_per_s", e.samples_per_s},
              {"best", e.best}};
}

EpochRecord recordFromJson(const Json& j) {
  EpochRecord e;
  e.epoch = j.at("epoch").get<int>();
  e.train_nll = j.at("train_nll").get<double>();
  e.validation_nll = j.at("validation_nll").is_null() ? std::numeric_limits<double>::quiet_NaN()
                                                      : j.at("validation_nll").get<double>();
  e.seconds = j.at("seconds").get<double>();
  e.samples_per_s = j.at("samples_per_s").get<double>();
  e.best = j.at("best").get<bool>();
  return e;
}

Json trainingJson(const TrainOptions& t) {
  Json j{{"batch_size", t.batch_size},
         {"learning_rate", t.learning_rate},
         {"beta1", t.beta1},
         {"beta2", t.beta2},
         {"epsilon", t.epsilon},
         {"validation_fraction", t.validation_fraction},
         {"split", toString(t.split)},
         {"seed", t.seed},
         {"threads", resolveThreads(t.threads)}};
  if (t.split == SplitMode::kTimeBlocks) {
    j["block_s"] = t.block_s;
    j["block_modulus"] = t.block_modulus;
  }
  if (t.weight_decay > 0) j["weight_decay"] = t.weight_decay;
  if (t.grid_smoothness > 0) j["grid_smoothness"] = t.grid_smoothness;
  if (t.patience > 0) j["patience"] = t.patience;
  if (t.lr_schedule != LrSchedule::kConstant) {
    j["lr_schedule"] = toString(t.lr_schedule);
    j["lr_min_fraction"] = t.lr_min_fraction;
  }
  if (t.ema_decay > 0) j["ema_decay"] = t.ema_decay;
  return j;
}

// Per-thread state for one mini-batch chunk.
struct ThreadState {
  Network<float>::Workspace ws;
  std::vector<float> x, y, tau, speed, heading, masks;
  AlignedFloats d_out, grad;
  double loss_sum = 0.0;
};

}  // namespace

bool isValidationBlock(double t_s, double block_s, int modulus) {
  std::int64_t r = static_cast<std::int64_t>(std::floor(t_s / block_s)) % modulus;
  if (r < 0) r += modulus;
  return r == modulus - 1;
}

template <class T>
double gridSmoothnessPenalty(const T* grid, int height, int width, int features, T lambda,
                             T* grad) {
  // R = (λ/2) Σ over horizontally and vertically adjacent cells a, b of ‖G_a − G_b‖²;
  // ∂R/∂G_a = λ Σ_{b ∈ nbr(a)} (G_a − G_b) (minus λ times the discrete Laplacian).
  const int C = features;
  double r = 0.0;
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u) {
      const T* a = grid + (static_cast<std::size_t>(v) * width + u) * C;
      T* ga = grad ? grad + (static_cast<std::size_t>(v) * width + u) * C : nullptr;
      if (u + 1 < width) {
        const T* b = a + C;
        T* gb = ga ? ga + C : nullptr;
        for (int c = 0; c < C; ++c) {
          const T d = a[c] - b[c];
          r += static_cast<double>(d) * d;
          if (ga) ga[c] += lambda * d, gb[c] -= lambda * d;
        }
      }
      if (v + 1 < height) {
        const T* b = a + static_cast<std::size_t>(width) * C;
        T* gb = ga ? ga + static_cast<std::size_t>(width) * C : nullptr;
        for (int c = 0; c < C; ++c) {
          const T d = a[c] - b[c];
          r += static_cast<double>(d) * d;
          if (ga) ga[c] += lambda * d, gb[c] -= lambda * d;
        }
      }
    }
  return 0.5 * static_cast<double>(lambda) * r;
}
template double gridSmoothnessPenalty<float>(const float*, int, int, int, float, float*);
template double gridSmoothnessPenalty<double>(const double*, int, int, int, double, double*);

double emaWeight(double decay, std::int64_t step) {
  const double t = static_cast<double>(std::max<std::int64_t>(step, 1));
  return 1.0 - std::min(decay, (t - 1.0) / t);
}

void emaUpdate(float* average, const float* params, std::size_t n, double decay,
               std::int64_t step) {
  const Eigen::Map<const Eigen::ArrayXf> p(params, static_cast<Eigen::Index>(n));
  Eigen::Map<Eigen::ArrayXf> avg(average, static_cast<Eigen::Index>(n));
  if (step <= 1) {
    avg = p;  // exactly, whatever the buffer held
    return;
  }
  avg += static_cast<float>(emaWeight(decay, step)) * (p - avg);
}

void shuffleIndices(std::vector<std::size_t>& v, std::uint64_t seed_a, std::uint64_t seed_b) {
  auto rng = seededRng(seed_a, seed_b, 0x5fu);
  shuffleWith(v, rng);
}

TrainingRows prepareRows(const std::vector<VelocitySample>& samples, Normalization& nz) {
  if (nz.time_mode == TimeMode::kLinear && !samples.empty()) {
    double lo = samples.front().t_s, hi = lo;
    for (const auto& s : samples) {
      lo = std::min(lo, s.t_s);
      hi = std::max(hi, s.t_s);
    }
    if (!(hi > lo))
      throw InvalidArgument("linear time mode: the training data spans no time (t_min = t_max = " +
                            std::to_string(lo) + ")");
    nz.t_min = lo;
    nz.t_max = hi;
  }
  nz.validate();
  TrainingRows r;
  const std::size_t n = samples.size();
  r.x_hat.resize(n);
  r.y_hat.resize(n);
  r.tau.resize(n);
  r.speed.resize(n);
  r.heading.resize(n);
  r.person.resize(n);
  r.t_s.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto& s = samples[i];
    if (!std::isfinite(s.x_m) || !std::isfinite(s.y_m) || !std::isfinite(s.t_s) ||
        !std::isfinite(s.speed_mps) || !std::isfinite(s.heading_rad))
      throw InvalidArgument("training sample " + std::to_string(i) + " is not finite");
    r.x_hat[i] = static_cast<float>(nz.xHat(s.x_m));
    r.y_hat[i] = static_cast<float>(nz.yHat(s.y_m));
    r.tau[i] = static_cast<float>(nz.tau(s.t_s));
    r.speed[i] = static_cast<float>(s.speed_mps);
    r.heading[i] = static_cast<float>(wrapTo2Pi(s.heading_rad));
    r.person[i] = s.person_id;
    r.t_s[i] = s.t_s;
  }
  return r;
}

TrainResult train(const NemoConfig& config, const std::vector<VelocitySample>& samples,
                  const TrainRunOptions& run) {
  const SampleSource source = [&samples](const io::SampleChunkFn& fn) {
    if (!samples.empty()) fn(samples.data(), samples.size());
  };
  return trainStreaming(config, source, run);
}

namespace {
// One network (training.ensemble_members is ignored; trainStreaming runs the members).
TrainResult trainNetwork(const NemoConfig& config_in, const SampleSource& source,
                         const TrainRunOptions& run);
TrainResult trainEnsembleMembers(const NemoConfig& config, const SampleSource& source,
                                 const TrainRunOptions& run);
}  // namespace

TrainResult trainStreaming(const NemoConfig& config, const SampleSource& source,
                           const TrainRunOptions& run) {
  config.validate();
  if (config.training.ensemble_members == 1) return trainNetwork(config, source, run);
  return trainEnsembleMembers(config, source, run);
}

namespace {
TrainResult trainNetwork(const NemoConfig& config_in, const SampleSource& source,
                         const TrainRunOptions& run) {
  NemoConfig config = config_in;
  config.validate();
  const TrainOptions& opt = config.training;
  const int threads = resolveThreads(opt.threads);
  const Communicator* comm =
      run.communicator && run.communicator->size > 1 ? run.communicator : nullptr;
  const std::size_t R = comm ? static_cast<std::size_t>(comm->size) : 1;
  const std::size_t rank = comm ? static_cast<std::size_t>(comm->rank) : 0;
  const bool writer = rank == 0;

  // Pass 1: count, check, the time range (linear mode) and what the split needs to know.
  std::size_t n = 0;
  double t_lo = 0.0, t_hi = 0.0;
  std::unordered_map<std::int64_t, std::size_t> person_count;
  std::size_t n_val_blocks = 0;
  source([&](const VelocitySample* s, std::size_t k) {
    for (std::size_t i = 0; i < k; ++i, ++n) {
      const VelocitySample& v = s[i];
      if (!std::isfinite(v.x_m) || !std::isfinite(v.y_m) || !std::isfinite(v.t_s) ||
          !std::isfinite(v.speed_mps) || !std::isfinite(v.heading_rad))
        throw InvalidArgument("training sample " + std::to_string(n) + " is not finite");
      if (n == 0) t_lo = t_hi = v.t_s;
      t_lo = std::min(t_lo, v.t_s);
      t_hi = std::max(t_hi, v.t_s);
      if (opt.split == SplitMode::kPerson) ++person_count[v.person_id];
      if (opt.split == SplitMode::kTimeBlocks &&
          isValidationBlock(v.t_s, opt.block_s, opt.block_modulus))
        ++n_val_blocks;
    }
  });
  if (n == 0) throw InvalidArgument("train: no training samples");
  if (n > std::numeric_limits<std::uint32_t>::max())
    throw InvalidArgument("train: " + std::to_string(n) +
                          " samples; at most 4294967295 in one run (32-bit row indices)");
  Normalization& nz = config.normalization;
  if (!run.keep_normalization && nz.time_mode == TimeMode::kLinear) {
    if (!(t_hi > t_lo))
      throw InvalidArgument("linear time mode: the training data spans no time (t_min = t_max = " +
                            std::to_string(t_lo) + ")");
    nz.t_min = t_lo;
    nz.t_max = t_hi;
  }
  nz.validate();

  const Network<float> net(config.network);
  const std::size_t P = net.numParams();
  if (!run.initial_params.empty() && run.initial_params.size() != P)
    throw InvalidArgument("train: initial parameters have " +
                          std::to_string(run.initial_params.size()) + " values, the network " +
                          std::to_string(P));
  if (run.anchor_weight != 0.0 && (run.initial_params.empty() || !(run.anchor_weight > 0.0) ||
                                   !std::isfinite(run.anchor_weight)))
    throw InvalidArgument("train: anchor_weight = " + std::to_string(run.anchor_weight) +
                          "; must be finite, >= 0 and needs initial parameters");
  const int D = net.outputDim();
  const int J = config.network.components;
  auto msg = [&](const std::string& m) {
    if (run.on_message && writer) run.on_message(m);
  };

  // Split: which samples are validation (the same sets as ever: the person shuffle, the row
  // shuffle and the blocks are unchanged), decided before the rows are made.
  TrainResult result;
  std::size_t n_val = 0;
  std::vector<std::int64_t> val_persons;
  std::vector<std::uint8_t> val_mask;  // row split: 1 byte per sample
  if (opt.split == SplitMode::kPerson) {
    std::vector<std::int64_t> persons;
    persons.reserve(person_count.size());
    for (const auto& pc : person_count) persons.push_back(pc.first);
    std::sort(persons.begin(), persons.end());
    std::vector<std::size_t> order(persons.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    auto rng = seededRng(opt.seed, 0, 0x59u);
    shuffleWith(order, rng);
    std::size_t n_val_p =
        static_cast<std::size_t>(std::llround(opt.validation_fraction * persons.size()));
    if (opt.validation_fraction > 0 && n_val_p == 0 && persons.size() >= 2) n_val_p = 1;
    for (std::size_t i = 0; i < n_val_p; ++i) val_persons.push_back(persons[order[i]]);
    std::sort(val_persons.begin(), val_persons.end());
    for (const auto id : val_persons) n_val += person_count[id];
    result.validation_persons = n_val_p;
    result.train_persons = persons.size() - n_val_p;
  } else if (opt.split == SplitMode::kTimeBlocks) {
    n_val = n_val_blocks;
  } else {
    std::vector<std::uint32_t> order(n);
    for (std::size_t i = 0; i < n; ++i) order[i] = static_cast<std::uint32_t>(i);
    auto rng = seededRng(opt.seed, 0, 0x59u);
    shuffleWith(order, rng);
    n_val = static_cast<std::size_t>(std::llround(opt.validation_fraction * n));
    val_mask.assign(n, 0);
    for (std::size_t k = 0; k < n_val; ++k) val_mask[order[k]] = 1;
  }
  person_count = {};
  const std::size_t n_train = n - n_val;
  if (n_train == 0) throw InvalidArgument("train: the split left no training samples");
  result.train_samples = n_train;
  result.validation_samples = n_val;

  // Pass 2: the rows of this rank (training row j and validation row v in sample order; rank r
  // holds those with j mod ranks = r) and the data fingerprint of all of them.
  CompactRows train_rows, val_rows;
  train_rows.reserve((n_train + R - 1 - rank) / R);
  val_rows.reserve((n_val + R - 1 - rank) / R);
  std::uint64_t data_fp = 1469598103934665603ull;
  {
    std::size_t i = 0, j = 0, v = 0;
    source([&](const VelocitySample* s, std::size_t k) {
      for (std::size_t q = 0; q < k; ++q, ++i) {
        const VelocitySample& smp = s[q];
        const float row[5] = {
            static_cast<float>(nz.xHat(smp.x_m)), static_cast<float>(nz.yHat(smp.y_m)),
            static_cast<float>(nz.tau(smp.t_s)), static_cast<float>(smp.speed_mps),
            static_cast<float>(wrapTo2Pi(smp.heading_rad))};
        data_fp = fnv(data_fp, row, sizeof row);
        data_fp = fnv(data_fp, &smp.person_id, sizeof smp.person_id);
        bool val = false;
        if (opt.split == SplitMode::kPerson)
          val = std::binary_search(val_persons.begin(), val_persons.end(), smp.person_id);
        else if (opt.split == SplitMode::kTimeBlocks)
          val = isValidationBlock(smp.t_s, opt.block_s, opt.block_modulus);
        else
          val = val_mask[i] != 0;
        const std::size_t pos = val ? v++ : j++;
        if (pos % R == rank)
          (val ? val_rows : train_rows).push(row[0], row[1], row[2], row[3], row[4]);
      }
    });
    if (i != n || j != n_train || v != n_val)
      throw InvalidArgument("train: the sample source gave " + std::to_string(i) +
                            " samples on its second pass, " + std::to_string(n) +
                            " on its first (it must give the same samples every time)");
  }
  // Who holds what: the world's size and every rank's training rows (a collective: every rank
  // sums its own count into its slot), so a run that came up as one-rank jobs shows it.
  result.world_size = run.communicator ? run.communicator->size : 1;
  {
    std::vector<double> shard(R, 0.0);
    shard[rank] = static_cast<double>(train_rows.size());
    if (comm) comm->sum_doubles(shard.data(), R);
    result.rank_train_samples.assign(R, 0);
    for (std::size_t r = 0; r < R; ++r)
      result.rank_train_samples[r] = static_cast<std::size_t>(std::llround(shard[r]));
  }
  const std::size_t split_bytes = val_mask.capacity();
  val_mask = {};
  val_persons = {};

  // State.
  AlignedFloats params(P), adam_m(P, 0.f), adam_v(P, 0.f), best_params;
  // Parameter averaging (training.ema_decay): the average, updated after every Adam step; empty
  // when off (the old code path).
  const bool averaging = opt.ema_decay > 0.0;
  AlignedFloats average;
  auto plain = [](const AlignedFloats& a) { return std::vector<float>(a.begin(), a.end()); };
  auto aligned = [](const std::vector<float>& a) { return AlignedFloats(a.begin(), a.end()); };
  std::int64_t step = 0;
  int epoch_done = 0;
  double best_val = std::numeric_limits<double>::infinity();
  int best_epoch = 0;
  std::vector<EpochRecord> history;
  if (!run.initial_params.empty()) {
    // A continued run resumes only onto the same starting point and penalty.
    data_fp = fnv(data_fp, run.initial_params.data(), P * sizeof(float));
    data_fp = fnv(data_fp, &run.anchor_weight, sizeof(double));
  }
  Json train_json = trainingJson(opt);
  if (comm) train_json["ranks"] = comm->size;
  if (run.initial_params.empty()) {
    auto rng = seededRng(opt.seed, 0, 0x1u);
    net.initialise(params.data(), rng);
  } else {
    params = aligned(run.initial_params);
  }
  const float anchor_lambda = static_cast<float>(run.anchor_weight);
  const float* anchor = run.anchor_weight > 0.0 ? run.initial_params.data() : nullptr;
  best_params = params;
  if (averaging) average = params;
  // A continued run (initial_params) starts the average from its starting point: those parameters
  // are its first member (the average's step counter runs one ahead of Adam's), so an update's
  // average is the mean of the model being updated and its iterates, never of the iterates alone.
  const std::int64_t average_offset = run.initial_params.empty() ? 0 : 1;

  if (run.resume && !run.checkpoint_path.empty() && std::filesystem::exists(run.checkpoint_path)) {
    const NemoFile ck = readNemoFile(run.checkpoint_path);
    const std::string& path = run.checkpoint_path;
    if (ck.kind != "checkpoint") throw ParseError(path + ": not a NeMo training checkpoint");
    const Json extra = Json::parse(ck.extra_json);
    auto same = [&](const Json& a, const Json& b, const char* what) {
      if (a != b)
        throw InvalidArgument(path + ": cannot resume: the checkpoint's " + std::string(what) +
                              " differ from this run's (" + a.dump() + " vs " + b.dump() + ")");
    };
    {
      NemoFile tmp;
      tmp.network = config.network;
      tmp.normalization = config.normalization;
      // Compare through the file's own JSON encoding.
      auto enc = [](const NemoFile& f) {
        return Json{{"n", f.network.grid_height},
                    {"w", f.network.grid_width},
                    {"c", f.network.grid_features},
                    {"e", toString(f.network.time_encoding)},
                    {"j", f.network.components},
                    {"h", f.network.spatial_hidden},
                    {"o", f.network.spatial_out},
                    {"s", f.network.siren_hidden},
                    {"d", f.network.dropout},
                    {"l", f.network.layer_norm},
                    {"tm", toString(f.normalization.time_mode)},
                    {"b",
                     {f.normalization.x_min, f.normalization.x_max, f.normalization.y_min,
                      f.normalization.y_max}},
                    {"t", {f.normalization.t_min, f.normalization.t_max}}};
      };
      same(enc(ck), enc(tmp), "architecture or normalisation");
    }
    {
      // An average cannot be rebuilt from the iterates: say so before the generic comparison.
      const Json& ck_training = extra.at("training");
      const bool ck_averaging = ck_training.contains("ema_decay");
      if (ck_averaging != averaging)
        throw InvalidArgument(
            path + ": cannot resume: the checkpoint was trained with training.ema_decay = " +
            (ck_averaging ? ck_training.at("ema_decay").dump() : std::string("0")) +
            " and this run has training.ema_decay = " + formatNumber(opt.ema_decay) +
            (averaging ? " (the checkpoint holds no parameter average to continue)" : "") +
            "; use the checkpoint's value or start a new run without --resume");
    }
    same(extra.at("training"), train_json, "training options (or thread count)");
    if (extra.at("data_fingerprint").get<std::uint64_t>() != data_fp)
      throw InvalidArgument(path + ": cannot resume: the checkpoint was trained on other data");
    params = aligned(ck.array("params", path));
    adam_m = aligned(ck.array("adam_m", path));
    adam_v = aligned(ck.array("adam_v", path));
    best_params = aligned(ck.array("best_params", path));
    if (averaging) average = aligned(ck.array("ema", path));
    if (params.size() != P || adam_m.size() != P || adam_v.size() != P || best_params.size() != P ||
        (averaging && average.size() != P))
      throw ParseError(path + ": checkpoint arrays have the wrong size");
    step = extra.at("step").get<std::int64_t>();
    epoch_done = extra.at("epochs_completed").get<int>();
    best_val = extra.at("best_validation_nll").is_null()
                   ? std::numeric_limits<double>::infinity()
                   : extra.at("best_validation_nll").get<double>();
    best_epoch = extra.at("best_epoch").get<int>();
    for (const auto& e : extra.at("history")) history.push_back(recordFromJson(e));
    msg("resumed from " + path + " after epoch " + std::to_string(epoch_done));
  }

  const int B = opt.batch_size;
  nn::WorkerPool pool(threads);
  std::vector<ThreadState> ts(threads);
  for (auto& t : ts) t.grad.assign(P, 0.f);
  const bool dropout = config.network.dropout > 0.0;
  const float keep_scale = static_cast<float>(1.0 / (1.0 - config.network.dropout));
  std::vector<float> batch_masks;
  float decay = static_cast<float>(opt.learning_rate * opt.weight_decay);
  const float smooth_lambda = static_cast<float>(opt.grid_smoothness);
  const std::size_t grid_off = net.layout().grid;

  // Mean NLL of the validation rows with the parameters at p (no dropout), deterministic per
  // thread count (and rank count: each rank scores its share, the sums are added).
  auto evaluate = [&](const float* p) {
    if (n_val == 0) return std::numeric_limits<double>::quiet_NaN();
    const CompactRows& rows = val_rows;
    const std::size_t n_local = rows.size();
    const std::size_t n_sub = (n_local + kEvalSubBatch - 1) / kEvalSubBatch;
    std::vector<double> sums(threads, 0.0);
    pool.run(n_sub, [&](std::size_t b, std::size_t e, int tid) {
      ThreadState& t = ts[tid];
      double acc = 0.0;
      for (std::size_t s = b; s < e; ++s) {
        const std::size_t lo = s * kEvalSubBatch, hi = std::min(n_local, lo + kEvalSubBatch);
        const int m = static_cast<int>(hi - lo);
        Network<float>::Batch bt{
            rows.x.data() + lo, rows.y.data() + lo, m, rows.tau.data() + lo, m, nullptr, nullptr};
        net.forward(p, bt, t.ws);
        for (int i = 0; i < m; ++i)
          acc += mixtureNll<float>(t.ws.out.col(i).data(), J, rows.speed[lo + i],
                                   rows.heading[lo + i], nullptr);
      }
      sums[tid] = acc;
    });
    double total = 0.0;
    for (double s : sums) total += s;
    if (comm) comm->sum_doubles(&total, 1);
    return total / static_cast<double>(n_val);
  };

  const auto run_start = Clock::now();
  double run_epoch_seconds = 0.0;
  int run_epochs = 0;
  // The epoch's shuffle of all training rows (global positions); this rank's rows are those
  // with position mod ranks = rank, stored at position / ranks.
  std::vector<std::uint32_t> perm(n_train);
  // The step's samples this rank computes: local row and column in the step (for the masks).
  std::vector<std::uint32_t> step_rows, step_cols;
  const int W = opt.data_parallel_workers;
  const std::size_t step_samples = static_cast<std::size_t>(B) * W;
  result.data_bytes_per_sample =
      static_cast<double>(train_rows.bytes() + val_rows.bytes() + perm.capacity() * 4 +
                          std::max(split_bytes, 2 * 4 * step_samples)) /
      static_cast<double>((n + R - 1 - rank) / R);
  bool stopped_early = false;
  for (int epoch = epoch_done + 1; epoch <= opt.epochs; ++epoch) {
    if (opt.patience > 0 && best_epoch > 0 && epoch - 1 - best_epoch >= opt.patience) {
      stopped_early = true;
      msg("stopped early after epoch " + std::to_string(epoch - 1) +
          ": no better validation NLL in " + std::to_string(opt.patience) + " epochs");
      break;
    }
    const auto t0 = Clock::now();
    for (std::size_t k = 0; k < n_train; ++k) perm[k] = static_cast<std::uint32_t>(k);
    auto rng = seededRng(opt.seed, static_cast<std::uint64_t>(epoch), 0x2u);
    shuffleWith(perm, rng);
    double epoch_loss = 0.0;
    for (std::size_t lo = 0; lo < perm.size(); lo += step_samples) {
      const int m = static_cast<int>(std::min<std::size_t>(step_samples, perm.size() - lo));
      if (dropout) {
        // Whole samples dropped (Dropout1d on batch × features), one draw per site and sample.
        batch_masks.resize(static_cast<std::size_t>(kDropoutSites) * m);
        std::uniform_real_distribution<double> uni(0.0, 1.0);
        for (auto& v : batch_masks) v = uni(rng) < config.network.dropout ? 0.f : keep_scale;
      }
      step_rows.clear();
      step_cols.clear();
      for (int c = 0; c < m; ++c) {
        const std::uint32_t g = perm[lo + c];
        if (g % R == rank) {
          step_rows.push_back(static_cast<std::uint32_t>(g / R));
          step_cols.push_back(static_cast<std::uint32_t>(c));
        }
      }
      const int m_local = static_cast<int>(step_rows.size());
      const float scale = 1.0f / static_cast<float>(m);
      // Forward and backward of the step's local samples [b, e) on one thread; adds to its
      // gradient and loss.
      auto chunk = [&](ThreadState& t, std::size_t b, std::size_t e) {
        const int k = static_cast<int>(e - b);
        if (k <= 0) return;
        t.x.resize(k), t.y.resize(k), t.tau.resize(k), t.speed.resize(k), t.heading.resize(k);
        for (int i = 0; i < k; ++i) {
          const std::size_t r = step_rows[b + i];
          t.x[i] = train_rows.x[r], t.y[i] = train_rows.y[r], t.tau[i] = train_rows.tau[r];
          t.speed[i] = train_rows.speed[r], t.heading[i] = train_rows.heading[r];
        }
        const float* masks = nullptr;
        if (dropout) {
          t.masks.resize(static_cast<std::size_t>(kDropoutSites) * k);
          for (int s = 0; s < kDropoutSites; ++s)
            for (int i = 0; i < k; ++i) t.masks[s * k + i] = batch_masks[s * m + step_cols[b + i]];
          masks = t.masks.data();
        }
        Network<float>::Batch bt{t.x.data(), t.y.data(), k, t.tau.data(), k, nullptr, masks};
        net.forward(params.data(), bt, t.ws);
        t.d_out.resize(static_cast<std::size_t>(D) * k);
        double acc = 0.0;
        for (int i = 0; i < k; ++i)
          acc += mixtureNll<float>(t.ws.out.col(i).data(), J, t.speed[i], t.heading[i],
                                   t.d_out.data() + static_cast<std::size_t>(i) * D, scale);
        t.loss_sum += acc;
        net.backward(params.data(), bt, t.ws, t.d_out.data(), t.grad.data());
      };
      for (auto& t : ts) t.loss_sum = 0.0;
      if (W == 1) {
        // The published step: the batch split into one contiguous chunk per thread.
        pool.run(static_cast<std::size_t>(m_local),
                 [&](std::size_t b, std::size_t e, int tid) { chunk(ts[tid], b, e); });
      } else {
        // Data-parallel workers: micro-batch w is the step's samples [w·mb, (w+1)·mb), one
        // forward/backward each; a thread runs its workers one after the other.
        const std::size_t mb = (static_cast<std::size_t>(m_local) + W - 1) / W;
        pool.run(static_cast<std::size_t>(W), [&](std::size_t b, std::size_t e, int tid) {
          for (std::size_t w = b; w < e; ++w)
            chunk(ts[tid], std::min<std::size_t>(w * mb, m_local),
                  std::min<std::size_t>((w + 1) * mb, m_local));
        });
      }
      for (const auto& t : ts) epoch_loss += t.loss_sum;
      int used = std::min<int>(threads, std::max(1, W == 1 ? m_local : W));
      if (comm) {
        // Sum this rank's thread gradients into ts[0], then over the ranks; Adam below then sees
        // one buffer, the gradient of the whole global step.
        pool.run(P, [&](std::size_t b, std::size_t e, int) {
          using Arr = Eigen::Map<Eigen::ArrayXf>;
          const Eigen::Index len = static_cast<Eigen::Index>(e - b);
          Arr g(ts[0].grad.data() + b, len);
          for (int tid = 1; tid < used; ++tid) {
            Arr o(ts[tid].grad.data() + b, len);
            g += o;
            o.setZero();
          }
        });
        used = 1;
        comm->sum_floats(ts[0].grad.data(), P);
      }
      // Sum the per-thread gradients in thread order, then Adam (as torch.optim.Adam).
      ++step;
      const double bc1 = 1.0 - std::pow(opt.beta1, static_cast<double>(step));
      const double bc2 = 1.0 - std::pow(opt.beta2, static_cast<double>(step));
      double lr = opt.learning_rate;
      if (opt.lr_schedule == LrSchedule::kCosine) {
        // Half a cosine over the planned steps: step 1 at learning_rate, the last planned step at
        // lr_min_fraction × learning_rate; the step counter survives a resume.
        const double planned = static_cast<double>(opt.epochs) *
                               static_cast<double>((n_train + step_samples - 1) / step_samples);
        const double progress = planned > 1 ? std::min(1.0, (step - 1) / (planned - 1)) : 1.0;
        const double floor = opt.lr_min_fraction;
        lr *= floor + (1.0 - floor) * 0.5 * (1.0 + std::cos(3.14159265358979323846 * progress));
        decay = static_cast<float>(lr * opt.weight_decay);
      }
      const float step_size = static_cast<float>(lr / bc1);
      const float bc2_sqrt = static_cast<float>(std::sqrt(bc2));
      const float b1 = static_cast<float>(opt.beta1), b2 = static_cast<float>(opt.beta2);
      const float eps = static_cast<float>(opt.epsilon);
      nn::AdamStep adam;
      adam.step_size = step_size;
      adam.bc2_sqrt = bc2_sqrt;
      adam.b1 = b1;
      adam.b2 = b2;
      adam.eps = eps;
      adam.decay = decay;
      if (smooth_lambda > 0)
        gridSmoothnessPenalty(params.data() + grid_off, config.network.grid_height,
                              config.network.grid_width, config.network.grid_features,
                              smooth_lambda, ts[0].grad.data() + grid_off);
      pool.run(P, [&](std::size_t b, std::size_t e, int) {
        using Arr = Eigen::Map<Eigen::ArrayXf>;
        const Eigen::Index len = static_cast<Eigen::Index>(e - b);
        Arr g(ts[0].grad.data() + b, len);
        for (int tid = 1; tid < used; ++tid) g += Arr(ts[tid].grad.data() + b, len);
        Arr p(params.data() + b, len), mm(adam_m.data() + b, len), vv(adam_v.data() + b, len);
        if (anchor) g += anchor_lambda * (p - Eigen::Map<const Eigen::ArrayXf>(anchor + b, len));
        nn::adamUpdate(p, mm, vv, g, adam);
        // Zero the gradient buffers for the next step while they are in cache.
        for (int tid = 0; tid < used; ++tid) Arr(ts[tid].grad.data() + b, len).setZero();
        if (averaging)
          emaUpdate(average.data() + b, params.data() + b, e - b, opt.ema_decay,
                    step + average_offset);
      });
    }
    if (comm) comm->sum_doubles(&epoch_loss, 1);
    const auto t1 = Clock::now();
    EpochRecord rec;
    rec.epoch = epoch;
    rec.train_nll = epoch_loss / static_cast<double>(perm.size());
    // With averaging, validation and the kept parameters are the average's; the training NLL
    // above stays the raw parameters'.
    const AlignedFloats& scored = averaging ? average : params;
    rec.validation_nll = evaluate(scored.data());
    const double crit = n_val == 0 ? rec.train_nll : rec.validation_nll;
    if (std::isfinite(crit) && crit < best_val) {
      best_val = crit;
      best_epoch = epoch;
      best_params = scored;
      rec.best = true;
    }
    const auto t2 = Clock::now();
    rec.seconds = std::chrono::duration<double>(t2 - t0).count();
    rec.samples_per_s =
        static_cast<double>(perm.size()) / std::chrono::duration<double>(t1 - t0).count();
    history.push_back(rec);
    epoch_done = epoch;
    run_epoch_seconds += rec.seconds;
    ++run_epochs;
    if (!run.checkpoint_path.empty() && writer) {
      NemoFile ck;
      ck.kind = "checkpoint";
      ck.network = config.network;
      ck.normalization = config.normalization;
      Json hist = Json::array();
      for (const auto& h : history) hist.push_back(toJson(h));
      ck.extra_json = Json{
          {"training", train_json},
          {"data_fingerprint", data_fp},
          {"step", step},
          {"epochs_completed", epoch_done},
          {"epochs_planned", opt.epochs},
          {"best_validation_nll", std::isfinite(best_val) ? Json(best_val) : Json()},
          {"best_epoch", best_epoch},
          {"history",
           hist}}.dump();
      ck.arrays = {{"params", plain(params)},
                   {"adam_m", plain(adam_m)},
                   {"adam_v", plain(adam_v)},
                   {"best_params", plain(best_params)}};
      if (averaging) ck.arrays.push_back({"ema", plain(average)});
      writeNemoFile(run.checkpoint_path, ck);
    }
    if (run.on_epoch) run.on_epoch(rec, run_epoch_seconds / run_epochs * (opt.epochs - epoch));
  }

  if (!stopped_early && opt.patience > 0 && best_epoch > 0 && epoch_done < opt.epochs &&
      epoch_done - best_epoch >= opt.patience)
    stopped_early = true;  // a resumed run that had already stopped
  result.stopped_early = stopped_early;
  result.status = run_epochs == 0 && (epoch_done >= opt.epochs || stopped_early) && !history.empty()
                      ? TrainResult::Status::kNothingToDo
                      : TrainResult::Status::kCompleted;
  result.message =
      result.status == TrainResult::Status::kNothingToDo
          ? "checkpoint already holds all " + std::to_string(opt.epochs) + " epochs"
          : "trained " + std::to_string(epoch_done) + " epochs" +
                (stopped_early ? " (stopped early, patience " + std::to_string(opt.patience) + ")"
                               : "");
  result.epochs_completed = epoch_done;
  result.best_epoch = best_epoch;
  result.best_validation_nll = best_val;
  result.seconds = std::chrono::duration<double>(Clock::now() - run_start).count();
  result.history = history;
  result.model.network = config.network;
  result.model.normalization = config.normalization;
  result.model.params = plain(best_params);
  result.model.training_config_yaml = toYaml(config);
  Json hist = Json::array();
  for (const auto& h : history) hist.push_back(toJson(h));
  result.model.info_json = Json{
      {"training", train_json},
      {"epochs_completed", epoch_done},
      {"best_epoch", best_epoch},
      {"best_validation_nll", std::isfinite(best_val) ? Json(best_val) : Json()},
      {"train_samples", result.train_samples},
      {"validation_samples", result.validation_samples},
      {"history", hist}}.dump();
  return result;
}
}  // namespace

std::string ensembleCheckpointPath(const std::string& path, int k) {
  if (path.empty() || k == 0) return path;
  return path + ".member" + std::to_string(k + 1);
}

namespace {
TrainResult trainEnsembleMembers(const NemoConfig& config, const SampleSource& source,
                                 const TrainRunOptions& run) {
  const int K = config.training.ensemble_members;
  if (!run.initial_params.empty())
    throw InvalidArgument(validate::message("training.ensemble_members", std::to_string(K),
                                            "continued training takes one network (1)"));
  if (run.communicator && run.communicator->size > 1)
    throw InvalidArgument(validate::message("training.ensemble_members", std::to_string(K),
                                            "a distributed run trains one network (1)"));
  TrainResult out;
  bool any_trained = false;
  for (int k = 0; k < K; ++k) {
    NemoConfig member = config;
    member.training.ensemble_members = 1;
    member.training.seed = config.training.seed + static_cast<std::uint64_t>(k);
    TrainRunOptions ro = run;
    ro.checkpoint_path = ensembleCheckpointPath(run.checkpoint_path, k);
    if (run.on_member) run.on_member(k, K, member.training.seed);
    if (run.on_message)
      run.on_message("ensemble member " + std::to_string(k + 1) + "/" + std::to_string(K) +
                     " (seed " + std::to_string(member.training.seed) + ")");
    TrainResult r = trainNetwork(member, source, ro);
    any_trained = any_trained || r.status == TrainResult::Status::kCompleted;
    EnsembleMemberResult m;
    m.seed = member.training.seed;
    m.checkpoint_path = ro.checkpoint_path;
    m.message = r.message;
    m.epochs_completed = r.epochs_completed;
    m.best_epoch = r.best_epoch;
    m.best_validation_nll = r.best_validation_nll;
    m.train_samples = r.train_samples;
    m.validation_samples = r.validation_samples;
    m.seconds = r.seconds;
    m.stopped_early = r.stopped_early;
    m.history = r.history;
    if (k == 0) {
      out = std::move(r);
      out.members.clear();
    } else {
      if (r.model.normalization.t_min != out.model.normalization.t_min ||
          r.model.normalization.t_max != out.model.normalization.t_max)
        throw InvalidArgument("ensemble member " + std::to_string(k + 1) +
                              ": its normalisation differs from member 1's");
      out.model.ensemble_params.push_back(std::move(r.model.params));
      out.seconds += r.seconds;
    }
    out.members.push_back(std::move(m));
  }
  out.status = any_trained ? TrainResult::Status::kCompleted : TrainResult::Status::kNothingToDo;
  out.message = (any_trained ? "trained " : "checkpoints already hold ") + std::to_string(K) +
                " ensemble members (member 1: " + out.message + ")";
  // The model's stored config is the ensemble's (base seed, K members); its info lists them.
  NemoConfig stored = config;
  stored.normalization = out.model.normalization;
  out.model.training_config_yaml = toYaml(stored);
  Json info = Json::parse(out.model.info_json);
  Json members = Json::array();
  for (const auto& m : out.members)
    members.push_back(
        {{"seed", m.seed},
         {"epochs_completed", m.epochs_completed},
         {"best_epoch", m.best_epoch},
         {"best_validation_nll",
          std::isfinite(m.best_validation_nll) ? Json(m.best_validation_nll) : Json()}});
  info["ensemble_members"] = members;
  out.model.info_json = info.dump();
  out.model.validate();
  return out;
}

}  // namespace

}  // namespace lhmp::nemo
