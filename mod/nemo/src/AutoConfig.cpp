#include "lhmp/nemo/AutoConfig.hpp"

#include <algorithm>
#include <cmath>

#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/Format.hpp"

namespace lhmp::nemo {
namespace {

// Grid: about this many training samples per cell, cells no smaller than kMinCell_m, and
// kMinGrid..kMaxGrid cells per axis (64: the published ATC grid; the paper finds 16–64 equal).
constexpr double kSamplesPerCell = 20.0;
constexpr double kMinCell_m = 0.5;
constexpr int kMinGrid = 8, kMaxGrid = 64;

std::string num(double v) { return formatNumber(v); }

}  // namespace

AutoConfig autoConfig(const std::vector<VelocitySample>& samples) {
  if (samples.empty()) throw InvalidArgument("train: no training samples to derive a config from");
  double x0 = samples.front().x_m, x1 = x0, y0 = samples.front().y_m, y1 = y0;
  double t0 = samples.front().t_s, t1 = t0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const auto& s = samples[i];
    if (!std::isfinite(s.x_m) || !std::isfinite(s.y_m) || !std::isfinite(s.t_s))
      throw InvalidArgument("training sample " + std::to_string(i) + " is not finite");
    x0 = std::min(x0, s.x_m), x1 = std::max(x1, s.x_m);
    y0 = std::min(y0, s.y_m), y1 = std::max(y1, s.y_m);
    t0 = std::min(t0, s.t_s), t1 = std::max(t1, s.t_s);
  }
  AutoConfig a;
  NemoConfig& c = a.config;
  Normalization& nz = c.normalization;
  // Bounds: the extent plus 5 % of it (at least 1 m) on every side.
  const double mx = std::max(1.0, 0.05 * (x1 - x0)), my = std::max(1.0, 0.05 * (y1 - y0));
  nz.x_min = std::floor(x0 - mx), nz.x_max = std::ceil(x1 + mx);
  nz.y_min = std::floor(y0 - my), nz.y_max = std::ceil(y1 + my);
  a.choices.push_back("normalization.bounds = [" + num(nz.x_min) + ", " + num(nz.x_max) + ", " +
                      num(nz.y_min) + ", " + num(nz.y_max) +
                      "]: the data extent plus 5 % (at least 1 m) on each side");

  // Time: several hours → time of day, centred so that no midnight wrap falls inside a recording
  // shorter than a day; shorter recordings → one static map (a time branch over a few minutes
  // learns who walked when and does not carry over to new minutes; docs/results/nemo.md).
  const double span = t1 - t0;
  if (span >= kAutoDayModeMinSpanS) {
    nz.time_mode = TimeMode::kDay;
    const double mid = std::fmod(0.5 * (t0 + t1), 86400.0);
    double off = 43200.0 - (mid < 0 ? mid + 86400.0 : mid);
    nz.utc_offset_s = std::round(off);
    a.choices.push_back("normalization.time_mode = day, utc_offset_s = " + num(nz.utc_offset_s) +
                        ": the recording spans " + num(std::round(span / 360.0) / 10.0) +
                        " h (>= " + num(kAutoDayModeMinSpanS / 3600.0) +
                        " h); its middle is at τ = 0.5");
  } else {
    nz.time_mode = TimeMode::kStatic;
    a.choices.push_back("normalization.time_mode = static: the recording spans " +
                        num(std::round(span)) + " s (< " + num(kAutoDayModeMinSpanS / 3600.0) +
                        " h), too short for a time-conditioned map");
  }

