// lhmp train: trains a NeMo map (docs/nemo.md) from a YAML config on recordings; writes the model
// (best validation epoch), a checkpoint after every epoch, a JSON training log and the effective
// config. `--resume` continues an interrupted run from its checkpoint with the same result.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>

#include "Commands.hpp"
#include "CommonOptions.hpp"
#include "Distributed.hpp"
#include "Progress.hpp"
#include "lhmp/io/TextFile.hpp"
#include "lhmp/mod/AtomicFile.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/Format.hpp"
#include "lhmp/mod/Parallel.hpp"
#include "lhmp/nemo/AutoConfig.hpp"
#include "lhmp/nemo/Coverage.hpp"
#include "lhmp/nemo/NemoYaml.hpp"
#include "lhmp/nemo/Trainer.hpp"

namespace lhmp::app {
namespace {

struct TrainArgs {
  std::string config_path;
  DataArgs data;
  RunArgs run;
  std::string out;
  std::string log_path;
  std::string checkpoint_path;
  int epochs = -1;
  bool resume = false;
  bool distributed = false;
  int data_parallel = 0;  // 0: the config's training.data_parallel_workers
  int ensemble = 0;       // 0: the config's training.ensemble_members
};

std::string formatDuration(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  char buf[32];
  const long t = static_cast<long>(std::lround(s));
  std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
  return buf;
}

// One epoch of the JSON log (a missing validation NLL is null).
nlohmann::json epochJson(const nemo::EpochRecord& e) {
  return {{"epoch", e.epoch},
          {"train_nll", e.train_nll},
          {"validation_nll",
           std::isfinite(e.validation_nll) ? nlohmann::json(e.validation_nll) : nlohmann::json()},
          {"seconds", e.seconds},
          {"samples_per_s", e.samples_per_s},
          {"best", e.best}};
}

void runTrain(CLI::App& cmd, const TrainArgs& a) {
  const nemo::Communicator* comm = a.distributed ? &mpiWorld() : nullptr;
  const bool writer = !comm || comm->rank == 0;
  // A process not started by mpirun (or started as a job of its own) is a world of one rank: it
  // trains alone. Said on stderr even under --quiet, and the log's world_size is 1.
  if (comm && comm->size == 1)
    std::cerr << "train: note: --distributed, but MPI gives this process a world of 1 rank (not "
                 "started by mpirun -np N?): it trains as one process (world_size 1 in the log)\n";
  // With a config the samples are streamed from the files (twice: the trainer counts, then keeps
  // its compact rows; docs/scaling.md), never held as a whole; without one, the settings are
  // derived from the loaded data.
  const bool streaming = !a.config_path.empty();
  Dataset data;
  if (!streaming) data = a.data.loadSamples();
  const io::DataOptions data_options = a.data.options();
  const nemo::SampleSource source = [&](const io::SampleChunkFn& fn) {
    if (streaming)
      io::forEachSample(a.data.files, data_options, fn);
    else if (!data.samples.empty())
      fn(data.samples.data(), data.samples.size());
  };
  nemo::NemoConfig config;
  if (a.config_path.empty()) {
    // No config: every setting derived from the data (docs/nemo.md, "Training without a config").
    const nemo::AutoConfig ac = nemo::autoConfig(data.samples);
    config = ac.config;
    info() << "train: no --config; derived from the data:\n";
    for (const auto& line : ac.choices) info() << "train:   " << line << "\n";
  } else {
    config = nemo::loadNemoConfig(a.config_path);
  }
  if (a.epochs >= 0) config.training.epochs = a.epochs;
  if (cmd.count("--seed")) config.training.seed = a.run.seed;
  if (cmd.count("--threads")) config.training.threads = a.run.threads;
  if (a.data_parallel > 0) config.training.data_parallel_workers = a.data_parallel;
  if (a.ensemble > 0) config.training.ensemble_members = a.ensemble;
  config.validate();
  if (writer)
    info()
        << "train: "
        << (streaming ? "streaming the samples" : std::to_string(data.samples.size()) + " samples")
        << " from " << a.data.files.size() << " file(s); " << config.training.epochs
        << " epochs, batch " << config.training.batch_size
        << (config.training.data_parallel_workers > 1
                ? " x " + std::to_string(config.training.data_parallel_workers) + " workers"
                : std::string())
        << ", " << resolveThreads(config.training.threads) << " thread(s)"
        << (comm ? " x " + std::to_string(comm->size) + " ranks" : std::string()) << ", seed "
        << config.training.seed
        << (config.training.ensemble_members > 1
                ? "; an ensemble of " + std::to_string(config.training.ensemble_members) +
                      " members (seeds " + std::to_string(config.training.seed) + " to " +
                      std::to_string(config.training.seed + config.training.ensemble_members - 1) +
                      ")"
                : std::string())
        << "\n";
  const std::string ckpt = a.checkpoint_path.empty() ? a.out + ".ckpt" : a.checkpoint_path;
  const std::string log = a.log_path.empty() ? a.out + ".log.json" : a.log_path;

  nlohmann::json log_json{
      {"config", a.config_path.empty() ? "(derived from the data)" : a.config_path},
      {"data", a.data.files},
      {"out", a.out},
      {"checkpoint", ckpt},
      {"epochs_planned", config.training.epochs},
      {"world_size", comm ? comm->size : 1},
      {"epochs", nlohmann::json::array()}};
  nemo::TrainRunOptions ro;
  ro.checkpoint_path = ckpt;
  ro.resume = a.resume;
  ro.communicator = comm;
  // One line per epoch on a terminal; in a log, the epochs at about every 10 % and the last one
  // (every epoch is in the JSON log).
  // An ensemble's members each count their own epochs from 1: one reporter per member.
  std::optional<ProgressReporter> epochs(std::in_place, "train: epochs", "epochs");
  const int K = config.training.ensemble_members;
  int member = 0;  // 0-based: which ensemble member the epochs belong to
  ro.on_message = [writer](const std::string& m) {
    if (writer) info() << "train: " << m << "\n";
  };
  ro.on_member = [writer, &member, &epochs](int k, int, std::uint64_t) {
    member = k;
    if (!writer || k == 0) return;
    epochs->finish();
    epochs.emplace("train: epochs", "epochs");
  };
  ro.on_epoch = [&](const nemo::EpochRecord& e, double eta_s) {
    if (!writer) return;
    // An ensemble's ETA adds the members still to come (about as long as this one).
    if (K > 1) eta_s += (K - 1 - member) * e.seconds * config.training.epochs;
    char line[256];
    std::snprintf(line, sizeof line,
                  "epoch %4d/%d  train NLL %.4f  val NLL %.4f%s  %.2f s  %.0f samples/s  ETA %s",
                  e.epoch, config.training.epochs, e.train_nll, e.validation_nll,
                  e.best ? " *" : "  ", e.seconds, e.samples_per_s, formatDuration(eta_s).c_str());
    epochs->step(static_cast<std::size_t>(e.epoch),
                 static_cast<std::size_t>(std::max(config.training.epochs, e.epoch)), line);
    nlohmann::json j = epochJson(e);
    j["member"] = member + 1;
    log_json["epochs"].push_back(std::move(j));
    writeJson(log, log_json);
  };
  nemo::TrainResult r = nemo::trainStreaming(config, source, ro);
  if (writer) epochs->finish();
  if (!writer) return;
  // A run that never reached a finite NLL keeps its random initialisation: refuse to write it.
  if (config.training.epochs > 0) {
    std::vector<double> best;  // per member (one without an ensemble)
    for (const auto& m : r.members) best.push_back(m.best_validation_nll);
    if (best.empty()) best.push_back(r.best_validation_nll);
    for (std::size_t k = 0; k < best.size(); ++k)
      if (!std::isfinite(best[k]))
        throw InvalidArgument(
            "training diverged: " +
            (best.size() > 1 ? "ensemble member " + std::to_string(k + 1) + " " : std::string()) +
            "reached no finite NLL in " + std::to_string(r.epochs_completed) +
            " epoch(s); nothing written to " + a.out + ". Check training.learning_rate (" +
            formatNumber(config.training.learning_rate) + "), training.weight_decay (" +
            formatNumber(config.training.weight_decay) + "), training.grid_smoothness (" +
            formatNumber(config.training.grid_smoothness) + "), network.siren_omega_first (" +
            formatNumber(config.network.siren_omega_first) + ") and normalization.bounds");
  }
  // Where the map has seen people: every sample given to training, per feature-grid cell and
  // hour (intensity(), predictor.min_coverage; docs/nemo.md "Coverage").
  if (streaming) {
    nemo::Coverage c = nemo::countCoverage(r.model.network, r.model.normalization, {});
    source([&](const VelocitySample* s, std::size_t k) {
      for (std::size_t i = 0; i < k; ++i)
        if (const auto idx = c.index(r.model.normalization, s[i].x_m, s[i].y_m, s[i].t_s))
          c.counts[*idx] += 1.0f;
    });
    c.reference_count = c.referenceCount();
    r.model.coverage = std::move(c);
  } else {
    r.model.coverage = nemo::countCoverage(r.model.network, r.model.normalization, data.samples);
  }
  // The model, its config and the final log, all or none.
  OutputBatch outputs;
  nemo::saveModel(a.out, r.model);
  // The effective config beside the model, only once the model is written (never beside an
  // older model it does not describe).
  io::writeFileAtomically(a.out + ".config.yaml", nemo::toYaml(config));
  log_json["status"] = r.message;
  log_json["epochs_completed"] = r.epochs_completed;
  log_json["best_epoch"] = r.best_epoch;
  log_json["best_validation_nll"] = std::isfinite(r.best_validation_nll)
                                        ? nlohmann::json(r.best_validation_nll)
                                        : nlohmann::json();
  log_json["train_samples"] = r.train_samples;
  log_json["validation_samples"] = r.validation_samples;
  // With no validation sample the best epoch is chosen on the training NLL, and
  // best_validation_nll holds that (docs/nemo.md): say so, in the log and on stderr.
  log_json["selected_on"] =
      r.validation_samples > 0 ? "validation NLL" : "training NLL (no validation samples)";
  if (r.validation_samples == 0 && config.training.validation_fraction > 0.0)
    info() << "train: note: no validation sample (training.validation_fraction = "
           << config.training.validation_fraction << " of " << r.train_persons
           << " person(s) held out none): the best epoch is chosen on the training NLL, and the "
              "log's best_validation_nll is that NLL\n";
  log_json["train_persons"] = r.train_persons;
  log_json["validation_persons"] = r.validation_persons;
  log_json["seconds_this_run"] = r.seconds;
  // The world the run had (1 without --distributed) and each rank's share of the training rows.
  log_json["world_size"] = r.world_size;
  log_json["rank_train_samples"] = r.rank_train_samples;
  // The full history (restored epochs included) replaces the per-run list.
  nlohmann::json hist = nlohmann::json::array();
  for (const auto& e : r.history) hist.push_back(epochJson(e));
  log_json["epochs"] = hist;
  if (!r.members.empty()) {
    // A seed ensemble: the fields above are member 1's (seconds_this_run: all members'); every
    // member's run, its history included, is here.
    nlohmann::json members = nlohmann::json::array();
    for (const auto& m : r.members) {
      nlohmann::json h = nlohmann::json::array();
      for (const auto& e : m.history) h.push_back(epochJson(e));
      members.push_back({{"seed", m.seed},
                         {"checkpoint", m.checkpoint_path},
                         {"status", m.message},
                         {"epochs_completed", m.epochs_completed},
                         {"best_epoch", m.best_epoch},
                         {"best_validation_nll", std::isfinite(m.best_validation_nll)
                                                     ? nlohmann::json(m.best_validation_nll)
                                                     : nlohmann::json()},
                         {"seconds_this_run", m.seconds},
                         {"epochs", h}});
    }
    log_json["ensemble_members"] = members;
  }
  writeJson(log, log_json);
  outputs.commit();
  if (r.members.empty()) {
    std::cout << "train: " << r.message << "; best epoch " << r.best_epoch << " (validation NLL "
              << r.best_validation_nll << "); model written to " << a.out << "\n";
  } else {
    std::cout << "train: " << r.message << ";";
    for (std::size_t k = 0; k < r.members.size(); ++k)
      std::cout << (k ? "," : "") << " member " << k + 1 << " best epoch "
                << r.members[k].best_epoch << " (validation NLL "
                << r.members[k].best_validation_nll << ")";
    std::cout << "; model written to " << a.out << "\n";
  }
}

// The number of processes mpirun started this one among (OpenMPI's or a PMI's environment), 1
// when not started by mpirun.
int mpirunWorldSize() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE"})
    if (const char* v = std::getenv(name)) {
      const int n = std::atoi(v);
      if (n > 1) return n;
    }
  return 1;
}

void run(CLI::App& cmd, const TrainArgs& a) {
  if (!a.distributed) {
    // Without --distributed every process would train the whole run alone, all writing --out.
    if (const int n = mpirunWorldSize(); n > 1)
      throw InvalidArgument("train: started by mpirun as one of " + std::to_string(n) +
                            " processes without --distributed: each would train the whole run "
                            "alone and write the same --out; add --distributed (one training "
                            "over all ranks), or run lhmp train without mpirun");
    return runTrain(cmd, a);
  }
  try {
    runTrain(cmd, a);
  } catch (const std::exception& e) {
    // One rank's error ends them all (the others would wait in the next sum).
    std::cerr << "lhmp: error: " << e.what() << "\n";
    mpiAbort(1);
  }
}

}  // namespace

void addTrainCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "train",
      "Train a NeMo neural map of dynamics.\nExample: lhmp train --config configs/atc/nemo.yaml "
      "--data $LHMP_DATA_DIR/atc/trajectories_20121024_1hz/*_train.csv.gz --out nemo_atc.nemo\n"
      "Without --config the settings are derived from the data: lhmp train --data rec.csv.gz "
      "--out rec.nemo");
  auto a = std::make_shared<TrainArgs>();
  cmd->add_option("--config", a->config_path,
                  "NeMo YAML config (configs/atc/nemo.yaml); without it every setting is derived "
                  "from the data and printed");
  a->data.add(*cmd);
  a->run.add(*cmd);
  sidecarOutputs(
      outputFile(
          cmd->add_option("--out", a->out, "Model file to write (the best-validation parameters)"))
          ->required(),
      {suffixed("default checkpoint", ".ckpt", "--checkpoint"),
       suffixed("default log", ".log.json", "--log"), suffixed("config", ".config.yaml")});
  addChecked(*cmd, "--epochs", a->epochs, "Override training.epochs", Rule::atLeast(1));
  cmd->add_flag("--resume", a->resume, "Continue from the checkpoint (OUT.ckpt) if it exists");
  outputFile(
      cmd->add_option("--checkpoint", a->checkpoint_path, "Checkpoint file (default OUT.ckpt)"));
  outputFile(cmd->add_option("--log", a->log_path, "JSON training log (default OUT.log.json)"));
  addChecked(*cmd, "--data-parallel", a->data_parallel,
             "Override training.data_parallel_workers: N micro-batches of batch_size per step, "
             "gradients averaged (docs/scaling.md)",
             Rule::closed(1, 4096));
  addChecked(*cmd, "--ensemble", a->ensemble,
             "Override training.ensemble_members: train a seed ensemble of K networks (seeds "
             "seed .. seed + K - 1), one model file answering with the mixture of their "
             "mixtures (docs/nemo.md, \"Ensembles\")",
             Rule::closed(1, 64));
  cmd->add_flag("--distributed", a->distributed,
                "MPI data-parallel training under mpirun (docs/scaling.md): each rank keeps its "
                "share of the rows, gradients are summed every step, rank 0 writes the outputs");
  cmd->callback([cmd, a] { run(*cmd, *a); });
}

}  // namespace lhmp::app
