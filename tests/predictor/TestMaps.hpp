#pragma once
// Analytic maps of dynamics for the predictor tests: a flow given by a function, and a
// heading-only backend (like STeF) whose samples have NaN speed.

#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <string>

#include "lhmp/mod/Angles.hpp"
#include "lhmp/mod/MapOfDynamics.hpp"

namespace lhmp::predictor::testing {

/// A single narrow component with the given mean; σ_ρ = σ_θ = sigma.
inline Mixture narrow(double speed, double heading, double sigma = 1e-6) {
  MixtureComponent c;
  c.weight = 1.0;
  c.mean << speed, heading;
  c.covariance << sigma * sigma, 0.0, 0.0, sigma * sigma;
  return Mixture({c});
}

class FunctionMap final : public MapOfDynamics {
 public:
  using Fn = std::function<std::optional<Mixture>(double x, double y, double t)>;
  explicit FunctionMap(Fn f) : f_(std::move(f)) {}
  std::string typeName() const override { return "test-function"; }

 private:
  std::optional<Mixture> doQuery(double x, double y, double t) const override {
    return f_(x, y, t);
  }
  Fn f_;
};

/// Heading-only backend: heading drawn uniformly within ±spread of a fixed heading; NaN speed;
/// log-density independent of speed.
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

}  // namespace lhmp::predictor::testing
