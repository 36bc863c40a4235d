#pragma once
// A NeMo training config derived from the data (lhmp train without --config; docs/nemo.md,
// "Training without a config"): bounds from the data extent plus a margin, the time mode from
// the recording's span, the grid size from the area and the sample count, and the regularisation
// chosen on validation data (docs/results/nemo.md, "Regularisation sweep" and "Training and
// building without a config").

#include <string>
#include <vector>

#include "lhmp/mod/Data.hpp"
#include "lhmp/nemo/NemoConfig.hpp"

namespace lhmp::nemo {

/// Recordings spanning at least this long get time-of-day mode; shorter ones one static map.
inline constexpr double kAutoDayModeMinSpanS = 3.0 * 3600.0;

/// Short (static) recordings: the regularisation chosen on validation persons of eight ETH/UCY
/// scenes (experiments/nemo_noconfig_sweep.py; docs/results/nemo.md, "Training and building without
/// a config"). Weight decay kAutoStaticWeightDecaySamples / samples within [min, max] (fewer
/// samples, stronger decay); patience 0: no early stopping, every epoch runs, the best is kept;
/// parameter averaging with kAutoStaticEmaDecay (validated and kept: the average).
inline constexpr double kAutoStaticWeightDecaySamples = 8000.0;
inline constexpr double kAutoStaticWeightDecayMin = 1.0, kAutoStaticWeightDecayMax = 3.0;
inline constexpr double kAutoStaticDropout = 0.5;
inline constexpr double kAutoStaticGridSmoothness = 0.1;
inline constexpr int kAutoStaticPatience = 0;
inline constexpr double kAutoStaticEmaDecay = 0.99;
/// Short recordings: a seed ensemble of this many networks (training.ensemble_members; the
/// smallest size within 0.01 of the best of 1..5 on validation persons of eight ETH/UCY scenes).
inline constexpr int kAutoStaticEnsembleMembers = 5;
/// Day-mode (ATC-size) recordings: stop after this many epochs without a better validation NLL.
inline constexpr int kAutoDayPatience = 20;

struct AutoConfig {
  NemoConfig config;
  std::vector<std::string> choices;  ///< one line per derived setting, with the reason
};

/// Derives a config from the samples. Throws InvalidArgument if there are none or a sample is
/// not finite.
AutoConfig autoConfig(const std::vector<VelocitySample>& samples);

}  // namespace lhmp::nemo