  // Grid from the area and the sample count.
  const double w = nz.x_max - nz.x_min, h = nz.y_max - nz.y_min;
  const double cell = std::max(
      kMinCell_m, std::sqrt(w * h * kSamplesPerCell / static_cast<double>(samples.size())));
  auto cells = [&](double len) {
    return std::clamp(static_cast<int>(std::lround(len / cell)) + 1, kMinGrid, kMaxGrid);
  };
  c.network.grid_width = cells(w);
  c.network.grid_height = cells(h);
  a.choices.push_back("network.grid = " + std::to_string(c.network.grid_height) + " x " +
                      std::to_string(c.network.grid_width) + ": cells of about " +
                      num(std::round(cell * 100.0) / 100.0) + " m (about " + num(kSamplesPerCell) +
                      " samples per cell, " + std::to_string(kMinGrid) + ".." +
                      std::to_string(kMaxGrid) + " cells per axis)");

  // Regularisation chosen on validation data (docs/results/nemo.md, "Regularisation sweep" for
  // ATC-size recordings, "Training and building without a config" for short ones).
  if (nz.time_mode == TimeMode::kStatic) {
    c.network.dropout = kAutoStaticDropout;
    c.network.layer_norm = true;
    c.training.grid_smoothness = kAutoStaticGridSmoothness;
    a.choices.push_back(
        "network.dropout = " + num(kAutoStaticDropout) +
        ", layer_norm = true, training.grid_smoothness = " + num(kAutoStaticGridSmoothness) +
        ": chosen on validation persons of eight ETH/UCY scenes "
        "(experiments/nemo_noconfig_sweep.py)");
    const double n = static_cast<double>(samples.size());
    c.training.weight_decay = std::clamp(kAutoStaticWeightDecaySamples / n,
                                         kAutoStaticWeightDecayMin, kAutoStaticWeightDecayMax);
    a.choices.push_back(
        "training.weight_decay = " + num(std::round(c.training.weight_decay * 1000.0) / 1000.0) +
        ": " + num(kAutoStaticWeightDecaySamples) + " / " + std::to_string(samples.size()) +
        " samples, within [" + num(kAutoStaticWeightDecayMin) + ", " +
        num(kAutoStaticWeightDecayMax) +
        "] (fewer samples, stronger decay; chosen on validation persons)");
    c.training.patience = kAutoStaticPatience;
    a.choices.push_back("training.patience = " + std::to_string(kAutoStaticPatience) +
                        ": no early stopping, every epoch runs (stopping on the noisy validation "
                        "NLL of a short recording stopped too early); the best-validation model "
                        "is kept");
    c.training.ema_decay = kAutoStaticEmaDecay;
    a.choices.push_back("training.ema_decay = " + num(kAutoStaticEmaDecay) +
                        ": parameter averaging (an exponential moving average of the weights, "
                        "validated and kept; chosen on validation persons)");
    c.training.ensemble_members = kAutoStaticEnsembleMembers;
    a.choices.push_back(
        "training.ensemble_members = " + std::to_string(kAutoStaticEnsembleMembers) +
        ": a seed ensemble (seeds training.seed to training.seed + " +
        std::to_string(kAutoStaticEnsembleMembers - 1) +
        ", each its own validation persons), the map is the mixture of their mixtures (one "
        "network's kept epoch and start vary more than the settings do; chosen on validation "
        "persons)");
    c.training.split = SplitMode::kPerson;
    a.choices.push_back("training.split = person: 10 % of the persons validate");
  } else {
    c.training.patience = kAutoDayPatience;
    a.choices.push_back("training.patience = " + std::to_string(kAutoDayPatience) +
                        ": stop after " + std::to_string(kAutoDayPatience) +
                        " epochs without a better validation NLL (the best epoch is kept either "
                        "way)");
    c.training.split = SplitMode::kTimeBlocks;
    c.training.block_s = 600.0;
    c.training.block_modulus = 10;
    c.training.weight_decay = 0.01;
    a.choices.push_back(
        "training.weight_decay = 0.01: chosen on ATC validation persons "
        "(configs/atc/nemo.yaml)");
    a.choices.push_back(
        "training.split = time_blocks (block_s = 600, block_modulus = 10): every 10th "
        "10-minute block validates, so validation sees unseen times");
  }
  c.validate();
  return a;
}

}  // namespace lhmp::nemo
