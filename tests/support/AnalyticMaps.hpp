#pragma once
// Analytic worlds for tests: maps of dynamics given by a function of (x, y, t), a heading-only
// backend (like STeF) whose samples have NaN speed, one-component mixtures with known moments and,
// for targets that link lhmp::occupancy, an all-free occupancy map. The one copy of these test
// doubles (the predictor's TestMaps.hpp and the planner's TestWorlds.hpp forward here).

#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <utility>

#include "lhmp/mod/Angles.hpp"
#include "lhmp/mod/MapOfDynamics.hpp"
#if __has_include("lhmp/occupancy/OccupancyMap.hpp")
#include "lhmp/occupancy/OccupancyMap.hpp"
#define LHMP_TEST_HAVE_OCCUPANCY 1
#endif

namespace lhmp::test {

/// One-component mixture with mean (speed, heading) and diagonal covariance
/// diag(sigma_speed², sigma_heading²).
inline Mixture flowMixture(double speed, double heading, double sigma_speed, double sigma_heading) {
  MixtureComponent c;
  c.weight = 1.0;
  c.mean = Eigen::Vector2d(speed, heading);
  c.covariance =
      Eigen::Vector2d(sigma_speed * sigma_speed, sigma_heading * sigma_heading).asDiagonal();
  return Mixture({c});
}

/// A single narrow component with the given mean; σ_ρ = σ_θ = sigma.
inline Mixture narrow(double speed, double heading, double sigma = 1e-6) {
  return flowMixture(speed, heading, sigma, sigma);
}

/// A MoD answering with a function of (x, y, t); std::nullopt where the function says so. With
/// mixtures = false it behaves like a heading-only backend: query() answers std::nullopt
/// everywhere, while logLikelihood() still scores the function's mixture.
class FunctionMap : public MapOfDynamics {
 public:
  using Fn = std::function<std::optional<Mixture>(double x, double y, double t)>;
  explicit FunctionMap(Fn fn, bool mixtures = true) : fn_(std::move(fn)), mixtures_(mixtures) {}
  bool hasMixtures() const override { return mixtures_; }
  std::string typeName() const override { return "test-function"; }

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

/// Heading-only backend: every sample has the fixed heading and NaN speed; the log-density is the
/// given constant, independent of the velocity (std::nullopt for a non-finite speed).
class HeadingOnlyMap final : public MapOfDynamics {
 public:
  HeadingOnlyMap(double heading, double log_density) : heading_(heading), ld_(log_density) {}
  bool hasMixtures() const override { return false; }
  std::string typeName() const override { return "test-heading-only"; }
  mutable int last_scored_speed_calls = 0;

 private:
  std::optional<Mixture> doQuery(double, double, double) const override { return std::nullopt; }
  std::optional<Velocity> doSample(double, double, double, Rng&) const override {
    return Velocity{std::numeric_limits<double>::quiet_NaN(), heading_};
  }
  std::optional<double> doLogLikelihood(double, double, double, const Velocity& v) const override {
    if (!std::isfinite(v.speed_mps)) return std::nullopt;
    return ld_;
  }
  double heading_, ld_;
};

#ifdef LHMP_TEST_HAVE_OCCUPANCY
/// An empty (all free) occupancy map of w × h metres at res, origin (0, 0).
inline occupancy::OccupancyMap emptyWorld(double w_m, double h_m, double res = 0.1) {
  cv::Mat states(static_cast<int>(std::lround(h_m / res)), static_cast<int>(std::lround(w_m / res)),
                 CV_8UC1, cv::Scalar(0));
  return occupancy::OccupancyMap(states, res, 0.0, 0.0);
}
#endif

}  // namespace lhmp::test

// The names under which the predictor and planner tests know these doubles.
namespace lhmp::predictor::testing {
using lhmp::test::FunctionMap;
using lhmp::test::HeadingOnlyMap;
using lhmp::test::narrow;
}  // namespace lhmp::predictor::testing

namespace lhmp::planner::test {
using lhmp::test::flowMixture;
using FunctionFlow = lhmp::test::FunctionMap;
#ifdef LHMP_TEST_HAVE_OCCUPANCY
using lhmp::test::emptyWorld;
#endif
}  // namespace lhmp::planner::test
