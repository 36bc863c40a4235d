// Seed ensembles of the trainer (training.ensemble_members; Trainer.hpp): K networks one after
// another, each with its own seed and checkpoint, gathered into one model.

#include <cmath>

#include "TrainDetail.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/Validate.hpp"
#include "lhmp/nemo/NemoYaml.hpp"

namespace lhmp::nemo {

std::string ensembleCheckpointPath(const std::string& path, int k) {
  if (path.empty() || k == 0) return path;
  return path + ".member" + std::to_string(k + 1);
}

namespace detail {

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

}  // namespace detail
}  // namespace lhmp::nemo
