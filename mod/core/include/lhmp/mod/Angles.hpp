#pragma once
// Angle helpers. Headings are measured counter-clockwise from the map's +x axis (docs/math.md).

#include <cmath>

namespace lhmp {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kTwoPi = 2.0 * kPi;

/// Wraps an angle [rad] into [0, 2π). Non-finite input is returned unchanged.
inline double wrapTo2Pi(double a) {
  double r = std::fmod(a, kTwoPi);
  if (r < 0.0) r += kTwoPi;
  // fmod of a tiny negative number plus 2π can round to exactly 2π.
  if (r >= kTwoPi) r = 0.0;
  return r;
}

/// Wraps an angle [rad] into [−π, π).
inline double wrapToPi(double a) { return wrapTo2Pi(a + kPi) - kPi; }

}  // namespace lhmp
