#pragma once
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

}  // namespace lhmp::predictor::testing
