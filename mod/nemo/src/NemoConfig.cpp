#include "lhmp/nemo/NemoConfig.hpp"

#include <cmath>

#include "lhmp/io/ConfigBinding.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/Format.hpp"
#include "lhmp/mod/Validate.hpp"
#include "lhmp/nemo/Loss.hpp"

namespace lhmp::nemo {
namespace {

const io::Choices<TimeEncoding> kTimeEncodings = {{"siren", TimeEncoding::kSiren},
                                                  {"grid", TimeEncoding::kGrid},
                                                  {"fourier", TimeEncoding::kFourier},
                                                  {"none", TimeEncoding::kNone}};
const io::Choices<GridIndex> kGridIndexes = {{"centered", GridIndex::kCentered},
                                             {"unit", GridIndex::kUnit}};
const io::Choices<TimeMode> kTimeModes = {
    {"day", TimeMode::kDay}, {"linear", TimeMode::kLinear}, {"static", TimeMode::kStatic}};
const io::Choices<SplitMode> kSplitModes = {{"person", SplitMode::kPerson},
                                            {"row", SplitMode::kRow},
                                            {"time_blocks", SplitMode::kTimeBlocks}};
const io::Choices<LrSchedule> kLrSchedules = {{"constant", LrSchedule::kConstant},
                                              {"cosine", LrSchedule::kCosine}};

}  // namespace

TimeEncoding parseTimeEncoding(const std::string& name) {
  return io::parseChoice(kTimeEncodings, name, "network.time_encoding");
}
std::string toString(TimeEncoding e) { return io::choiceName(kTimeEncodings, e); }

GridIndex parseGridIndex(const std::string& name) {
  return io::parseChoice(kGridIndexes, name, "network.grid_index");
}
std::string toString(GridIndex g) { return io::choiceName(kGridIndexes, g); }

TimeMode parseTimeMode(const std::string& name) {
  return io::parseChoice(kTimeModes, name, "normalization.time_mode");
}
std::string toString(TimeMode m) { return io::choiceName(kTimeModes, m); }

SplitMode parseSplitMode(const std::string& name) {
  return io::parseChoice(kSplitModes, name, "training.split");
}
std::string toString(SplitMode m) { return io::choiceName(kSplitModes, m); }
const io::Choices<LrSchedule>& lrScheduleChoices() { return kLrSchedules; }
LrSchedule parseLrSchedule(const std::string& name) {
  return io::parseChoice(kLrSchedules, name, "training.lr_schedule");
}
std::string toString(LrSchedule s) { return io::choiceName(kLrSchedules, s); }

const io::Fields<NetworkConfig>& NetworkConfig::fields() {
  using O = NetworkConfig;
  static const auto f =
      io::Fields<O>("network")
          .field("grid_height", &O::grid_height, "H: feature-grid rows (y)", Rule::closed(2, 4096))
          .field("grid_width", &O::grid_width, "W: feature-grid columns (x)", Rule::closed(2, 4096))
          .field("grid_features", &O::grid_features, "C: features per grid cell",
                 Rule::closed(1, 1024))
          .field("spatial_hidden", &O::spatial_hidden, "spatial MLP hidden width",
                 Rule::closed(1, 4096))
          .field("spatial_out", &O::spatial_out, "spatial MLP output (FiLM) width",
                 Rule::closed(1, 4096))
          .choice("time_encoding", &O::time_encoding,
                  "siren (FiLM, the main model), grid or fourier (concatenated), none (a static "
                  "map: no time input; needs normalization.time_mode: static)",
                  kTimeEncodings)
          .field("siren_hidden", &O::siren_hidden, "first SIREN layer width", Rule::closed(1, 4096))
          .field("siren_omega_first", &O::siren_omega_first, "ω0 of the first SIREN layer",
                 Rule::openClosed(0, 1e4))
          .field("siren_omega_hidden", &O::siren_omega_hidden, "ω0 of the second SIREN layer",
                 Rule::openClosed(0, 1e4))
          .field("time_grid_bins", &O::time_grid_bins, "K of the time-grid ablation",
                 Rule::closed(2, 100000))
          .field("time_grid_features", &O::time_grid_features, "features per time-grid bin",
                 Rule::closed(1, 1024))
          .field("fourier_frequencies", &O::fourier_frequencies,
                 "F of the Fourier ablation (2F features)", Rule::closed(1, 20))
          .field("components", &O::components, "J: mixture components",
                 Rule::closed(1, kMaxComponents))
          .field("dropout", &O::dropout, "row dropout probability per site (0: off)",
                 Rule::closedOpen(0, 1))
          .field("layer_norm", &O::layer_norm, "LayerNorm after each spatial layer and SIREN")
          .choice("grid_index", &O::grid_index,
                  "feature-grid lookup: centered u = (x̂ + 1)/2·(W − 1) (default), or unit "
                  "u = x̂·(W − 1), the official MoDGMMFeatureModel's (for import-torch)",
                  kGridIndexes)
          .writtenIf([](const O& o) { return o.grid_index != GridIndex::kCentered; });
  return f;
}

void NetworkConfig::validate() const { fields().check(*this); }

const io::Fields<Normalization>& Normalization::fields() {
  using O = Normalization;
  static const auto f =
      io::Fields<O>("normalization")
          .tuple("bounds", {&O::x_min, &O::x_max, &O::y_min, &O::y_max},
                 "the area mapped to [-1, 1]² [m]", {"x_min", "x_max", "y_min", "y_max"})
          .choice("time_mode", &O::time_mode,
                  "day: τ = time of day; linear: τ over the training data's range; static: "
                  "τ = 0.5 (no time)",
                  kTimeModes)
          .field("utc_offset_s", &O::utc_offset_s, "day mode: added to t first [s]",
                 Rule::closed(-1e6, 1e6));
  return f;
}

namespace {
constexpr double kMinExtent_m = 1e-3;
}  // namespace

void Normalization::validate() const {
  const auto bounds = [&] {
    return "[" + formatNumber(x_min) + ", " + formatNumber(x_max) + ", " + formatNumber(y_min) +
           ", " + formatNumber(y_max) + "]";
  };
  if (!(std::isfinite(x_min) && std::isfinite(x_max) && x_max > x_min))
    throw InvalidArgument(
        validate::message("normalization.bounds", bounds(), "must be finite with x_max > x_min"));
  if (!(std::isfinite(y_min) && std::isfinite(y_max) && y_max > y_min))
    throw InvalidArgument(
        validate::message("normalization.bounds", bounds(), "must be finite with y_max > y_min"));
  // Below a millimetre every query falls outside the area (or the grid scale overflows).
  if (!(x_max - x_min >= kMinExtent_m && y_max - y_min >= kMinExtent_m))
    throw InvalidArgument(
        validate::message("normalization.bounds", bounds(), "each extent must be at least 1 mm"));
  fields().check(*this);
  if (time_mode == TimeMode::kLinear)
    validate::require(std::isfinite(t_min) && std::isfinite(t_max) && t_max > t_min &&
                          std::isfinite(t_max - t_min) && t_max - t_min >= 1e-3,
                      "normalization.t_max", t_max,
                      "linear time needs finite t_min < t_max, at least 1 ms apart");
}

void checkTimeInput(const NetworkConfig& network, const Normalization& normalization) {
  if (!network.hasTimeInput() && normalization.time_mode != TimeMode::kStatic)
    throw InvalidArgument(
        validate::message("normalization.time_mode", toString(normalization.time_mode),
                          "network.time_encoding = none has no time input: the map is static, set "
                          "normalization.time_mode: static"));
}

double Normalization::tau(double t_s) const {
  if (time_mode == TimeMode::kStatic) return 0.5;
  if (time_mode == TimeMode::kDay) {
    double d = std::fmod(t_s + utc_offset_s, 86400.0);
    if (d < 0) d += 86400.0;
    return d / 86400.0;
  }
  return (t_s - t_min) / (t_max - t_min);
}

const io::Fields<TrainOptions>& TrainOptions::fields() {
  using O = TrainOptions;
  static const auto f =
      io::Fields<O>("training")
          .field("epochs", &O::epochs, "passes over the training split", Rule::closed(0, 1e6))
          .field("batch_size", &O::batch_size, "samples per Adam step", Rule::closed(1, 1 << 20))
          .field("learning_rate", &O::learning_rate, "Adam step size", Rule::openClosed(0, 1))
          .field("beta1", &O::beta1, "Adam β1", Rule::closedOpen(0, 1))
          .field("beta2", &O::beta2, "Adam β2", Rule::closedOpen(0, 1))
          .field("epsilon", &O::epsilon, "Adam ε", Rule::positive())
          .field("validation_fraction", &O::validation_fraction,
                 "held out for validation (persons or rows)", Rule::closedOpen(0, 1))
          .choice("split", &O::split,
                  "person: whole persons held out; row: rows (published code); time_blocks: "
                  "whole time blocks",
                  kSplitModes)
          .field("block_s", &O::block_s,
                 "time_blocks: block length [s], block = floor(t / block_s)",
                 Rule::closed(1e-3, 1e12))
          .field("block_modulus", &O::block_modulus,
                 "time_blocks: validation = blocks with index mod this = this − 1",
                 Rule::closed(2, 1000000))
          .field("weight_decay", &O::weight_decay, "decoupled weight decay (AdamW; 0: off)",
                 Rule::nonNegative())
          .field("grid_smoothness", &O::grid_smoothness,
                 "λ of the Laplacian penalty on the feature grid (0: off)", Rule::nonNegative())
          .field("patience", &O::patience,
                 "stop after this many epochs without a better validation NLL (0: off)",
                 Rule::closed(0, 1000000))
          .choice("lr_schedule", &O::lr_schedule,
                  "constant: the published fixed rate; cosine: half a cosine down to "
                  "lr_min_fraction × learning_rate over the planned epochs",
                  kLrSchedules)
          .writtenIf([](const O& o) { return o.lr_schedule != LrSchedule::kConstant; })
          .field("lr_min_fraction", &O::lr_min_fraction,
                 "cosine: the final rate as a fraction of learning_rate", Rule::closed(0, 1))
          .writtenIf([](const O& o) { return o.lr_schedule != LrSchedule::kConstant; })
          .field("ema_decay", &O::ema_decay,
                 "parameter averaging: validation, best epoch and model use an exponential "
                 "moving average of the parameters with this decay per step (0: off)",
                 Rule::closedOpen(0, 1))
          .writtenIf([](const O& o) { return o.ema_decay > 0; })
          .field("seed", &O::seed, "initialisation, split and shuffling seed")
          .field("threads", &O::threads, "0 = all cores; deterministic per seed and thread count",
                 Rule::closed(0, 256))
          .field("data_parallel_workers", &O::data_parallel_workers,
                 "micro-batches of batch_size per Adam step, gradients averaged (1: off; "
                 "docs/scaling.md)",
                 Rule::closed(1, 4096))
          .writtenIf([](const O& o) { return o.data_parallel_workers != 1; })
          .field("ensemble_members", &O::ensemble_members,
                 "seed ensemble: members trained with seeds seed, seed + 1, ...; the map is the "
                 "equal-weight mixture of their mixtures (1: one network)",
                 Rule::closed(1, 64))
          .writtenIf([](const O& o) { return o.ensemble_members != 1; });
  return f;
}

void TrainOptions::validate() const { fields().check(*this); }

const io::Fields<NemoConfig>& NemoConfig::fields() {
  using O = NemoConfig;
  static const auto f = io::Fields<O>("")
                            .section(&O::network, NetworkConfig::fields())
                            .section(&O::normalization, Normalization::fields())
                            .section(&O::training, TrainOptions::fields());
  return f;
}

}  // namespace lhmp::nemo
