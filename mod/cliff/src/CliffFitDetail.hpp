#pragma once
// A helper shared by the CLiFF-map fit's files (CliffFit.hpp).

#include "lhmp/mod/Angles.hpp"

namespace lhmp::cliff::detail {

// wrapToPi(a − b) for a, b already in [0, 2π): one compare instead of an fmod.
inline double headingDiff(double a, double b) {
  double d = a - b;
  if (d >= kPi) d -= kTwoPi;
  if (d < -kPi) d += kTwoPi;
  return d;
}

}  // namespace lhmp::cliff::detail
