// lhmp update: continues training a NeMo model on new recordings only (online NeMo, docs/nemo.md
// "Online updates"): the replay buffer beside the model (MAP.replay) and an optional L2-SP penalty
// keep the past in bounded memory. Writes the updated model, its replay buffer (OUT.replay), a JSON
// log and the effective update config; `--resume` continues an interrupted update.

#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <utility>
#include <vector>

#include "Commands.hpp"
#include "CommonOptions.hpp"
#include "Progress.hpp"
#include "lhmp/io/DataReaders.hpp"
#include "lhmp/io/TextFile.hpp"
#include "lhmp/mod/AtomicFile.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/Format.hpp"
#include "lhmp/mod/Parallel.hpp"
#include "lhmp/nemo/ModelFile.hpp"
#include "lhmp/nemo/Update.hpp"
#include "lhmp/viz/LinePlot.hpp"

namespace lhmp::app {
namespace {

struct UpdateArgs {
  std::string map_path;
  std::string config_path;
  DataArgs data;
  std::vector<std::string> past_files;
  RunArgs run;
  std::string out;
  std::string log_path;
  std::string checkpoint_path;
  int epochs = -1;
  bool resume = false;
};

bool sameFile(const std::string& a, const std::string& b) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(a, ec) && fs::exists(b, ec)) return fs::equivalent(a, b, ec);
  return fs::weakly_canonical(fs::absolute(a), ec) == fs::weakly_canonical(fs::absolute(b), ec);
}

// The files the command writes beside --out (its replay buffer, config, default checkpoint and
// log) are named from --out, and the map's replay buffer from --map: none may be one of the
// inputs (CLI parsing compares only the named options).
void checkDerivedPaths(const UpdateArgs& a) {
  const std::string replay_in = nemo::replayPathFor(a.map_path);
  const std::vector<std::pair<std::string, std::string>> outputs{
      {"--out", a.out},
      {"--out's replay buffer", nemo::replayPathFor(a.out)},
      {"--out's update config", a.out + ".update.yaml"},
      {"--checkpoint", a.checkpoint_path.empty() ? a.out + ".ckpt" : a.checkpoint_path},
      {"--log", a.log_path.empty() ? a.out + ".log.json" : a.log_path}};
  std::vector<std::pair<std::string, std::string>> inputs{{"--map", a.map_path},
                                                          {"--map's replay buffer", replay_in}};
  if (!a.config_path.empty()) inputs.emplace_back("--config", a.config_path);
  for (const auto& f : a.data.files) inputs.emplace_back("--data", f);
  for (const auto& f : a.past_files) inputs.emplace_back("--past-data", f);
  for (std::size_t i = 0; i < outputs.size(); ++i)
    for (std::size_t j = i + 1; j < outputs.size(); ++j)
      if (sameFile(outputs[i].second, outputs[j].second))
        throw InvalidArgument(outputs[j].first + " = '" + outputs[j].second + "'; is also " +
                              outputs[i].first + ": two outputs cannot share one file");
  for (const auto& o : outputs)
    for (const auto& i : inputs)
      if (sameFile(o.second, i.second))
        throw InvalidArgument(o.first + " = '" + o.second + "'; is also " + i.first + " ('" +
                              i.second + "'): an output must not overwrite the command's input");
}

std::string utcNow() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

