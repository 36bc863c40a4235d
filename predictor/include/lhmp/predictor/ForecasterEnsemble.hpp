#pragma once
// An ensemble of learned forecasters (docs/forecaster.md, "Ensembles"): M models of the same
// settings trained with different seeds, served as one predictor, the equal-weight mixture of
// the members' densities.

#include <memory>
#include <vector>

#include "lhmp/predictor/Forecaster.hpp"

namespace lhmp::predictor {

/// The equal-weight ensemble of `members` (the same kind, dt, observed points and horizon). Per
/// prediction it draws one seed per member from the caller's generator (in member order), runs
/// each member's predictObserved with a generator of that seed, then fills the k rollouts: for
/// each, a member drawn uniformly (from the caller's generator) gives its next unused rollout, so
/// the rollouts are independent draws of the mixture (1/M) Σ_m p_m (mixture members draw k each;
/// MLP members' ensemble has one rollout, the mean point). Prediction::point is the mean of the
/// members' points; modes are the members' modes with their weights / M; nll_at is
/// −log((1/M) Σ_m exp(−nll_m)). Const and thread-safe.
class ForecasterEnsemble final : public Predictor {
 public:
  /// Throws InvalidArgument for fewer than 2 members, a null one, or members that differ in kind,
  /// dt, observed points or horizon.
  explicit ForecasterEnsemble(std::vector<std::shared_ptr<const ForecasterPredictor>> members);
  Prediction predict(const StartState& start, Rng& rng) const override;
  Prediction predictObserved(const Observation& observation, Rng& rng) const override;
  const PredictorOptions& options() const override { return members_.front()->options(); }
  std::string name() const override { return "forecaster"; }
  const std::vector<std::shared_ptr<const ForecasterPredictor>>& members() const {
    return members_;
  }

 private:
  std::vector<std::shared_ptr<const ForecasterPredictor>> members_;
};

}  // namespace lhmp::predictor
