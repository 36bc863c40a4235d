// The trainer's checkpoints (Trainer.hpp): what they record of the run and the options, the exact
// resume and its refusals.

#include <cmath>

#include "HeaderFields.hpp"
#include "TrainDetail.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/Format.hpp"
#include "lhmp/mod/Parallel.hpp"
#include "lhmp/nemo/ModelFile.hpp"

namespace lhmp::nemo::detail {
namespace {

EpochRecord recordFromJson(const HeaderFields& j) {
  EpochRecord e;
  e.epoch = j.integer32("epoch", 1, std::numeric_limits<int>::max());
  e.train_nll = j.number("train_nll");
  e.validation_nll = j.numberOr("validation_nll", std::numeric_limits<double>::quiet_NaN());
  e.seconds = j.number("seconds");
  e.samples_per_s = j.number("samples_per_s");
  e.best = j.flag("best");
  return e;
}

std::vector<float> plain(const AlignedFloats& a) { return std::vector<float>(a.begin(), a.end()); }
AlignedFloats aligned(const std::vector<float>& a) { return AlignedFloats(a.begin(), a.end()); }

}  // namespace

Json toJson(const EpochRecord& e) {
  return Json{{"epoch", e.epoch},
              {"train_nll", e.train_nll},
              {"validation_nll", std::isfinite(e.validation_nll) ? Json(e.validation_nll) : Json()},
              {"seconds", e.seconds},
              {"samples_per_s", e.samples_per_s},
              {"best", e.best}};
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
    j["epochs"] = t.epochs;  // the schedule's length: a resume must plan the same
  }
  if (t.ema_decay > 0) j["ema_decay"] = t.ema_decay;
  return j;
}