void run(CLI::App& cmd, const UpdateArgs& a) {
  const auto t0 = std::chrono::steady_clock::now();
  nemo::UpdateOptions opt;
  if (!a.config_path.empty()) opt = nemo::loadUpdateConfig(a.config_path);
  if (a.epochs >= 0) opt.epochs = a.epochs;
  if (cmd.count("--seed")) opt.seed = a.run.seed;
  if (cmd.count("--threads")) opt.threads = a.run.threads;
  opt.validate();
  if (a.out == a.map_path)
    throw InvalidArgument("--out = " + a.out + "; must differ from --map (the base is kept)");
  checkDerivedPaths(a);
  const nemo::NemoModel base = nemo::loadModel(a.map_path);
  const std::string replay_in = nemo::replayPathFor(a.map_path);
  nemo::ReplayBuffer replay;
  if (std::filesystem::exists(replay_in)) {
    if (!a.past_files.empty())
      throw InvalidArgument("--past-data: " + replay_in +
                            " already holds the past of this model (leave --past-data out)");
    replay = nemo::loadReplay(replay_in);
    info() << "update: replay buffer " << replay_in << ": " << replay.size() << " samples of "
           << replay.batches << " batch(es)\n";
  } else if (!a.past_files.empty()) {
    DataArgs past = a.data;
    past.files = a.past_files;
    const Dataset pd = past.load();
    replay.capacity = opt.replay_size;
    replay.add(pd.samples, opt.seed);
    info() << "update: no replay buffer beside the map; sampled " << replay.size() << " of "
           << pd.samples.size() << " samples of --past-data into one\n";
  } else {
    info() << "update: note: no replay buffer (" << replay_in
           << ") and no --past-data: only the new data, the penalty and the learning rate keep "
              "the past\n";
  }
  const Dataset data = a.data.load();
  if (opt.spatial == nemo::SpatialPolicy::kRefuse) {
    // Refused before anything is written, naming the files the samples came from.
    const std::size_t outside = nemo::countOutsideBounds(base.normalization, data.samples);
    if (outside > 0) {
      std::string where;
      const io::DataOptions o = a.data.options();
      for (const auto& file : a.data.files) {
        std::size_t n = 0;
        io::forEachSample({file}, o, [&](const VelocitySample* s, std::size_t k) {
          for (std::size_t i = 0; i < k; ++i)
            if (!nemo::insideBounds(base.normalization, s[i].x_m, s[i].y_m)) ++n;
        });
        if (n > 0) where += (where.empty() ? "" : ", ") + file + ": " + std::to_string(n);
      }
      throw InvalidArgument(
          nemo::outsideBoundsMessage(base.normalization, outside, data.samples.size(), where));
    }
  }
  info() << "update: " << data.samples.size() << " new samples from " << a.data.files.size()
         << " file(s), " << (opt.replay_size > 0 ? replay.size() : 0) << " replayed; " << opt.epochs
         << " epochs, learning rate " << opt.learning_rate << ", penalty " << opt.penalty_weight
         << (opt.ema_decay > 0 ? ", averaging " + formatNumber(opt.ema_decay) : std::string())
         << ", " << resolveThreads(opt.threads) << " thread(s), seed " << opt.seed << "\n";
  const std::string ckpt = a.checkpoint_path.empty() ? a.out + ".ckpt" : a.checkpoint_path;
  const std::string log = a.log_path.empty() ? a.out + ".log.json" : a.log_path;
  // The checkpoints of this run: removed if its result is refused (nemo::UpdateRefused), so that a
  // refused update leaves nothing behind; with --resume, those it continued stay. (An interrupted
  // or failed update keeps them for --resume.)
  std::vector<std::string> own_checkpoints;
  for (int k = 0; k < base.memberCount(); ++k) {
    const std::string p = nemo::ensembleCheckpointPath(ckpt, k);
    if (!a.resume || !std::filesystem::exists(p)) own_checkpoints.push_back(p);
  }

  nemo::UpdateRunOptions ro;
  ro.checkpoint_path = ckpt;
  ro.resume = a.resume;
  ro.data_files = a.data.files;
  ro.base_map = a.map_path;
  ro.updated_at = utcNow();
  // A seed ensemble's members each count their own epochs from 1: one reporter per member.
  std::optional<ProgressReporter> epochs(std::in_place, "update: epochs", "epochs");
  ro.on_message = [](const std::string& m) { info() << "update: " << m << "\n"; };
  ro.on_member = [&epochs](int member, int, std::uint64_t) {
    if (member == 0) return;
    epochs->finish();
    epochs.emplace("update: epochs", "epochs");
  };
  ro.on_epoch = [&](const nemo::EpochRecord& e, double) {
    char line[160];
    std::snprintf(line, sizeof line, "epoch %3d/%d  train NLL %.4f  val NLL %.4f%s  %.2f s",
                  e.epoch, opt.epochs, e.train_nll, e.validation_nll, e.best ? " *" : "  ",
                  e.seconds);
    epochs->step(static_cast<std::size_t>(e.epoch),
                 static_cast<std::size_t>(std::max(opt.epochs, e.epoch)), line);
  };
  std::optional<nemo::UpdateResult> result;
  try {
    result.emplace(nemo::update(base, replay, data.samples, opt, ro));
  } catch (const nemo::UpdateRefused&) {
    epochs->finish();
    for (const auto& p : own_checkpoints) {
      std::error_code ec;
      std::filesystem::remove(p, ec);
    }
    throw;
  }
  const nemo::UpdateResult& r = *result;
  epochs->finish();
  // The config, the replay buffer, the model and the log, all or none.
  OutputBatch outputs;
  io::writeFileAtomically(a.out + ".update.yaml", nemo::toYaml(opt));
  // The replay first: a model file without its buffer would make the next update forget.
  nemo::saveReplay(nemo::replayPathFor(a.out), r.replay);
  nemo::saveModel(a.out, r.model);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  nlohmann::json log_json = nlohmann::json::parse(r.history_entry_json);
  log_json["out"] = a.out;
  log_json["replay_out"] = nemo::replayPathFor(a.out);
  log_json["checkpoint"] = ckpt;
  log_json["config"] = a.config_path;
  log_json["status"] = r.training.message;
  log_json["seconds_total"] = seconds;
  writeJson(log, log_json);
  outputs.commit();
  std::cout << "update: " << r.training.message << " on " << r.new_samples << " new + "
            << r.replay_samples << " replayed samples; best epoch " << r.training.best_epoch
            << " (validation NLL " << r.training.best_validation_nll << "); " << seconds
            << " s; model written to " << a.out << ", replay buffer (" << r.replay.size()
            << " samples) to " << nemo::replayPathFor(a.out) << "\n";
}

