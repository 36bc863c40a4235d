// Importing the official NeMo PyTorch models (TorchImport.hpp; docs/import-torch.md).

#include "lhmp/nemo/TorchImport.hpp"

#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/Format.hpp"
#include "lhmp/nemo/NemoYaml.hpp"
#include "lhmp/nemo/Network.hpp"

namespace lhmp::nemo {
namespace {

using Json = nlohmann::json;

std::string shapeText(const std::vector<std::int64_t>& s) {
  std::string out = "[";
  for (std::size_t i = 0; i < s.size(); ++i) out += (i ? ", " : "") + std::to_string(s[i]);
  return out + "]";
}

std::string labelsText(const std::vector<std::string>& l) {
  std::string out = "[";
  for (std::size_t i = 0; i < l.size(); ++i) out += (i ? ", " : "") + l[i];
  return out + "]";
}

// One tensor the config expects: its key, shape, what sets each size, and where it goes.
struct Expected {
  std::string key;
  std::vector<std::int64_t> shape;
  std::vector<std::string> labels;  // the config key (or expression) behind each size
  std::function<void(const std::vector<float>&, float*)> store;
};

// Linear weight [out, in] (row-major) into our column-major slot; torch_col maps our input column
// to the checkpoint's (identity when null).
std::function<void(const std::vector<float>&, float*)> weightInto(
    const LinearSlot& s, std::function<int(int)> torch_col = {}) {
  return [s, torch_col](const std::vector<float>& w, float* p) {
    for (int i = 0; i < s.in; ++i) {
      const int ti = torch_col ? torch_col(i) : i;
      for (int o = 0; o < s.out; ++o)
        p[s.w + static_cast<std::size_t>(i) * s.out + o] =
            w[static_cast<std::size_t>(o) * s.in + ti];
    }
  };
}

std::function<void(const std::vector<float>&, float*)> copyInto(std::size_t offset) {
  return [offset](const std::vector<float>& v, float* p) {
    std::copy(v.begin(), v.end(), p + offset);
  };
}

void addLinear(std::vector<Expected>& e, const std::string& prefix, const LinearSlot& s,
               const std::string& out_label, const std::string& in_label,
               std::function<int(int)> torch_col = {}) {
  e.push_back({prefix + ".weight", {s.out, s.in}, {out_label, in_label}, weightInto(s, torch_col)});
  e.push_back({prefix + ".bias", {s.out}, {out_label}, copyInto(s.b)});
}

void addNorm(std::vector<Expected>& e, const std::string& prefix, const NormSlot& s,
             const std::string& label) {
  e.push_back({prefix + ".weight", {s.n}, {label}, copyInto(s.g)});
  e.push_back({prefix + ".bias", {s.n}, {label}, copyInto(s.b)});
}

std::vector<Expected> expectedTensors(const NetworkConfig& c, const ParamLayout& L,
                                      OfficialModel model) {
  std::vector<Expected> e;
  e.push_back({"feature_grid",
               {c.grid_height, c.grid_width, c.grid_features},
               {"network.grid_height", "network.grid_width", "network.grid_features"},
               copyInto(L.grid)});
  const std::string hidden = "network.spatial_hidden", out = "network.spatial_out";
  const std::string head_out = "6 × network.components";
  switch (model) {
    case OfficialModel::kSirenHybrid:
    case OfficialModel::kSirenHybridV2: {
      const bool v2 = model == OfficialModel::kSirenHybridV2;
      // Hybrid: xy_net = [Linear, ReLU, Linear, ReLU]; v2: [Linear, Dropout1d, ReLU, LayerNorm]
      // × 2.
      addLinear(e, "xy_net.0", L.sp1, hidden, "2 + network.grid_features");
      if (v2) addNorm(e, "xy_net.3", L.ln1, hidden);
      addLinear(e, v2 ? "xy_net.4" : "xy_net.2", L.sp2, out, hidden);
      if (v2) addNorm(e, "xy_net.7", L.ln2, out);
      // SIREN: net = [SineLayer, SineLayer] (+ [Dropout1d, LayerNorm] in v2).
      addLinear(e, "net.0.linear", L.siren1, "network.siren_hidden", "1");
      addLinear(e, "net.1.linear", L.siren2, out, "network.siren_hidden");
      if (v2) addNorm(e, "net.3", L.ln_t, out);
      // FiLM: film = [Linear, Tanh] ([Linear, Dropout1d, Tanh] in v2); (γ, β) = split, γ first.
      addLinear(e, "film.0", L.film, "2 × network.spatial_out", out);
      addLinear(e, "head", L.head, head_out, out);
      break;
    }
    case OfficialModel::kTimeGrid:
    case OfficialModel::kFourier: {
      const bool grid = model == OfficialModel::kTimeGrid;
      const int C = c.grid_features, Ft = L.time_feature_dim, F = c.fourier_frequencies;
      if (grid)
        e.push_back({"time_grid",
                     {c.time_grid_bins, c.time_grid_features},
                     {"network.time_grid_bins", "network.time_grid_features"},
                     copyInto(L.time_grid)});
      // Official input [x̂, ŷ, τ, f_s (C), f_t (Ft)], Fourier f_t = [sin(2π2ⁿτ)…, cos(2π2ⁿτ)…];
      // ours [x̂, ŷ, τ, f_t, f_s] with Fourier f_t interleaved [sin, cos] per frequency.
      auto torch_col = [C, Ft, F, grid](int i) {
        if (i < 3) return i;
        if (i < 3 + Ft) {
          const int f = i - 3;
          const int tf = grid ? f : (f % 2 == 0 ? f / 2 : F + f / 2);
          return 3 + C + tf;
        }
        return 3 + (i - 3 - Ft);
      };
      const std::string in_label =
          grid ? "3 + network.grid_features + network.time_grid_features"
               : "3 + network.grid_features + 2 × network.fourier_frequencies";
      addLinear(e, "net.0", L.sp1, hidden, in_label, torch_col);
      addLinear(e, "net.2", L.sp2, out, hidden);
      addLinear(e, "net.4", L.head, head_out, out);
      break;
    }
    case OfficialModel::kFeature:
      // net = [Linear, Dropout, ReLU, LayerNorm] × 2 + [Linear]; input [x̂, ŷ, f_s] as ours.
      addLinear(e, "net.0", L.sp1, hidden, "2 + network.grid_features");
      addNorm(e, "net.3", L.ln1, hidden);
      addLinear(e, "net.4", L.sp2, out, hidden);
      addNorm(e, "net.7", L.ln2, out);
      addLinear(e, "net.8", L.head, head_out, out);
      break;
  }
  return e;
}

// The architecture switches each class fixes (beyond the sizes).
void setClass(NetworkConfig& c, OfficialModel m) {
  c.layer_norm = m == OfficialModel::kSirenHybridV2 || m == OfficialModel::kFeature;
  c.grid_index = m == OfficialModel::kFeature ? GridIndex::kUnit : GridIndex::kCentered;
  switch (m) {
    case OfficialModel::kSirenHybrid:
    case OfficialModel::kSirenHybridV2:
      c.time_encoding = TimeEncoding::kSiren;
      break;
    case OfficialModel::kTimeGrid:
      c.time_encoding = TimeEncoding::kGrid;
      break;
    case OfficialModel::kFourier:
      c.time_encoding = TimeEncoding::kFourier;
      break;
    case OfficialModel::kFeature:
      c.time_encoding = TimeEncoding::kNone;
      break;
  }
}

const std::vector<OfficialModel>& allModels() {
  static const std::vector<OfficialModel> all = {
      OfficialModel::kSirenHybrid, OfficialModel::kSirenHybridV2, OfficialModel::kTimeGrid,
      OfficialModel::kFourier, OfficialModel::kFeature};
  return all;
}

// Dimension d of tensor key, or -1 if it is absent or has another rank.
std::int64_t dim(const TensorFile& t, const std::string& key, std::size_t rank, std::size_t d) {
  const NamedTensor* x = t.find(key);
  return x && x->shape.size() == rank ? x->shape[d] : -1;
}

// The config of class m (sizes read from the tensors' shapes, everything else from base) whose
// expected tensors are exactly the state_dict's keys with exactly its shapes; nullopt if none.
std::optional<NetworkConfig> fittingConfig(const TensorFile& t, OfficialModel m,
                                           const NetworkConfig& base) {
  NetworkConfig c = base;
  setClass(c, m);
  const auto set = [](int& field, std::int64_t v) {
    if (v < 1 || v > (1 << 30)) return false;
    field = static_cast<int>(v);
    return true;
  };
  const auto setHead = [&](const std::string& key) {
    const std::int64_t n = dim(t, key, 2, 0);
    return n > 0 && n % 6 == 0 && set(c.components, n / 6) && set(c.spatial_out, dim(t, key, 2, 1));
  };
  bool ok = set(c.grid_height, dim(t, "feature_grid", 3, 0)) &&
            set(c.grid_width, dim(t, "feature_grid", 3, 1)) &&
            set(c.grid_features, dim(t, "feature_grid", 3, 2));
  switch (m) {
    case OfficialModel::kSirenHybrid:
    case OfficialModel::kSirenHybridV2:
      ok = ok && set(c.spatial_hidden, dim(t, "xy_net.0.weight", 2, 0)) && setHead("head.weight") &&
           set(c.siren_hidden, dim(t, "net.0.linear.weight", 2, 0));
      break;
    case OfficialModel::kTimeGrid:
      ok = ok && set(c.time_grid_bins, dim(t, "time_grid", 2, 0)) &&
           set(c.time_grid_features, dim(t, "time_grid", 2, 1));
      [[fallthrough]];
    case OfficialModel::kFourier:
      ok = ok && set(c.spatial_hidden, dim(t, "net.0.weight", 2, 0)) && setHead("net.4.weight");
      if (ok && m == OfficialModel::kFourier) {
        const std::int64_t f2 = dim(t, "net.0.weight", 2, 1) - 3 - c.grid_features;
        ok = f2 > 0 && f2 % 2 == 0 && set(c.fourier_frequencies, f2 / 2);
      }
      break;
    case OfficialModel::kFeature:
      ok = ok && set(c.spatial_hidden, dim(t, "net.0.weight", 2, 0)) && setHead("net.8.weight");
      break;
  }
  if (!ok) return std::nullopt;
  try {
    c.validate();
  } catch (const InvalidArgument&) {
    return std::nullopt;
  }
  const ParamLayout layout(c);
  const auto expected = expectedTensors(c, layout, m);
  if (expected.size() != t.tensors.size()) return std::nullopt;
  for (const auto& e : expected) {
    const NamedTensor* x = t.find(e.key);
    if (!x || x->shape != e.shape) return std::nullopt;
  }
  return c;
}

std::string boolText(bool b) { return b ? "true" : "false"; }

std::string configHint(const NetworkConfig& c) {
  std::string s = "network.time_encoding = " + toString(c.time_encoding) +
                  ", network.layer_norm = " + boolText(c.layer_norm);
  if (c.grid_index != GridIndex::kCentered) s += ", network.grid_index = " + toString(c.grid_index);
  return s;
}

// What to set for class m with the sizes of fit: its switches, then every size that differs
// from the given config.
std::string settingFor(OfficialModel m, const NetworkConfig& fit, const NetworkConfig& given,
                       const Normalization& given_norm) {
  std::string s = "network.time_encoding: " + toString(fit.time_encoding) +
                  ", network.layer_norm: " + boolText(fit.layer_norm);
  if (fit.grid_index != GridIndex::kCentered || given.grid_index != GridIndex::kCentered)
    s += ", network.grid_index: " + toString(fit.grid_index);
  const auto size = [&](const char* key, int NetworkConfig::*f) {
    if (fit.*f != given.*f) s += std::string(", network.") + key + ": " + std::to_string(fit.*f);
  };
  size("grid_height", &NetworkConfig::grid_height);
  size("grid_width", &NetworkConfig::grid_width);
  size("grid_features", &NetworkConfig::grid_features);
  size("spatial_hidden", &NetworkConfig::spatial_hidden);
  size("spatial_out", &NetworkConfig::spatial_out);
  size("components", &NetworkConfig::components);
  if (fit.usesFilm()) size("siren_hidden", &NetworkConfig::siren_hidden);
  if (m == OfficialModel::kTimeGrid) {
    size("time_grid_bins", &NetworkConfig::time_grid_bins);
    size("time_grid_features", &NetworkConfig::time_grid_features);
  }
  if (m == OfficialModel::kFourier)
    size("fourier_frequencies", &NetworkConfig::fourier_frequencies);
  if (!fit.hasTimeInput() && given_norm.time_mode != TimeMode::kStatic)
    s += ", normalization.time_mode: static";
  if (fit.hasTimeInput() && given_norm.time_mode == TimeMode::kStatic)
    s += ", normalization.time_mode: day (or linear: the time base it was trained with)";
  return s;
}

}  // namespace

const NamedTensor* TensorFile::find(const std::string& name) const {
  for (const auto& t : tensors)
    if (t.name == name) return &t;
  return nullptr;
}

TensorFile readTensorFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path + ": cannot open tensor file");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string s = ss.str();
  const std::string where = path + ": ";
  if (s.size() < 16 || std::memcmp(s.data(), kTensorFileMagic, 8) != 0)
    throw ParseError(where + "not an lhmp tensor file (missing the 'LHMPTNSR' magic)");
  std::uint64_t hlen = 0;
  std::memcpy(&hlen, s.data() + 8, 8);
  if (hlen > s.size() - 16) throw ParseError(where + "tensor header length out of range");
  const std::size_t payload0 = 16 + hlen, payload = s.size() - payload0;
  TensorFile f;
  try {
    const Json h = Json::parse(s.substr(16, hlen));
    if (h.at("format").get<std::string>() != "lhmp-tensors")
      throw ParseError(where + "header format is not 'lhmp-tensors'");
    if (h.at("version").get<int>() != 1)
      throw ParseError(where + "tensor file version " + h.at("version").dump() +
                       "; this build reads version 1");
    f.container = h.value("container", "");
    for (const auto& t : h.at("tensors")) {
      NamedTensor nt;
      nt.name = t.at("name").get<std::string>();
      nt.dtype = t.value("dtype", "float32");
      nt.shape = t.at("shape").get<std::vector<std::int64_t>>();
      const auto count = t.at("count").get<std::uint64_t>();
      const auto offset = t.at("offset").get<std::uint64_t>();
      std::uint64_t prod = 1;
      for (auto d : nt.shape) {
        if (d < 0) throw ParseError(where + "tensor '" + nt.name + "' has a negative size");
        if (__builtin_mul_overflow(prod, static_cast<std::uint64_t>(d), &prod))
          throw ParseError(where + "tensor '" + nt.name + "' has shape " + shapeText(nt.shape) +
                           ", more values than 64 bits count");
      }
      if (prod != count)
        throw ParseError(where + "tensor '" + nt.name + "' has shape " + shapeText(nt.shape) +
                         " but " + std::to_string(count) + " values");
      if (offset > payload || count > (payload - offset) / 4)  // count * 4 could wrap
        throw ParseError(where + "tensor '" + nt.name + "' lies outside the payload");
      nt.values.resize(count);
      if (count) std::memcpy(nt.values.data(), s.data() + payload0 + offset, count * 4);
      f.tensors.push_back(std::move(nt));
    }
  } catch (const Json::exception& e) {
    throw ParseError(where + "malformed tensor header: " + e.what());
  }
  return f;
}

