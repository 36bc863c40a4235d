#pragma once
// Analytic flow worlds for planner tests: maps of dynamics with known mixtures.

#include <cmath>
#include <functional>

#include "lhmp/mod/Angles.hpp"
#include "lhmp/mod/MapOfDynamics.hpp"
#include "lhmp/occupancy/OccupancyMap.hpp"

namespace lhmp::planner::test {

/// One-component mixture with mean (speed, heading) and diagonal covariance.
inline Mixture flowMixture(double speed, double heading, double sigma_speed, double sigma_heading) {
  MixtureComponent c;
  c.weight = 1.0;
  c.mean = Eigen::Vector2d(speed, heading);
  c.covariance =
      Eigen::Vector2d(sigma_speed * sigma_speed, sigma_heading * sigma_heading).asDiagonal();
  return Mixture({c});
}

/// A MoD answering with a function of (x, y, t); std::nullopt where the function says so.
class FunctionFlow final : public MapOfDynamics {
 public:
  using Fn = std::function<std::optional<Mixture>(double, double, double)>;
  explicit FunctionFlow(Fn fn, bool mixtures = true) : fn_(std::move(fn)), mixtures_(mixtures) {}
  bool hasMixtures() const override { return mixtures_; }
  std::string typeName() const override { return "test-function-flow"; }

 private:
  std::optional<Mixture> doQuery(double x, double y, double t) const override {
    if (!mixtures_) return std::nullopt;
    return fn_(x, y, t);
  }
  std::optional<double> doLogLikelihood(double x, double y, double t,
                                        const Velocity& v) const override {
    const auto m = fn_(x, y, t);
    if (!m) return std::nullopt;
    return m->logPdfFloored(v.speed_mps, v.heading_rad);
  }
  Fn fn_;
  bool mixtures_;
};

/// An empty (all free) occupancy map of w × h metres at res, origin (0, 0).
inline occupancy::OccupancyMap emptyWorld(double w_m, double h_m, double res = 0.1) {
  cv::Mat states(static_cast<int>(std::lround(h_m / res)), static_cast<int>(std::lround(w_m / res)),
                 CV_8UC1, cv::Scalar(0));
  return occupancy::OccupancyMap(states, res, 0.0, 0.0);
}

}  // namespace lhmp::planner::test
