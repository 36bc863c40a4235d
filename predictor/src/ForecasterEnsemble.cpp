// The equal-weight ensemble of learned forecasters (ForecasterEnsemble.hpp).

#include "lhmp/predictor/ForecasterEnsemble.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "lhmp/mod/Error.hpp"

namespace lhmp::predictor {

ForecasterEnsemble::ForecasterEnsemble(
    std::vector<std::shared_ptr<const ForecasterPredictor>> members)
    : members_(std::move(members)) {
  if (members_.size() < 2)
    throw InvalidArgument("a forecaster ensemble needs at least 2 members; got " +
                          std::to_string(members_.size()));
  for (const auto& m : members_)
    if (!m) throw InvalidArgument("ForecasterEnsemble: null member");
  const ForecasterHeader& h0 = members_.front()->model().header;
  for (std::size_t i = 1; i < members_.size(); ++i) {
    const ForecasterHeader& h = members_[i]->model().header;
    if (h.kind != h0.kind || h.dt_s != h0.dt_s || h.observe_points != h0.observe_points ||
        h.horizon_steps != h0.horizon_steps)
      throw InvalidArgument("forecaster ensemble member " + std::to_string(i + 1) +
                            ": kind, dt_s, observe_points and horizon must be member 1's (" +
                            h.kind + " vs " + h0.kind + ")");
    if (members_[i]->options().num_rollouts != members_.front()->options().num_rollouts)
      throw InvalidArgument("forecaster ensemble: the members draw different rollout counts");
  }
}

Prediction ForecasterEnsemble::predict(const StartState&, Rng&) const {
  throw InvalidArgument(
      "the forecaster predicts from the observed window (predictObserved), not a start state");
}

Prediction ForecasterEnsemble::predictObserved(const Observation& obs, Rng& rng) const {
  const std::size_t M = members_.size();
  std::vector<Prediction> parts;
  parts.reserve(M);
  for (const auto& m : members_) {
    Rng member_rng(rng());
    parts.push_back(m->predictObserved(obs, member_rng));
  }
  Prediction p;
  p.start = obs.start;
  // The point: the members' mean.
  const std::size_t H = parts.front().point.empty() ? 0 : parts.front().point.size();
  for (std::size_t i = 0; i < H; ++i) {
    Eigen::Vector2d s = Eigen::Vector2d::Zero();
    for (const auto& q : parts) s += q.point[i];
    p.point.push_back(s / static_cast<double>(M));
  }
  const bool mixture = members_.front()->model().header.mixture();
  if (!mixture) {  // MLP members: one rollout, the mean of theirs
    Rollout r = parts.front().rollouts.front();
    for (std::size_t i = 0; i < r.points.size(); ++i) {
      double x = 0, y = 0;
      for (const auto& q : parts)
        x += q.rollouts.front().points[i].x_m, y += q.rollouts.front().points[i].y_m;
      r.points[i].x_m = x / static_cast<double>(M);
      r.points[i].y_m = y / static_cast<double>(M);
    }
    p.rollouts.push_back(std::move(r));
    return p;
  }
  const int k = members_.front()->options().num_rollouts;
  std::vector<std::size_t> next(M, 0);
  std::uniform_int_distribution<std::size_t> pick(0, M - 1);
  for (int r = 0; r < k; ++r) {
    const std::size_t m = pick(rng);
    p.rollouts.push_back(parts[m].rollouts[next[m]++]);
  }
  auto modes = std::make_shared<MixtureModes>();
  modes->laplace = parts.front().modes && parts.front().modes->laplace;
  for (const auto& q : parts) {
    if (!q.modes) continue;
    for (std::size_t j = 0; j < q.modes->weights.size(); ++j) {
      modes->weights.push_back(q.modes->weights[j] / static_cast<double>(M));
      modes->means.push_back(q.modes->means[j]);
      modes->spreads.push_back(q.modes->spreads[j]);
    }
  }
  p.modes = std::move(modes);
  std::vector<std::function<double(int, double, double)>> nll;
  for (const auto& q : parts) nll.push_back(q.nll_at);
  p.nll_at = [nll](int step, double x, double y) {
    std::vector<double> v;
    for (const auto& f : nll) v.push_back(-f(step, x, y));  // log-densities
    const double mx = *std::max_element(v.begin(), v.end());
    if (!std::isfinite(mx)) return std::numeric_limits<double>::infinity();
    double s = 0;
    for (const double l : v) s += std::exp(l - mx);
    return -(mx + std::log(s / static_cast<double>(v.size())));
  };
  return p;
}

}  // namespace lhmp::predictor