std::string toString(OfficialModel m) {
  switch (m) {
    case OfficialModel::kSirenHybrid:
      return "MoDGMMSirenHybridModel";
    case OfficialModel::kSirenHybridV2:
      return "MoDGMMSirenHybridModel_v2";
    case OfficialModel::kTimeGrid:
      return "MoDGMMFeatureTimeModel";
    case OfficialModel::kFourier:
      return "MoDGMMFeatureFFModel";
    case OfficialModel::kFeature:
      return "MoDGMMFeatureModel";
  }
  return "?";
}

OfficialModel officialModelFor(const NetworkConfig& c) {
  switch (c.time_encoding) {
    case TimeEncoding::kSiren:
      return c.layer_norm ? OfficialModel::kSirenHybridV2 : OfficialModel::kSirenHybrid;
    case TimeEncoding::kGrid:
      return OfficialModel::kTimeGrid;
    case TimeEncoding::kFourier:
      return OfficialModel::kFourier;
    case TimeEncoding::kNone:
      return OfficialModel::kFeature;
  }
  return OfficialModel::kSirenHybrid;
}

std::vector<OfficialFit> fittingOfficialModels(const TensorFile& t, const NetworkConfig& base) {
  std::vector<OfficialFit> fits;
  for (OfficialModel m : allModels())
    if (auto c = fittingConfig(t, m, base)) fits.push_back({m, *c});
  return fits;
}

