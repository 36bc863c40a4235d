#include "lhmp/nemo/Update.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "lhmp/io/ConfigBinding.hpp"
#include "lhmp/io/YamlUtil.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/Format.hpp"
#include "lhmp/mod/Mixture.hpp"
#include "lhmp/mod/Parallel.hpp"

namespace lhmp::nemo {
namespace {

using Json = nlohmann::json;

const io::Choices<LinearTimePolicy> kLinearTimePolicies = {
    {"refuse", LinearTimePolicy::kRefuse},
    {"clamp", LinearTimePolicy::kClamp},
    {"extrapolate", LinearTimePolicy::kExtrapolate}};

const io::Choices<SpatialPolicy> kSpatialPolicies = {{"refuse", SpatialPolicy::kRefuse},
                                                     {"drop", SpatialPolicy::kDrop},
                                                     {"clamp", SpatialPolicy::kClamp},
                                                     {"extrapolate", SpatialPolicy::kExtrapolate}};

}  // namespace

LinearTimePolicy parseLinearTimePolicy(const std::string& name) {
  return io::parseChoice(kLinearTimePolicies, name, "update.linear_time");
}
std::string toString(LinearTimePolicy p) { return io::choiceName(kLinearTimePolicies, p); }

SpatialPolicy parseSpatialPolicy(const std::string& name) {
  return io::parseChoice(kSpatialPolicies, name, "update.spatial");
}
std::string toString(SpatialPolicy p) { return io::choiceName(kSpatialPolicies, p); }

bool insideBounds(const Normalization& nz, double x_m, double y_m) {
  return x_m >= nz.x_min && x_m <= nz.x_max && y_m >= nz.y_min && y_m <= nz.y_max;
}

std::size_t countOutsideBounds(const Normalization& nz,
                               const std::vector<VelocitySample>& samples) {
  std::size_t n = 0;
  for (const auto& s : samples)
    if (!insideBounds(nz, s.x_m, s.y_m)) ++n;
  return n;
}

std::string outsideBoundsMessage(const Normalization& nz, std::size_t outside, std::size_t total,
                                 const std::string& where) {
  return "update: " + std::to_string(outside) + " of " + std::to_string(total) +
         " new samples lie outside the model's spatial normalisation bounds x [" +
         formatNumber(nz.x_min) + ", " + formatNumber(nz.x_max) + "], y [" +
         formatNumber(nz.y_min) + ", " + formatNumber(nz.y_max) + "] m" +
         (where.empty() ? std::string() : " (" + where + ")") +
         "; update.spatial = refuse; set it to drop (leave them out), clamp (move them to the "
         "nearest point of the bounds) or extrapolate (train them where they lie, as lhmp train "
         "does), or select the data with --bounds; docs/nemo.md \"Online updates\"";
}

const io::Fields<UpdateOptions>& UpdateOptions::fields() {
  using O = UpdateOptions;
  static const auto f =
      io::Fields<O>("update")
          .field("epochs", &O::epochs, "passes over the new data and the replay",
                 Rule::closed(1, 1e6))
          .field("batch_size", &O::batch_size, "samples per Adam step", Rule::closed(1, 1 << 20))
          .field("learning_rate", &O::learning_rate, "Adam step size (a fresh Adam per update)",
                 Rule::openClosed(0, 1))
          .field("replay_size", &O::replay_size,
                 "samples of the earlier data kept beside the model (0: no replay)",
                 Rule::closed(0, 100000000))
          .field("penalty_weight", &O::penalty_weight,
                 "L2-SP λ: λ/2 ‖θ − θ_before‖² added to each mini-batch loss (0: off)",
                 Rule::nonNegative())
          .field("ema_decay", &O::ema_decay,
                 "parameter averaging from the model being updated: validation, best epoch and "
                 "the kept model use a moving average of the parameters with this decay per step "
                 "(0: off)",
                 Rule::closedOpen(0, 1))
          .writtenIf([](const O& o) { return o.ema_decay > 0; })
          .field("weight_decay", &O::weight_decay,
                 "decoupled weight decay during the update (AdamW, as training.weight_decay; 0: "
                 "off)",
                 Rule::nonNegative())
          .writtenIf([](const O& o) { return o.weight_decay > 0; })
          .choice("lr_schedule", &O::lr_schedule,
                  "constant: a fixed rate; cosine: half a cosine from learning_rate down to "
                  "lr_min_fraction × learning_rate over the update's planned epochs",
                  lrScheduleChoices())
          .writtenIf([](const O& o) { return o.lr_schedule != LrSchedule::kConstant; })
          .field("lr_min_fraction", &O::lr_min_fraction,
                 "cosine: the final rate as a fraction of learning_rate", Rule::closed(0, 1))
          .writtenIf([](const O& o) { return o.lr_schedule != LrSchedule::kConstant; })
          .field("validation_fraction", &O::validation_fraction,
                 "persons held out to pick the best epoch", Rule::closedOpen(0, 1))
          .field("seed", &O::seed, "split, shuffling and replay sampling seed")
          .field("threads", &O::threads, "0 = all cores; deterministic per seed and thread count",
                 Rule::closed(0, 256))
          .choice("linear_time", &O::linear_time,
                  "linear-time models: new samples outside [t_min, t_max] are refused, clamped or "
                  "extrapolated",
                  kLinearTimePolicies)
          .choice("spatial", &O::spatial,
                  "new samples outside the model's spatial normalisation bounds are refused, "
                  "dropped, clamped to the bounds or extrapolated (trained where they lie)",
                  kSpatialPolicies);
  return f;
}

void UpdateOptions::validate() const { fields().check(*this); }

namespace {

// The whole update config file: one `update:` section.
struct UpdateConfigFile {
  UpdateOptions update;
  static const io::Fields<UpdateConfigFile>& fields() {
    static const auto f = io::Fields<UpdateConfigFile>("").section(&UpdateConfigFile::update,
                                                                   UpdateOptions::fields());
    return f;
  }
};

}  // namespace

UpdateOptions parseUpdateConfig(const std::string& yaml_text, const std::string& source) {
  const YAML::Node root = io::loadYamlString(yaml_text, source);
  UpdateConfigFile c;
  io::ConfigMarks marks;
  UpdateConfigFile::fields().read(root, source, c, &marks);
  io::checkWithMarks([&] { c.update.validate(); }, source, marks);
  return c.update;
}

UpdateOptions loadUpdateConfig(const std::string& path) {
  // A folder opens and reads as nothing: a config of the defaults (`lhmp train --config /tmp`).
  return parseUpdateConfig(io::readYamlFile(path), path);
}

std::string toYaml(const UpdateOptions& options) {
  UpdateConfigFile c;
  c.update = options;
  return UpdateConfigFile::fields().toYaml(c);
}

// ---- The update ----

namespace {

// One network's update (below).
UpdateResult updateOne(const NemoModel& model, const ReplayBuffer& replay,
                       const std::vector<VelocitySample>& fresh, std::size_t outside_bounds,
                       const UpdateOptions& options, const UpdateRunOptions& run);

// A seed ensemble (Trainer.hpp): every member updated as a model of its own on the same new
// samples and replay buffer, member k (0-based) with update.seed + k and the checkpoint
// ensembleCheckpointPath(run.checkpoint_path, k). The replay buffer after the update and the
// history entry are member 1's (the buffer depends on update.seed only); the entry lists every
// member's best epoch.
UpdateResult updateEnsemble(const NemoModel& model, const ReplayBuffer& replay,
                            const std::vector<VelocitySample>& new_samples,
                            std::size_t outside_bounds, const UpdateOptions& options,
                            const UpdateRunOptions& run) {
  const int K = model.memberCount();
  UpdateResult out;
  Json members = Json::array();
  for (int k = 0; k < K; ++k) {
    NemoModel member = model;
    member.params = model.memberParams(k);
    member.ensemble_params.clear();
    UpdateOptions o = options;
    o.seed = options.seed + static_cast<std::uint64_t>(k);
    UpdateRunOptions ro = run;
    ro.checkpoint_path = ensembleCheckpointPath(run.checkpoint_path, k);
    if (run.on_member) run.on_member(k, K, o.seed);
    if (run.on_message)
      run.on_message("ensemble member " + std::to_string(k + 1) + "/" + std::to_string(K) +
                     " (seed " + std::to_string(o.seed) + ")");
    UpdateResult r = updateOne(member, replay, new_samples, outside_bounds, o, ro);
    const TrainResult& tr = r.training;
    members.push_back(
        {{"seed", o.seed},
         {"best_epoch", tr.best_epoch},
         {"best_validation_nll",
          std::isfinite(tr.best_validation_nll) ? Json(tr.best_validation_nll) : Json()},
         {"seconds", tr.seconds}});
    if (k == 0) {
      out = std::move(r);
    } else {
      out.model.ensemble_params.push_back(std::move(r.model.params));
      out.training.seconds += tr.seconds;
    }
  }
  // Member 1's entry, with every member: in the returned entry and in the model's history.
  Json entry = Json::parse(out.history_entry_json);
  entry["ensemble_members"] = members;
  out.history_entry_json = entry.dump(-1, ' ', false, Json::error_handler_t::replace);
  Json info = Json::parse(out.model.info_json);
  info["update_history"].back() = entry;
  out.model.info_json = info.dump(-1, ' ', false, Json::error_handler_t::replace);
  out.model.validate();
  return out;
}

// One network's update on the new samples as update.spatial left them.
UpdateResult updateOne(const NemoModel& model, const ReplayBuffer& replay,
                       const std::vector<VelocitySample>& new_samples, std::size_t outside_bounds,
                       const UpdateOptions& options, const UpdateRunOptions& run) {
  auto msg = [&](const std::string& s) {
    if (run.on_message) run.on_message(s);
  };
  const Normalization& nz = model.normalization;
  UpdateResult result;
  result.outside_bounds = outside_bounds;
  std::vector<VelocitySample> fresh = new_samples;
  double t_first = fresh.front().t_s, t_last = fresh.front().t_s;
  for (const auto& s : fresh) {
    t_first = std::min(t_first, s.t_s);
    t_last = std::max(t_last, s.t_s);
  }
  if (nz.time_mode == TimeMode::kLinear) {
    std::size_t outside = 0;
    for (const auto& s : fresh)
      if (!(s.t_s >= nz.t_min && s.t_s <= nz.t_max)) ++outside;
    result.outside_time_range = outside;
    if (outside > 0) {
      const std::string range = "[" + formatNumber(nz.t_min) + ", " + formatNumber(nz.t_max) + "]";
      if (options.linear_time == LinearTimePolicy::kRefuse)
        throw InvalidArgument(
            "update: " + std::to_string(outside) + " of " + std::to_string(fresh.size()) +
            " new samples lie outside the model's trained time range " + range +
            " (linear time, data from " + formatNumber(t_first) + " to " + formatNumber(t_last) +
            "); update.linear_time = refuse; set it to clamp (train them at the nearest trained "
            "time) or extrapolate (train them at τ beyond [0, 1]), docs/nemo.md \"Online "
            "updates\"");
      if (options.linear_time == LinearTimePolicy::kClamp) {
        for (auto& s : fresh) s.t_s = std::clamp(s.t_s, nz.t_min, nz.t_max);
        msg(std::to_string(outside) + " new samples outside " + range +
            " clamped to it (update.linear_time = clamp)");
      } else {
        msg(std::to_string(outside) + " new samples outside " + range +
            " trained at τ beyond [0, 1] (update.linear_time = extrapolate)");
      }
    }
  }

  NemoConfig config;
  config.network = model.network;
  config.normalization = nz;
  config.training.epochs = options.epochs;
  config.training.batch_size = options.batch_size;
  config.training.learning_rate = options.learning_rate;
  config.training.validation_fraction = options.validation_fraction;
  config.training.split = SplitMode::kPerson;
  config.training.seed = options.seed;
  config.training.threads = options.threads;
  config.training.ema_decay = options.ema_decay;  // the trainer starts the average at model.params
  config.training.weight_decay = options.weight_decay;
  config.training.lr_schedule = options.lr_schedule;
  config.training.lr_min_fraction = options.lr_min_fraction;

  std::vector<VelocitySample> rows = fresh;
  if (options.replay_size > 0)
    rows.insert(rows.end(), replay.samples.begin(), replay.samples.end());
  result.new_samples = fresh.size();
  result.replay_samples = rows.size() - fresh.size();

  TrainRunOptions ro;
  ro.checkpoint_path = run.checkpoint_path;
  ro.resume = run.resume;
  ro.on_epoch = run.on_epoch;
  ro.on_message = run.on_message;
  ro.initial_params = model.params;
  ro.anchor_weight = options.penalty_weight;
  ro.keep_normalization = true;
  try {
    result.training = train(config, rows, ro);
  } catch (const InvalidArgument& e) {
    // The trainer names its own key; an update's averaging is update.ema_decay.
    std::string m = e.what();
    const std::string from = "training.ema_decay", to = "update.ema_decay";
    if (m.find(from) == std::string::npos) throw;
    for (std::size_t p = 0; (p = m.find(from, p)) != std::string::npos; p += to.size())
      m.replace(p, from.size(), to);
    throw InvalidArgument(m);
  }
  // A model that describes its own validation data worse than the density floor does is no
  // model: refused (nothing is returned to be written).
  {
    const double best = result.training.best_validation_nll;
    auto num = [](double v) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.6g", v);
      return std::string(buf);
    };
    if (!std::isfinite(best) || best > DensityFloors::kMaxNll)
      throw UpdateRefused(
          "update: the best validation NLL of the update is " +
          (std::isfinite(best) ? num(best) : std::string("not finite")) +
          (std::isfinite(best) ? ", above" : "; it must be finite and at most") +
          " the density floor's NLL " + num(DensityFloors::kMaxNll) +
          " (−ln 1e−12, a sample the map has no answer for); the model is not written: the new "
          "data lie where the model cannot describe them (update.spatial, update.linear_time) or "
          "the update diverged (lower update.learning_rate); docs/nemo.md \"Online updates\"");
  }

