#pragma once
// The rule of every numeric predictor, evaluation and cvm key, stated once. The structs'
// validate() apply them (messages "section.key = value; rule", lhmp/mod/Validate.hpp) and the
// config's field lists (lhmp_predictor_config) name the same rules for the docs and the readers.
#include "lhmp/mod/Validate.hpp"

namespace lhmp::predictor::rules {

// predictor.*
inline Rule dtS() { return Rule::positive(); }
inline Rule horizonS() { return Rule::positive(); }
inline Rule numRollouts() { return Rule::closed(1, 100000); }
inline Rule beta() { return Rule::nonNegative(); }
inline Rule velocitySigmaSteps() { return Rule::positive(); }
inline Rule searchRadiusM() { return Rule::positive(); }
inline Rule maxOccupancyRedraws() { return Rule::closed(0, 10000); }
inline Rule minCoverage() { return Rule::closed(0, 1).because("0: off"); }
inline Rule speedRelaxationTimeS() { return Rule::nonNegative().because("0: off"); }
inline Rule speedDecayTimeS() { return Rule::nonNegative().because("0: off"); }
inline Rule speedDecayExponent() { return Rule::closed(0.0, 64.0); }
inline Rule betaRampS() { return Rule::nonNegative().because("0: off"); }
inline Rule startHeadingSigmaRad() { return Rule::nonNegative().because("0: off"); }
inline Rule startSpeedSigmaMps() { return Rule::nonNegative().because("0: off"); }
inline Rule headingNoiseRadPerSqrtS() { return Rule::nonNegative().because("0: off"); }
inline Rule positionNoiseMPerSqrtS() { return Rule::nonNegative().because("0: off"); }
inline Rule stopRatePerS() { return Rule::nonNegative().because("0: off"); }
inline Rule speedNoiseMpsPerSqrtS() { return Rule::nonNegative().because("0: off"); }
inline Rule resampleFactor() { return Rule::closed(1, 100).because("1: off"); }
inline Rule resampleTemperature() { return Rule::closed(0.0, 1000.0); }
inline Rule groupRadiusM() { return Rule::nonNegative().because("0: off"); }
inline Rule groupSpeedDifferenceMps() { return Rule::positive(); }
inline Rule groupWeight() { return Rule::closed(0, 1); }
inline Rule groupMinSpeedMps() { return Rule::nonNegative().because("0: no minimum"); }
/// Steps per prediction (horizon_s / dt_s) at most this many.
inline constexpr double kMaxSteps = 1e6;

// evaluation.*
inline Rule observePoints() { return Rule::closed(1, 100000); }
inline Rule horizonToleranceS() { return Rule::nonNegative(); }  // and < predictor.dt_s
inline Rule idleWindowPoints() { return Rule::atLeast(0).because("0: off"); }
inline Rule idleWindowS() { return Rule::nonNegative().because("0: off"); }
inline Rule idleMinDistanceM() { return Rule::nonNegative(); }
inline Rule startStrideS() { return Rule::nonNegative().because("0: one start per trajectory"); }
inline Rule kdeBandwidthFloorM() { return Rule::positive(); }
inline Rule kdeBandwidthGrowthMps() { return Rule::nonNegative().because("0: a fixed floor"); }
inline Rule weightTemperature() { return Rule::nonNegative().because("0: equal weights"); }
inline Rule cvmBlendTimeS() { return Rule::nonNegative().because("0: off"); }
inline Rule kdeMaxNll() { return Rule::positive(); }

inline Rule mixtureCvmShare() { return Rule::closed(0, 1).because("0: off"); }

// cvm.*
inline Rule headingSigmaRad() { return Rule::nonNegative(); }
inline Rule speedSigmaMps() { return Rule::nonNegative(); }
inline Rule cvmRollouts() { return Rule::closed(1, 100000); }
inline Rule cvmVelocitySigmaSteps() {
  return Rule::nonNegative().because("0: predictor.velocity_sigma_steps");
}

}  // namespace lhmp::predictor::rules
