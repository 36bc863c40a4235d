#include "lhmp/predictor/PoolPredictor.hpp"

#include <cmath>

#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/Format.hpp"

namespace lhmp::predictor {

int poolFirstRollouts(double share, int k) { return static_cast<int>(std::lround(share * k)); }

PoolPredictor::PoolPredictor(std::shared_ptr<const Predictor> first,
                             std::shared_ptr<const Predictor> second)
    : first_(std::move(first)), second_(std::move(second)) {
  if (!first_ || !second_) throw InvalidArgument("PoolPredictor: null predictor");
  const PredictorOptions& a = first_->options();
  const PredictorOptions& b = second_->options();
  if (std::abs(a.dt_s - b.dt_s) > 1e-9 * std::max(1.0, a.dt_s) ||
      std::abs(a.horizon_s - b.horizon_s) > 1e-6 * std::max(1.0, a.horizon_s))
    throw InvalidArgument("a pool needs one grid: " + first_->name() + " has dt " +
                          formatNumber(a.dt_s) + " s, horizon " + formatNumber(a.horizon_s) +
                          " s; " + second_->name() + " dt " + formatNumber(b.dt_s) +
                          " s, horizon " + formatNumber(b.horizon_s) + " s");
  options_ = b;
  options_.num_rollouts = a.num_rollouts + b.num_rollouts;
}

template <class Fn>
Prediction PoolPredictor::combine(const StartState& start, Rng& rng, Fn&& run) const {
  const std::uint64_t seed_first = rng();
  const std::uint64_t seed_second = rng();
  Rng rng_first(seed_first), rng_second(seed_second);
  Prediction a = run(*first_, rng_first);
  Prediction b = run(*second_, rng_second);
  Prediction p;
  p.start = start;
  p.rollouts = std::move(a.rollouts);
  p.rollouts.insert(p.rollouts.end(), std::make_move_iterator(b.rollouts.begin()),
                    std::make_move_iterator(b.rollouts.end()));
  p.point = std::move(a.point);
  return p;
}

Prediction PoolPredictor::predict(const StartState& start, Rng& rng) const {
  return combine(start, rng, [&](const Predictor& q, Rng& r) { return q.predict(start, r); });
}

Prediction PoolPredictor::predictObserved(const Observation& observation, Rng& rng) const {
  return combine(observation.start, rng,
                 [&](const Predictor& q, Rng& r) { return q.predictObserved(observation, r); });
}

}  // namespace lhmp::predictor