  result.replay = replay;
  result.replay.capacity = options.replay_size;
  result.replay.add(fresh, options.seed);

  const TrainResult& tr = result.training;
  Json epochs = Json::array();
  for (const auto& e : tr.history)
    epochs.push_back(Json{
        {"epoch", e.epoch},
        {"train_nll", e.train_nll},
        {"validation_nll", std::isfinite(e.validation_nll) ? Json(e.validation_nll) : Json()}});
  Json entry{{"data", run.data_files},
             {"base_map", run.base_map},
             {"new_samples", result.new_samples},
             {"replay_samples", result.replay_samples},
             {"train_samples", tr.train_samples},
             {"validation_samples", tr.validation_samples},
             {"data_time_range", {t_first, t_last}},
             {"best_epoch", tr.best_epoch},
             {"best_validation_nll",
              std::isfinite(tr.best_validation_nll) ? Json(tr.best_validation_nll) : Json()},
             {"epochs", epochs},
             {"replay_after",
              {{"capacity", result.replay.capacity},
               {"samples", result.replay.size()},
               {"batches", result.replay.batches},
               {"seen", result.replay.seen}}},
             {"seconds", tr.seconds}};
  Json opts{{"epochs", options.epochs},
            {"batch_size", options.batch_size},
            {"learning_rate", options.learning_rate},
            {"replay_size", options.replay_size},
            {"penalty_weight", options.penalty_weight},
            {"validation_fraction", options.validation_fraction},
            {"seed", options.seed},
            {"threads", resolveThreads(options.threads)},
            {"linear_time", toString(options.linear_time)},
            {"spatial", toString(options.spatial)}};
  if (options.ema_decay > 0) opts["ema_decay"] = options.ema_decay;  // left out when off
  if (options.weight_decay > 0) opts["weight_decay"] = options.weight_decay;
  if (options.lr_schedule != LrSchedule::kConstant) {
    opts["lr_schedule"] = toString(options.lr_schedule);
    opts["lr_min_fraction"] = options.lr_min_fraction;
  }
  entry["options"] = opts;
  if (nz.time_mode == TimeMode::kLinear) entry["outside_time_range"] = result.outside_time_range;
  entry["outside_bounds"] = result.outside_bounds;
  if (!run.updated_at.empty()) entry["updated_at"] = run.updated_at;

