#pragma once
#include <memory>
#include <optional>

#include "lhmp/predictor/Predictor.hpp"
#include "support/AnalyticMaps.hpp"  // the analytic test maps live in tests/support/

namespace lhmp::predictor::testing {

/// A start state at (x, y) and time t [s] with the given speed [m/s] and heading [rad].
inline StartState startState(double x, double y, double speed, double heading, double t = 100.0) {
  StartState s;
  s.x_m = x;
  s.y_m = y;
  s.speed_mps = speed;
  s.heading_rad = heading;
  s.t_s = t;
  return s;
}

/// The same narrow component (speed [m/s], heading [rad]) everywhere and at every time.
inline std::shared_ptr<const MapOfDynamics> uniformFlow(double speed, double heading) {
  return std::make_shared<FunctionMap>(
      [=](double, double, double) -> std::optional<Mixture> { return narrow(speed, heading); });
}

/// A map without information anywhere.
inline std::shared_ptr<const MapOfDynamics> noInformation() {
  return std::make_shared<FunctionMap>(
      [](double, double, double) -> std::optional<Mixture> { return std::nullopt; });
}

}  // namespace lhmp::predictor::testing
