#include "lhmp/nemo/Trainer.hpp"

// The trainer's entry points and the epoch loop of one network: Adam on shuffled mini-batches,
// validation, the kept parameters, early stopping and the checkpoint after every epoch. Its parts:
// TrainData.cpp (rows and split), TrainStep.cpp (a step's gradient, data-parallel and distributed;
// the validation NLL), TrainCheckpoint.cpp, Ema.cpp, GridSmoothness.cpp and Ensemble.cpp.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <random>

#include "TrainDetail.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/Parallel.hpp"
#include "lhmp/nemo/NemoYaml.hpp"
#include "lhmp/nemo/Network.hpp"
#include "lhmp/nn/Adam.hpp"
#include "lhmp/nn/WorkerPool.hpp"

namespace lhmp::nemo {

TrainResult train(const NemoConfig& config, const std::vector<VelocitySample>& samples,
                  const TrainRunOptions& run) {
  const SampleSource source = [&samples](const io::SampleChunkFn& fn) {
    if (!samples.empty()) fn(samples.data(), samples.size());
  };
  return trainStreaming(config, source, run);
}

TrainResult trainStreaming(const NemoConfig& config, const SampleSource& source,
                           const TrainRunOptions& run) {
  config.validate();
  if (config.training.ensemble_members == 1) return detail::trainNetwork(config, source, run);
  return detail::trainEnsembleMembers(config, source, run);
}

namespace detail {
namespace {
using Clock = std::chrono::steady_clock;

// Rank 0's text on every rank: a broadcast through the sum (the other ranks add zeros).
std::string rankZeroText(const Communicator& c, const std::string& mine) {
  double length = c.rank == 0 ? static_cast<double>(mine.size()) : 0.0;
  c.sum_doubles(&length, 1);
  std::vector<double> bytes(static_cast<std::size_t>(length), 0.0);
  if (c.rank == 0)
    for (std::size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<unsigned char>(mine[i]);
  c.sum_doubles(bytes.data(), bytes.size());
  std::string text(bytes.size(), '\0');
  for (std::size_t i = 0; i < bytes.size(); ++i)
    text[i] = static_cast<char>(static_cast<int>(bytes[i]));
  return text;
}

// "key = value" lines of a config's YAML (a section's keys prefixed with "section."), for a
// comparison that names what differs.
std::vector<std::string> flatLines(const std::string& yaml) {
  std::vector<std::string> out;
  std::string section;
  std::size_t pos = 0;
  while (pos < yaml.size()) {
    std::size_t end = yaml.find('\n', pos);
    if (end == std::string::npos) end = yaml.size();
    std::string line = yaml.substr(pos, end - pos);
    pos = end + 1;
    if (line.empty() || line[0] == '#') continue;
    const bool nested = line[0] == ' ';
    const std::size_t first = line.find_first_not_of(' ');
    if (first == std::string::npos) continue;
    line = line.substr(first);
    if (!nested && !line.empty() && line.back() == ':') {
      section = line.substr(0, line.size() - 1);
      continue;
    }
    const std::size_t colon = line.find(':');
    std::string key = colon == std::string::npos ? line : line.substr(0, colon);
    std::string value = colon == std::string::npos ? "" : line.substr(colon + 1);
    if (!value.empty() && value[0] == ' ') value.erase(0, 1);
    out.push_back((nested && !section.empty() ? section + "." : "") + key + " = " + value);
  }
  return out;
}

// Every rank of a distributed run must train the same run (a rank with other epochs waited in a
// sum for ever, another architecture corrupted memory, another learning rate or shifted data
// trained silently). A rank whose `mine` differs from rank 0's throws, naming what differs; rank 0
// and the agreeing ranks go on to the next sum, where the thrower's MPI_Abort ends them all.
void requireSameRunAsRankZero(const Communicator& c, const std::string& what,
                              const std::vector<std::string>& mine) {
  std::string text;
  for (const auto& l : mine) text += l + "\n";
  const std::string zero = rankZeroText(c, text);
  if (c.rank == 0 || zero == text) return;
  std::vector<std::string> theirs;
  for (std::size_t pos = 0; pos < zero.size();) {
    const std::size_t end = zero.find('\n', pos);
    theirs.push_back(zero.substr(pos, end - pos));
    pos = end + 1;
  }
  std::string diff;
  int shown = 0;
  const std::size_t n = std::max(mine.size(), theirs.size());
  for (std::size_t i = 0; i < n && shown < 4; ++i) {
    const std::string a = i < mine.size() ? mine[i] : "(nothing)";
    const std::string b = i < theirs.size() ? theirs[i] : "(nothing)";
    if (a == b) continue;
    diff += std::string(shown ? "; " : "") + a + " (rank 0: " + b + ")";
    ++shown;
  }
  throw InvalidArgument("--distributed: rank " + std::to_string(c.rank) + "'s " + what +
                        " differ from rank 0's: " + diff +
                        "; every rank must run the same command on the same data");
}

}  // namespace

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
  SampleCount count = countSamples(source, opt);
  Normalization& nz = config.normalization;
  if (!run.keep_normalization && nz.time_mode == TimeMode::kLinear) {
    if (!(count.t_hi > count.t_lo))
      throw InvalidArgument("linear time mode: the training data spans no time (t_min = t_max = " +
                            std::to_string(count.t_lo) + ")");
    nz.t_min = count.t_lo;
    nz.t_max = count.t_hi;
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
  auto msg = [&](const std::string& m) {
    if (run.on_message && writer) run.on_message(m);
  };

  // The split and pass 2: this rank's rows, the data fingerprint and who holds what. The world's
  // size is the communicator's, so a run that came up as one-rank jobs shows it.
  TrainResult result;
  result.world_size = run.communicator ? run.communicator->size : 1;
  TrainData data = splitAndLoad(source, opt, nz, count, comm, R, rank, result);
  const std::size_t n = data.n, n_train = data.n_train, n_val = data.n_val;
  const CompactRows& train_rows = data.train_rows;
  const CompactRows& val_rows = data.val_rows;
  std::uint64_t data_fp = data.fingerprint;
  const std::size_t split_bytes = data.split_bytes;

  // State. Parameter averaging (training.ema_decay): the average, updated after every Adam step;
  // empty when off (the old code path).
  TrainState s;
  s.params.resize(P);
  s.adam_m.assign(P, 0.f);
  s.adam_v.assign(P, 0.f);
  const bool averaging = opt.ema_decay > 0.0;
  if (!run.initial_params.empty()) {
    // A continued run resumes only onto the same starting point and penalty.
    data_fp = fnv(data_fp, run.initial_params.data(), P * sizeof(float));
    data_fp = fnv(data_fp, &run.anchor_weight, sizeof(double));
  }
  Json train_json = trainingJson(opt);
  if (comm) train_json["ranks"] = comm->size;
  if (comm) {
    // Before any sum that depends on them: the settings (each rank's thread count is its own)
    // and the data every rank read.
    std::vector<std::string> mine;
    for (auto& l : flatLines(toYaml(config)))
      if (l.rfind("training.threads = ", 0) != 0) mine.push_back(std::move(l));
    mine.push_back("data: " + std::to_string(n) + " samples, fingerprint " +
                   std::to_string(data_fp));
    mine.push_back("resume = " + std::string(run.resume ? "true" : "false"));
    requireSameRunAsRankZero(*comm, "settings or data", mine);
  }
  if (run.initial_params.empty()) {
    auto rng = seededRng(opt.seed, 0, 0x1u);
    net.initialise(s.params.data(), rng);
  } else {
    s.params = AlignedFloats(run.initial_params.begin(), run.initial_params.end());
  }
  const float anchor_lambda = static_cast<float>(run.anchor_weight);
  const float* anchor = run.anchor_weight > 0.0 ? run.initial_params.data() : nullptr;
  s.best_params = s.params;
  if (averaging) s.average = s.params;
  // A continued run (initial_params) starts the average from its starting point: those parameters
  // are its first member (the average's step counter runs one ahead of Adam's), so an update's
  // average is the mean of the model being updated and its iterates, never of the iterates alone.
  const std::int64_t average_offset = run.initial_params.empty() ? 0 : 1;

  if (run.resume && !run.checkpoint_path.empty() && std::filesystem::exists(run.checkpoint_path)) {
    const std::size_t samples_per_step =
        static_cast<std::size_t>(opt.batch_size) * opt.data_parallel_workers;
    const auto steps_per_epoch =
        static_cast<std::int64_t>((n_train + samples_per_step - 1) / samples_per_step);
    restoreCheckpoint(run.checkpoint_path, config, train_json, data_fp, averaging, P,
                      steps_per_epoch, s);
    msg("resumed from " + run.checkpoint_path + " after epoch " + std::to_string(s.epoch_done));
  } else if (run.resume && !run.checkpoint_path.empty()) {
    msg("resume: no checkpoint at " + run.checkpoint_path + "; training from the first epoch");
  }
  if (comm)  // every rank resumed from the same point (one rank's checkpoint alone hung the run)
    requireSameRunAsRankZero(
        *comm, "starting point",
        {"epochs completed = " + std::to_string(s.epoch_done), "step = " + std::to_string(s.step)});

  const int B = opt.batch_size;
  nn::WorkerPool pool(threads);
  std::vector<ThreadState> ts(threads);
  for (auto& t : ts) t.grad.assign(P, 0.f);
  const bool dropout = config.network.dropout > 0.0;
  const float keep_scale = static_cast<float>(1.0 / (1.0 - config.network.dropout));
  std::vector<float> batch_masks;
  const float smooth_lambda = static_cast<float>(opt.grid_smoothness);
  const std::size_t grid_off = net.layout().grid;

  const auto run_start = Clock::now();
  double run_epoch_seconds = 0.0;
  int run_epochs = 0;
  // The epoch's shuffle of all training rows (global positions); this rank's rows are those
  // with position mod ranks = rank, stored at position / ranks.
  std::vector<std::uint32_t> perm(n_train);
  // The step's samples this rank computes: local row and column in the step (for the masks).
  StepRows step_rows;
  const int W = opt.data_parallel_workers;
  const std::size_t step_samples = static_cast<std::size_t>(B) * W;
  result.data_bytes_per_sample =
      static_cast<double>(train_rows.bytes() + val_rows.bytes() + perm.capacity() * 4 +
                          std::max(split_bytes, 2 * 4 * step_samples)) /
      static_cast<double>((n + R - 1 - rank) / R);
  bool stopped_early = false;
  for (int epoch = s.epoch_done + 1; epoch <= opt.epochs; ++epoch) {
    if (opt.patience > 0 && s.best_epoch > 0 && epoch - 1 - s.best_epoch >= opt.patience) {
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
      step_rows.rows.clear();
      step_rows.cols.clear();
      for (int c = 0; c < m; ++c) {
        const std::uint32_t g = perm[lo + c];
        if (g % R == rank) {
          step_rows.rows.push_back(static_cast<std::uint32_t>(g / R));
          step_rows.cols.push_back(static_cast<std::uint32_t>(c));
        }
      }
      int used = stepGradients(net, s.params.data(), train_rows, step_rows, m,
                               dropout ? batch_masks.data() : nullptr, W, threads, pool, ts);
      for (const auto& t : ts) epoch_loss += t.loss_sum;
      if (comm) used = sumOverRanks(*comm, P, used, pool, ts);
      // Sum the per-thread gradients in thread order, then Adam (as torch.optim.Adam).
      ++s.step;
      const double bc1 = 1.0 - std::pow(opt.beta1, static_cast<double>(s.step));
      const double bc2 = 1.0 - std::pow(opt.beta2, static_cast<double>(s.step));
      const double lr = stepLearningRate(opt, s.step, n_train, step_samples);
      nn::AdamStep adam;
      adam.step_size = static_cast<float>(lr / bc1);
      adam.bc2_sqrt = static_cast<float>(std::sqrt(bc2));
      adam.b1 = static_cast<float>(opt.beta1);
      adam.b2 = static_cast<float>(opt.beta2);
      adam.eps = static_cast<float>(opt.epsilon);
      adam.decay = static_cast<float>(lr * opt.weight_decay);
      if (smooth_lambda > 0)
        gridSmoothnessPenalty(s.params.data() + grid_off, config.network.grid_height,
                              config.network.grid_width, config.network.grid_features,
                              smooth_lambda, ts[0].grad.data() + grid_off);
      pool.run(P, [&](std::size_t b, std::size_t e, int) {
        using Arr = Eigen::Map<Eigen::ArrayXf>;
        const Eigen::Index len = static_cast<Eigen::Index>(e - b);
        Arr g(ts[0].grad.data() + b, len);
        for (int tid = 1; tid < used; ++tid) g += Arr(ts[tid].grad.data() + b, len);
        Arr p(s.params.data() + b, len), mm(s.adam_m.data() + b, len), vv(s.adam_v.data() + b, len);
        if (anchor) g += anchor_lambda * (p - Eigen::Map<const Eigen::ArrayXf>(anchor + b, len));
        nn::adamUpdate(p, mm, vv, g, adam);
        // Zero the gradient buffers for the next step while they are in cache.
        for (int tid = 0; tid < used; ++tid) Arr(ts[tid].grad.data() + b, len).setZero();
        if (averaging)
          emaUpdate(s.average.data() + b, s.params.data() + b, e - b, opt.ema_decay,
                    s.step + average_offset);
      });
    }
    if (comm) comm->sum_doubles(&epoch_loss, 1);
    const auto t1 = Clock::now();
    EpochRecord rec;
    rec.epoch = epoch;
    rec.train_nll = epoch_loss / static_cast<double>(perm.size());
    // With averaging, validation and the kept parameters are the average's; the training NLL
    // above stays the raw parameters'.
    const AlignedFloats& scored = averaging ? s.average : s.params;
    rec.validation_nll =
        validationNll(net, scored.data(), val_rows, n_val, threads, pool, ts, comm);
    const double crit = n_val == 0 ? rec.train_nll : rec.validation_nll;
    if (std::isfinite(crit) && crit < s.best_val) {
      s.best_val = crit;
      s.best_epoch = epoch;
      s.best_params = scored;
      rec.best = true;
    }
    const auto t2 = Clock::now();
    rec.seconds = std::chrono::duration<double>(t2 - t0).count();
    rec.samples_per_s =
        static_cast<double>(perm.size()) / std::chrono::duration<double>(t1 - t0).count();
    s.history.push_back(rec);
    s.epoch_done = epoch;
    run_epoch_seconds += rec.seconds;
    ++run_epochs;
    if (!run.checkpoint_path.empty() && writer)
      writeCheckpoint(run.checkpoint_path, config, train_json, data_fp, s, averaging);
    if (run.on_epoch) run.on_epoch(rec, run_epoch_seconds / run_epochs * (opt.epochs - epoch));
  }

  const int epoch_done = s.epoch_done, best_epoch = s.best_epoch;
  const double best_val = s.best_val;
  if (!stopped_early && opt.patience > 0 && best_epoch > 0 && epoch_done < opt.epochs &&
      epoch_done - best_epoch >= opt.patience)
    stopped_early = true;  // a resumed run that had already stopped
  result.stopped_early = stopped_early;
  result.status =
      run_epochs == 0 && (epoch_done >= opt.epochs || stopped_early) && !s.history.empty()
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
  result.history = s.history;
  result.model.network = config.network;
  result.model.normalization = config.normalization;
  result.model.params = std::vector<float>(s.best_params.begin(), s.best_params.end());
  result.model.training_config_yaml = toYaml(config);
  // The model's history without the wall-clock fields (seconds, samples/s; they are in the
  // training log): the same run writes the same bytes, so a forecaster's content hash of its map
  // still matches a map retrained with the same seed and threads.
  Json hist = Json::array();
  for (const auto& h : s.history) {
    Json e = toJson(h);
    e.erase("seconds");
    e.erase("samples_per_s");
    hist.push_back(std::move(e));
  }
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

}  // namespace detail
}  // namespace lhmp::nemo