std::optional<OfficialModel> guessOfficialModel(const TensorFile& t) {
  const auto fits = fittingOfficialModels(t, NetworkConfig{});
  if (fits.empty()) return std::nullopt;
  return fits.front().model;
}

NemoModel importOfficialStateDict(const TensorFile& tensors, const NemoConfig& config,
                                  const std::string& source) {
  const std::string where = source + ": ";
  config.network.validate();
  config.normalization.validate();
  const NetworkConfig& c = config.network;
  const OfficialModel model = officialModelFor(c);
  if (c.usesFilm() && (c.siren_omega_first != 30.0 || c.siren_omega_hidden != 1.0))
    throw InvalidArgument(where +
                          "network.siren_omega_first = " + formatNumber(c.siren_omega_first) +
                          ", network.siren_omega_hidden = " + formatNumber(c.siren_omega_hidden) +
                          "; " + toString(model) +
                          " hard-codes ω0 = 30 and 1 (a state_dict does not store them), so the "
                          "config must say 30 and 1");
  // The switches a class fixes that the key and shape check cannot see (a layout with slots the
  // checkpoint has no keys for is caught there; these would be silently wrong).
  NetworkConfig need = c;
  setClass(need, model);
  if (need.layer_norm != c.layer_norm || need.grid_index != c.grid_index)
    throw InvalidArgument(
        where + configHint(c) + "; " + toString(model) + " needs network.layer_norm: " +
        boolText(need.layer_norm) + ", network.grid_index: " + toString(need.grid_index) +
        (model == OfficialModel::kFeature
             ? " (it indexes its grid as x̂ · (W − 1) and has a LayerNorm after both layers)"
         : model == OfficialModel::kSirenHybrid || model == OfficialModel::kSirenHybridV2
             ? " (its grid is indexed as (x̂ + 1)/2 · (W − 1))"
             : " (it has no LayerNorm; its grid is indexed as (x̂ + 1)/2 · (W − 1))"));
  checkTimeInput(c, config.normalization);
  const ParamLayout layout(c);
  const auto expected = expectedTensors(c, layout, model);

  std::vector<std::string> problems;
  std::set<std::string> wanted;
  for (const auto& e : expected) wanted.insert(e.key);
  NemoModel m;
  m.network = c;
  m.normalization = config.normalization;
  m.params.assign(layout.total, 0.0f);
  for (const auto& e : expected) {
    const NamedTensor* t = tensors.find(e.key);
    if (!t) {
      problems.push_back("missing key '" + e.key + "' (expected shape " + shapeText(e.shape) +
                         " = " + labelsText(e.labels) + ")");
      continue;
    }
    if (t->shape != e.shape) {
      problems.push_back("key '" + e.key + "': expected shape " + shapeText(e.shape) + " = " +
                         labelsText(e.labels) + ", found " + shapeText(t->shape));
      continue;
    }
    for (std::size_t i = 0; i < t->values.size(); ++i)
      if (!std::isfinite(t->values[i])) {
        problems.push_back("key '" + e.key + "': value " + std::to_string(i) + " is not finite");
        break;
      }
    e.store(t->values, m.params.data());
  }
  for (const auto& t : tensors.tensors)
    if (!wanted.count(t.name))
      problems.push_back("unexpected key '" + t.name + "' (shape " + shapeText(t.shape) + ")");
  if (!problems.empty()) {
    std::string msg = where + "the state_dict does not fit " + toString(model) + " (the config's " +
                      configHint(c) + "):";
    for (const auto& p : problems) msg += "\n  " + p;
    const NamedTensor* head = tensors.find("head.weight");
    if (c.usesFilm() && !tensors.find("film.0.weight") && head && head->shape.size() == 2 &&
        head->shape[1] > c.spatial_out)
      msg += "\n  no FiLM layer and a head over " + std::to_string(head->shape[1]) +
             " features: the hybrid model's mode = \"concat\" (head on [h_xy, h_t]), which lhmp "
             "cannot represent (its SIREN models fuse time by FiLM only)";
    else
      // Only a class whose keys and shapes both fit exactly (with sizes read from the shapes).
      for (const auto& fit : fittingOfficialModels(tensors, c))
        msg += "\n  the keys and shapes are those of " + toString(fit.model) + ": set " +
               settingFor(fit.model, fit.network, c, config.normalization);
    throw InvalidArgument(msg);
  }
  m.training_config_yaml = toYaml(config);
  Json info{{"imported_from", source},
            {"official_model", toString(model)},
            {"state_dict_container", tensors.container}};
  m.info_json = info.dump(-1, ' ', false, Json::error_handler_t::replace);
  m.validate();
  return m;
}

}  // namespace lhmp::nemo
