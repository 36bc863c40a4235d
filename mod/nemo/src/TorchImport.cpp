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
  }
  return e;
}

std::string configHint(const NetworkConfig& c) {
  return "network.time_encoding = " + toString(c.time_encoding) +
         (c.usesFilm() ? std::string(", network.layer_norm = ") + (c.layer_norm ? "true" : "false")
                       : std::string());
}

std::string settingFor(OfficialModel m) {
  switch (m) {
    case OfficialModel::kSirenHybrid:
      return "network.time_encoding: siren, network.layer_norm: false";
    case OfficialModel::kSirenHybridV2:
      return "network.time_encoding: siren, network.layer_norm: true";
    case OfficialModel::kTimeGrid:
      return "network.time_encoding: grid";
    case OfficialModel::kFourier:
      return "network.time_encoding: fourier";
  }
  return "";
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
  }
  return OfficialModel::kSirenHybrid;
}

std::optional<OfficialModel> guessOfficialModel(const TensorFile& t) {
  if (!t.find("feature_grid")) return std::nullopt;
  if (t.find("xy_net.0.weight")) {
    if (t.find("xy_net.3.weight") || t.find("net.3.weight")) return OfficialModel::kSirenHybridV2;
    return OfficialModel::kSirenHybrid;
  }
  if (t.find("net.0.weight") && t.find("net.4.weight"))
    return t.find("time_grid") ? OfficialModel::kTimeGrid : OfficialModel::kFourier;
  return std::nullopt;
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
    const auto guess = guessOfficialModel(tensors);
    const NamedTensor* head = tensors.find("head.weight");
    if (c.usesFilm() && !tensors.find("film.0.weight") && head && head->shape.size() == 2 &&
        head->shape[1] > c.spatial_out)
      msg += "\n  no FiLM layer and a head over " + std::to_string(head->shape[1]) +
             " features: the hybrid model's mode = \"concat\" (head on [h_xy, h_t]), which lhmp "
             "cannot represent (its SIREN models fuse time by FiLM only)";
    else if (guess && *guess != model)
      msg += "\n  the keys are those of " + toString(*guess) + ": set " + settingFor(*guess);
    throw InvalidArgument(msg);
  }
  m.training_config_yaml = toYaml(config);
  Json info{{"imported_from", source},
            {"official_model", toString(model)},
            {"state_dict_container", tensors.container}};
  m.info_json = info.dump();
  m.validate();
  return m;
}

}  // namespace lhmp::nemo
