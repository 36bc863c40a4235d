#pragma once
// A pool of two predictors' rollouts (docs/predictor.md, "A pool of sampler and forecaster"):
// `predictor.type: pool` serves k = predictor.num_rollouts rollouts of which the first come from
// one predictor (the learned forecaster) and the rest from another (the MoD sampler), a mixture of
// their two distributions with weights k_first / k and k_second / k.

#include <memory>
#include <string>

#include "lhmp/predictor/Predictor.hpp"

namespace lhmp::predictor {

/// round(share · k) (the forecaster's rollouts of a pool of k); the rest are the sampler's.
int poolFirstRollouts(double share, int k);

/// The pool of `first` and `second`. Per prediction it draws two seeds from the caller's generator
/// (first, then second), runs first.predictObserved with a generator seeded by the first and
/// second.predictObserved with one seeded by the second, and returns first's rollouts followed by
/// second's: each part is exactly what that predictor alone gives with that generator, and the
/// parts' draws are independent. Prediction::point is first's own point forecast (empty if it
/// has none); the pool has no exact density (nll_at empty). options() are second's with
/// num_rollouts the sum of both; both must have the same dt_s and horizon_s. Const and
/// thread-safe when both predictors are.
class PoolPredictor final : public Predictor {
 public:
  /// Throws InvalidArgument on a null predictor or a dt / horizon that differ.
  PoolPredictor(std::shared_ptr<const Predictor> first, std::shared_ptr<const Predictor> second);
  /// From the start state alone: both predictors' predict(start) (the forecaster refuses it).
  Prediction predict(const StartState& start, Rng& rng) const override;
  Prediction predictObserved(const Observation& observation, Rng& rng) const override;
  const PredictorOptions& options() const override { return options_; }
  std::string name() const override { return "pool"; }
  const Predictor& first() const { return *first_; }
  const Predictor& second() const { return *second_; }

 private:
  template <class Fn>
  Prediction combine(const StartState& start, Rng& rng, Fn&& run) const;

  std::shared_ptr<const Predictor> first_, second_;
  PredictorOptions options_;
};

}  // namespace lhmp::predictor