  Json info = Json::object();
  try {
    info = Json::parse(model.info_json);
  } catch (const Json::exception&) {
    info = Json::object();
  }
  if (!info.is_object()) info = Json::object();
  if (!info.contains("update_history") || !info["update_history"].is_array())
    info["update_history"] = Json::array();
  info["update_history"].push_back(entry);
  result.history_entry_json = entry.dump(-1, ' ', false, Json::error_handler_t::replace);

  result.model = model;
  result.model.params = tr.model.params;
  result.model.info_json = info.dump(-1, ' ', false, Json::error_handler_t::replace);
  return result;
}

}  // namespace

UpdateResult update(const NemoModel& model, const ReplayBuffer& replay,
                    const std::vector<VelocitySample>& new_samples_in, const UpdateOptions& options,
                    const UpdateRunOptions& run) {
  options.validate();
  model.validate();
  if (new_samples_in.empty()) throw InvalidArgument("update: no new samples");
  const Normalization& nz = model.normalization;
  const std::size_t outside = countOutsideBounds(nz, new_samples_in);
  std::vector<VelocitySample> fresh;
  const std::vector<VelocitySample>* samples = &new_samples_in;
  if (outside > 0) {
    auto msg = [&](const std::string& s) {
      if (run.on_message) run.on_message(s);
    };
    const std::string bounds = "x [" + formatNumber(nz.x_min) + ", " + formatNumber(nz.x_max) +
                               "], y [" + formatNumber(nz.y_min) + ", " + formatNumber(nz.y_max) +
                               "] m";
    const std::string of = std::to_string(outside) + " of " +
                           std::to_string(new_samples_in.size()) + " new samples outside " + bounds;
    switch (options.spatial) {
      case SpatialPolicy::kRefuse:
        throw InvalidArgument(outsideBoundsMessage(nz, outside, new_samples_in.size()));
      case SpatialPolicy::kDrop:
        fresh.reserve(new_samples_in.size() - outside);
        for (const auto& s : new_samples_in)
          if (insideBounds(nz, s.x_m, s.y_m)) fresh.push_back(s);
        samples = &fresh;
        msg(of + " dropped (update.spatial = drop)");
        if (fresh.empty())
          throw InvalidArgument("update: all " + std::to_string(outside) +
                                " new samples lie outside the model's spatial normalisation "
                                "bounds " +
                                bounds + "; none is left to update with (update.spatial = drop)");
        break;
      case SpatialPolicy::kClamp:
        fresh = new_samples_in;
        for (auto& s : fresh) {
          s.x_m = std::clamp(s.x_m, nz.x_min, nz.x_max);
          s.y_m = std::clamp(s.y_m, nz.y_min, nz.y_max);
        }
        samples = &fresh;
        msg(of + " clamped to them (update.spatial = clamp)");
        break;
      case SpatialPolicy::kExtrapolate:
        msg(of + " trained where they lie (update.spatial = extrapolate)");
        break;
    }
  }
  if (model.memberCount() > 1)
    return updateEnsemble(model, replay, *samples, outside, options, run);
  return updateOne(model, replay, *samples, outside, options, run);
}

}  // namespace lhmp::nemo