// NLL per hour of the online protocol (experiments/online_atc.py's summary.json).
void plotSummary(const std::string& summary_path, const std::string& png_path) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(io::readWholeFile(summary_path));
  } catch (const nlohmann::json::exception& e) {  // not JSON, or a number like 1e999
    throw ParseError(summary_path + ": not a JSON summary (" + e.what() + ")");
  }
  if (!j.is_object() || !j.contains("hours") || !j["hours"].is_array())
    throw ParseError(summary_path +
                     ": no 'hours' list (an experiments/online_atc.py summary.json?)");
  for (std::size_t i = 0; i < j["hours"].size(); ++i) {
    const auto& h = j["hours"][i];
    if (!h.is_object() || !h.contains("hour") || !h["hour"].is_number() ||
        !std::isfinite(h["hour"].get<double>()))
      throw ParseError(summary_path + ": hours[" + std::to_string(i) +
                       "]: needs a number 'hour' (the local hour)");
  }
  const std::vector<std::pair<const char*, const char*>> keys = {
      {"nll_current", "online NeMo, current hour"},
      {"nll_earlier_mean", "online NeMo, earlier hours (mean)"},
      {"online_cliff_nll", "Online CLiFF-map"},
      {"retrain_nll", "NeMo retrained on 9..h"}};
  std::vector<viz::PlotSeries> series;
  for (const auto& [key, label] : keys) {
    viz::PlotSeries s;
    s.label = label;
    for (const auto& h : j["hours"])
      if (h.contains(key) && h[key].is_number())
        s.points.emplace_back(h.at("hour").get<double>(), h[key].get<double>());
    if (!s.points.empty()) series.push_back(s);
  }
  viz::LinePlotOptions o;
  o.title = "ATC 2012-10-24: NLL per hour (test files)";
  o.x_label = "local hour";
  o.y_label = "NLL";
  o.include_origin = false;
  viz::saveLinePlot(series, o, png_path);
  std::cout << "wrote " << png_path << "\n";
}

}  // namespace

void addUpdateCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "update",
      "Update a trained NeMo map with new recordings only (online NeMo).\nExample: lhmp update "
      "--map nemo_9.nemo --past-data $LHMP_DATA_DIR/atc/trajectories_20121024_1hz/"
      "atc-1024-9_train.csv.gz --data $LHMP_DATA_DIR/atc/trajectories_20121024_1hz/"
      "atc-1024-10_train.csv.gz --config configs/atc/online_nemo.yaml --out nemo_10.nemo");
  auto a = std::make_shared<UpdateArgs>();
  cmd->add_option("--map", a->map_path, "NeMo model to update (its replay buffer: MAP.replay)")
      ->required();
  cmd->add_option("--config", a->config_path,
                  "Update config (configs/atc/online_nemo.yaml; default: the built-in defaults)");
  a->data.add(*cmd);
  cmd->add_option("--past-data", a->past_files,
                  "Recordings the map was trained on, sampled into a replay buffer when MAP.replay "
                  "does not exist (a model from lhmp train); read with the --data options");
  a->run.add(*cmd);
  outputFile(cmd->add_option("--out", a->out, "Updated model to write (and OUT.replay)"))
      ->required();
  addChecked(*cmd, "--epochs", a->epochs, "Override update.epochs", Rule::atLeast(1));
  cmd->add_flag("--resume", a->resume, "Continue from the checkpoint (OUT.ckpt) if it exists");
  outputFile(
      cmd->add_option("--checkpoint", a->checkpoint_path, "Checkpoint file (default OUT.ckpt)"));
  outputFile(cmd->add_option("--log", a->log_path, "JSON update log (default OUT.log.json)"));
  cmd->callback([cmd, a] { run(*cmd, *a); });

  auto summary = std::make_shared<std::pair<std::string, std::string>>();
  auto* pc = app.add_subcommand(
      "update-plot", "Plot NLL per hour of the online protocol (experiments/online_atc.py)");
  pc->footer("Example:\n  lhmp update-plot --summary out/online/summary.json --png online.png");
  pc->add_option("--summary", summary->first, "summary.json of experiments/online_atc.py")
      ->required();
  outputFile(pc->add_option("--png", summary->second, "Output PNG"))->required();
  pc->callback([summary] { plotSummary(summary->first, summary->second); });
}

}  // namespace lhmp::app
