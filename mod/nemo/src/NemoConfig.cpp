#include "lhmp/nemo/NemoConfig.hpp"

#include <cmath>
#include <sstream>

#include "lhmp/mod/Error.hpp"
#include "lhmp/nemo/Loss.hpp"

namespace lhmp::nemo {
namespace {

template <class V>
std::string str(V v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

template <class V>
void require(bool ok, const char* key, V value, const char* rule) {
  if (!ok) throw InvalidArgument(std::string(key) + " = " + str(value) + "; " + rule);
}

}  // namespace

TimeEncoding parseTimeEncoding(const std::string& name) {
  if (name == "siren") return TimeEncoding::kSiren;
  if (name == "grid") return TimeEncoding::kGrid;
  if (name == "fourier") return TimeEncoding::kFourier;
  throw InvalidArgument("unknown time encoding '" + name + "'; known: siren, grid, fourier");
}

std::string toString(TimeEncoding e) {
  switch (e) {
    case TimeEncoding::kSiren:
      return "siren";
    case TimeEncoding::kGrid:
      return "grid";
    case TimeEncoding::kFourier:
      return "fourier";
  }
  return "?";
}

TimeMode parseTimeMode(const std::string& name) {
  if (name == "day") return TimeMode::kDay;
  if (name == "linear") return TimeMode::kLinear;
  throw InvalidArgument("unknown time mode '" + name + "'; known: day, linear");
}

std::string toString(TimeMode m) { return m == TimeMode::kDay ? "day" : "linear"; }

SplitMode parseSplitMode(const std::string& name) {
  if (name == "person") return SplitMode::kPerson;
  if (name == "row") return SplitMode::kRow;
  throw InvalidArgument("unknown split '" + name + "'; known: person, row");
}

std::string toString(SplitMode m) { return m == SplitMode::kPerson ? "person" : "row"; }

void NetworkConfig::validate() const {
  require(grid_height >= 2 && grid_height <= 4096, "network.grid_height", grid_height,
          "must be in [2, 4096]");
  require(grid_width >= 2 && grid_width <= 4096, "network.grid_width", grid_width,
          "must be in [2, 4096]");
  require(grid_features >= 1 && grid_features <= 1024, "network.grid_features", grid_features,
          "must be in [1, 1024]");
  require(spatial_hidden >= 1 && spatial_hidden <= 4096, "network.spatial_hidden", spatial_hidden,
          "must be in [1, 4096]");
  require(spatial_out >= 1 && spatial_out <= 4096, "network.spatial_out", spatial_out,
          "must be in [1, 4096]");
  require(siren_hidden >= 1 && siren_hidden <= 4096, "network.siren_hidden", siren_hidden,
          "must be in [1, 4096]");
  require(std::isfinite(siren_omega_first) && siren_omega_first > 0, "network.siren_omega_first",
          siren_omega_first, "must be finite and > 0");
  require(std::isfinite(siren_omega_hidden) && siren_omega_hidden > 0, "network.siren_omega_hidden",
          siren_omega_hidden, "must be finite and > 0");
  require(time_grid_bins >= 2 && time_grid_bins <= 100000, "network.time_grid_bins", time_grid_bins,
          "must be in [2, 100000]");
  require(time_grid_features >= 1 && time_grid_features <= 1024, "network.time_grid_features",
          time_grid_features, "must be in [1, 1024]");
  require(fourier_frequencies >= 1 && fourier_frequencies <= 20, "network.fourier_frequencies",
          fourier_frequencies, "must be in [1, 20]");
  require(components >= 1 && components <= kMaxComponents, "network.components", components,
          "must be in [1, 16]");
  require(dropout >= 0.0 && dropout < 1.0, "network.dropout", dropout, "must be in [0, 1)");
}

void Normalization::validate() const {
  require(std::isfinite(x_min) && std::isfinite(x_max) && x_max > x_min, "normalization.x_max",
          x_max, "bounds must be finite with x_max > x_min");
  require(std::isfinite(y_min) && std::isfinite(y_max) && y_max > y_min, "normalization.y_max",
          y_max, "bounds must be finite with y_max > y_min");
  require(std::isfinite(utc_offset_s), "normalization.utc_offset_s", utc_offset_s,
          "must be finite");
  if (time_mode == TimeMode::kLinear)
    require(std::isfinite(t_min) && std::isfinite(t_max) && t_max > t_min, "normalization.t_max",
            t_max, "linear time needs finite t_min < t_max");
}

double Normalization::tau(double t_s) const {
  if (time_mode == TimeMode::kDay) {
    double d = std::fmod(t_s + utc_offset_s, 86400.0);
    if (d < 0) d += 86400.0;
    return d / 86400.0;
  }
  return (t_s - t_min) / (t_max - t_min);
}

void TrainOptions::validate() const {
  require(epochs >= 0 && epochs <= 1000000, "training.epochs", epochs, "must be in [0, 1e6]");
  require(batch_size >= 1 && batch_size <= 1 << 20, "training.batch_size", batch_size,
          "must be in [1, 1048576]");
  require(std::isfinite(learning_rate) && learning_rate > 0, "training.learning_rate",
          learning_rate, "must be finite and > 0");
  require(beta1 >= 0 && beta1 < 1, "training.beta1", beta1, "must be in [0, 1)");
  require(beta2 >= 0 && beta2 < 1, "training.beta2", beta2, "must be in [0, 1)");
  require(std::isfinite(epsilon) && epsilon > 0, "training.epsilon", epsilon,
          "must be finite and > 0");
  require(validation_fraction >= 0 && validation_fraction < 1, "training.validation_fraction",
          validation_fraction, "must be in [0, 1)");
  require(threads >= 0 && threads <= 256, "training.threads", threads, "must be in [0, 256]");
}

}  // namespace lhmp::nemo