void restoreCheckpoint(const std::string& path, const NemoConfig& config, const Json& train_json,
                       std::uint64_t data_fp, bool averaging, std::size_t P,
                       std::int64_t steps_per_epoch, TrainState& s) {
  const TrainOptions& opt = config.training;
  const NemoFile ck = readNemoFile(path);
  if (ck.kind != "checkpoint") throw ParseError(path + ": not a NeMo training checkpoint");
  const Json extra = Json::parse(ck.extra_json);
  const HeaderFields fields(extra, path + ": ", "extra");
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
                  {"sw", f.network.siren_omega_first},
                  {"sh", f.network.siren_omega_hidden},
                  {"tk", f.network.time_grid_bins},
                  {"tc", f.network.time_grid_features},
                  {"ff", f.network.fourier_frequencies},
                  {"gi", toString(f.network.grid_index)},
                  {"d", f.network.dropout},
                  {"l", f.network.layer_norm},
                  {"tm", toString(f.normalization.time_mode)},
                  {"b",
                   {f.normalization.x_min, f.normalization.x_max, f.normalization.y_min,
                    f.normalization.y_max}},
                  {"t", {f.normalization.t_min, f.normalization.t_max}}};
    };
    same(enc(ck), enc(tmp), "architecture or normalisation");
    // Named on its own: the data fingerprint would otherwise say "other data".
    if (ck.normalization.utc_offset_s != config.normalization.utc_offset_s)
      throw InvalidArgument(
          path + ": cannot resume: the checkpoint was trained with " +
          "normalization.utc_offset_s = " + formatNumber(ck.normalization.utc_offset_s) +
          " and this run has " + formatNumber(config.normalization.utc_offset_s) +
          "; use the checkpoint's value or start a new run without --resume");
  }
  {
    // An average cannot be rebuilt from the iterates: say so before the generic comparison.
    fields.object("training");  // present, and an object
    const Json& ck_training = extra["training"];
    const bool ck_averaging = ck_training.contains("ema_decay");
    if (ck_averaging != averaging)
      throw InvalidArgument(
          path + ": cannot resume: the checkpoint was trained with training.ema_decay = " +
          (ck_averaging ? ck_training.at("ema_decay").dump() : std::string("0")) +
          " and this run has training.ema_decay = " + formatNumber(opt.ema_decay) +
          (averaging ? " (the checkpoint holds no parameter average to continue)" : "") +
          "; use the checkpoint's value or start a new run without --resume");
  }
  {
    // A decaying rate is planned over the run's epochs: a checkpoint of a shorter (finished) run
    // resumed with more epochs would continue on another schedule than an uninterrupted run.
    const Json& ck_training = extra["training"];
    if (ck_training.contains("lr_schedule") && train_json.contains("lr_schedule") &&
        ck_training["lr_schedule"] == train_json["lr_schedule"]) {
      if (!ck_training.contains("epochs"))
        throw InvalidArgument(
            path +
            ": cannot resume: the checkpoint is of a run with training.lr_schedule "
            "= " +
            ck_training["lr_schedule"].get<std::string>() +
            " and does not say how many epochs it planned (written before "
            "2026-12-25); train from the first epoch without --resume");
      if (ck_training["epochs"] != train_json["epochs"])
        throw InvalidArgument(
            path + ": cannot resume: the checkpoint is of a run of " +
            ck_training["epochs"].dump() +
            " epochs with training.lr_schedule = " + ck_training["lr_schedule"].get<std::string>() +
            ", and this run trains " + std::to_string(opt.epochs) +
            " (the rate's schedule is planned over the run's epochs); give --epochs " +
            ck_training["epochs"].dump() + ", or train from the first epoch without --resume");
    }
  }
  {
    // The rank count on its own: the JSON comparison below shows it only as a missing key.
    const Json& ck_training = extra["training"];
    const int ck_ranks = ck_training.contains("ranks") && ck_training["ranks"].is_number_integer()
                             ? ck_training["ranks"].get<int>()
                             : 1;
    const int ranks = train_json.contains("ranks") ? train_json["ranks"].get<int>() : 1;
    if (ck_ranks != ranks)
      throw InvalidArgument(path + ": cannot resume: the checkpoint was trained by " +
                            std::to_string(ck_ranks) + " rank(s) and this run has " +
                            std::to_string(ranks) +
                            " (mpirun -np and --distributed); resume with the checkpoint's rank "
                            "count, or train from the first epoch without --resume");
  }
  same(extra["training"], train_json, "training options (or thread count)");
  if (fields.unsignedInteger("data_fingerprint") != data_fp)
    throw InvalidArgument(path +
                          ": cannot resume: the checkpoint was trained on other data (or, for lhmp "
                          "update, from another starting model or anchor weight)");
  // The counters, before any is trusted: in range, and agreeing with the history they summarise.
  const int epochs = fields.integer32("epochs_completed", 0, 1000000);
  if (epochs > opt.epochs)
    throw InvalidArgument(path + ": cannot resume: the checkpoint holds " + std::to_string(epochs) +
                          " epochs, this run trains " + std::to_string(opt.epochs) +
                          "; give at least as many, or train from the first epoch without "
                          "--resume");
  const std::int64_t step = fields.integer("step", 0);
  if (step != static_cast<std::int64_t>(epochs) * steps_per_epoch)
    fields.fail("step", extra["step"],
                "must be the checkpoint's " + std::to_string(epochs) + " epochs × " +
                    std::to_string(steps_per_epoch) + " steps per epoch");
  const int best_epoch = fields.integer32("best_epoch", 0, epochs);
  const double best_val =
      fields.numberOr("best_validation_nll", std::numeric_limits<double>::infinity());
  const Json& history = fields.array("history");
  if (history.size() != static_cast<std::size_t>(epochs))
    fields.fail("history", Json(history.size()),
                "must hold one record per completed epoch (" + std::to_string(epochs) + ")");
  std::vector<EpochRecord> records;
  for (std::size_t k = 0; k < history.size(); ++k) {
    const HeaderFields e(history[k], path + ": ", "extra.history[" + std::to_string(k) + "]");
    records.push_back(recordFromJson(e));
    if (records.back().epoch != static_cast<int>(k) + 1)
      e.fail("epoch", history[k]["epoch"], "must be " + std::to_string(k + 1));
  }
  // The best epoch is the last one marked best, and its NLL the one the run kept.
  int marked = 0;
  for (const auto& r : records)
    if (r.best) marked = r.epoch;
  if (best_epoch != marked)
    fields.fail("best_epoch", extra["best_epoch"],
                "must be the last epoch the history marks best (" + std::to_string(marked) + ")");
  if (best_epoch > 0) {
    const EpochRecord& r = records[static_cast<std::size_t>(best_epoch - 1)];
    if (best_val != r.validation_nll && best_val != r.train_nll)
      fields.fail("best_validation_nll", extra["best_validation_nll"],
                  "must be epoch " + std::to_string(best_epoch) + "'s NLL in the history");
  } else if (std::isfinite(best_val)) {
    fields.fail("best_validation_nll", extra["best_validation_nll"],
                "must be null while no epoch is the best");
  }
  s.params = aligned(ck.array("params", path));
  s.adam_m = aligned(ck.array("adam_m", path));
  s.adam_v = aligned(ck.array("adam_v", path));
  s.best_params = aligned(ck.array("best_params", path));
  if (averaging) s.average = aligned(ck.array("ema", path));
  if (s.params.size() != P || s.adam_m.size() != P || s.adam_v.size() != P ||
      s.best_params.size() != P || (averaging && s.average.size() != P))
    throw ParseError(path + ": checkpoint arrays have the wrong size");
  s.step = step;
  s.epoch_done = epochs;
  s.best_val = best_val;
  s.best_epoch = best_epoch;
  s.history = std::move(records);
}

void writeCheckpoint(const std::string& path, const NemoConfig& config, const Json& train_json,
                     std::uint64_t data_fp, const TrainState& s, bool averaging) {
  NemoFile ck;
  ck.kind = "checkpoint";
  ck.network = config.network;
  ck.normalization = config.normalization;
  Json hist = Json::array();
  for (const auto& h : s.history) hist.push_back(toJson(h));
  ck.extra_json = Json{
      {"training", train_json},
      {"data_fingerprint", data_fp},
      {"step", s.step},
      {"epochs_completed", s.epoch_done},
      {"epochs_planned", config.training.epochs},
      {"best_validation_nll", std::isfinite(s.best_val) ? Json(s.best_val) : Json()},
      {"best_epoch", s.best_epoch},
      {"history",
       hist}}.dump();
  ck.arrays = {{"params", plain(s.params)},
               {"adam_m", plain(s.adam_m)},
               {"adam_v", plain(s.adam_v)},
               {"best_params", plain(s.best_params)}};
  if (averaging) ck.arrays.push_back({"ema", plain(s.average)});
  writeNemoFile(path, ck);
}

}  // namespace lhmp::nemo::detail
