// The forecaster file (ForecasterFile.hpp) and the forecaster as a Predictor (Forecaster.hpp).

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <type_traits>

#include "ForecasterFile.hpp"
#include "lhmp/mod/AtomicFile.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/Format.hpp"
#include "lhmp/mod/Parallel.hpp"
#include "lhmp/nn/Mlp.hpp"
#include "lhmp/predictor/Forecaster.hpp"

namespace lhmp::predictor {
namespace {

using Json = nlohmann::json;
constexpr const char* kMagic = "lhmp-forecaster";
constexpr int kVersion = 1;

std::uint64_t fnv(const std::vector<float>& v) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  const auto* b = reinterpret_cast<const unsigned char*>(v.data());
  for (std::size_t i = 0; i < v.size() * sizeof(float); ++i) {
    h ^= b[i];
    h *= 0x100000001b3ull;
  }
  return h;
}

std::string hex(std::uint64_t h) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

Json headerJson(const ForecasterHeader& h) {
  Json j{{"kind", h.kind},
         {"dt_s", h.dt_s},
         {"observe_points", h.observe_points},
         {"horizon_steps", h.horizon_steps},
         {"bounds", {h.bounds.x_min, h.bounds.x_max, h.bounds.y_min, h.bounds.y_max}},
         {"time_mode", h.time_mode},
         {"widths", h.widths},
         {"map_type", h.map_type},
         {"map_hash", h.map_hash},
         {"modes", h.modes},
         {"map_times_s", h.map_times_s},
         {"map_zero", h.map_zero}};
  // Written for the non-default density only: a gaussian model's header (and its checkpoint's
  // fingerprint) stays the one of the builds before the field.
  if (h.mixture() && h.density != "gaussian") j["density"] = h.density;
  if (h.mixture() && h.point_head) j["point_head"] = true;
  if (h.mixture() && h.map_path != "cv") j["map_path"] = h.map_path;
  if (h.frame != "world") j["frame"] = h.frame;
  if (h.target != "last") j["target"] = h.target;
  if (h.position != "absolute") j["position"] = h.position;
  if (h.mixture() && h.map_radius_m != 1.0) j["map_radius_m"] = h.map_radius_m;
  return j;
}

void appendFloats(std::string& s, const std::vector<float>& v) {
  // Little-endian float32 (the build machines are little-endian; checked at load by the FNV).
  s.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(float));
}

std::string encode(const Json& meta, const std::vector<const std::vector<float>*>& blocks) {
  std::string s =
      std::string(kMagic) + "\nversion " + std::to_string(kVersion) + "\n" + meta.dump() + "\n";
  for (const auto* b : blocks) appendFloats(s, *b);
  return s;
}

struct RawFile {
  Json meta;
  std::string payload;
};

[[noreturn]] void bad(const std::string& path, int line, const std::string& what) {
  throw ParseError(path + ": line " + std::to_string(line) + ": " + what);
}

RawFile readRaw(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw IoError(path + ": cannot open the forecaster file");
  // The magic line before the rest (/dev/zero given as a model would be read to the memory
  // limit).
  const std::size_t magic_len = std::strlen(kMagic) + 1;
  std::string head(magic_len, '\0');
  f.read(head.data(), static_cast<std::streamsize>(magic_len));
  if (static_cast<std::size_t>(f.gcount()) != magic_len || head != std::string(kMagic) + "\n")
    bad(path, 1,
        "not an lhmp forecaster file (the first line must be '" + std::string(kMagic) + "')");
  std::stringstream ss;
  ss << head << f.rdbuf();
  const std::string all = ss.str();
  std::size_t pos = 0;
  auto line = [&](int no) {
    const std::size_t e = all.find('\n', pos);
    if (e == std::string::npos) bad(path, no, "truncated (the header ends early)");
    std::string l = all.substr(pos, e - pos);
    pos = e + 1;
    return l;
  };
  if (all.compare(0, std::strlen(kMagic) + 1, std::string(kMagic) + "\n") != 0)
    bad(path, 1,
        "not an lhmp forecaster file (the first line must be '" + std::string(kMagic) + "')");
  line(1);
  const std::string v = line(2);
  if (v != "version " + std::to_string(kVersion))
    bad(path, 2,
        "field 'version' = '" + v.substr(0, 40) + "'; this build reads version " +
            std::to_string(kVersion));
  RawFile r;
  const std::string js = line(3);
  try {
    r.meta = Json::parse(js);
  } catch (const std::exception&) {
    bad(path, 3, "the header is not valid JSON");
  }
  if (!r.meta.is_object()) bad(path, 3, "the header is not a JSON object");
  r.payload = all.substr(pos);
  return r;
}

// An integer field must be a JSON integer within T's range: nlohmann's get<int>() truncates 3.7
// to 3 and converts 1e30 with undefined behaviour (it read as -2147483648), and get<size_t>()
// wraps -1.
template <class T>
T integer(const Json& v, const std::string& what, const std::string& path) {
  if (!v.is_number_integer())
    bad(path, 3, "field '" + what + "' = " + v.dump() + "; must be an integer");
  const auto fits = [](std::int64_t i) {
    if constexpr (std::is_unsigned_v<T>)
      return i >= 0 && static_cast<std::uint64_t>(i) <= std::numeric_limits<T>::max();
    else
      return i >= std::numeric_limits<T>::min() && i <= std::numeric_limits<T>::max();
  };
  if (v.is_number_unsigned()
          ? v.get<std::uint64_t>() > static_cast<std::uint64_t>(std::numeric_limits<T>::max())
          : !fits(v.get<std::int64_t>()))
    bad(path, 3,
        "field '" + what + "' = " + v.dump() + "; must be in [" +
            std::to_string(std::numeric_limits<T>::min()) + ", " +
            std::to_string(std::numeric_limits<T>::max()) + "]");
  return v.is_number_unsigned() ? static_cast<T>(v.get<std::uint64_t>())
                                : static_cast<T>(v.get<std::int64_t>());
}

template <class T>
T field(const Json& j, const char* key, const std::string& path) {
  if (!j.contains(key)) bad(path, 3, "field '" + std::string(key) + "' is missing");
  const Json& v = j.at(key);
  if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
    return integer<T>(v, key, path);
  } else if constexpr (std::is_same_v<T, std::vector<int>>) {
    if (!v.is_array()) bad(path, 3, "field '" + std::string(key) + "' has the wrong type");
    std::vector<int> out;
    for (std::size_t i = 0; i < v.size(); ++i)
      out.push_back(integer<int>(v[i], std::string(key) + "[" + std::to_string(i) + "]", path));
    return out;
  } else {
    try {
      return v.get<T>();
    } catch (const std::exception&) {
      bad(path, 3, "field '" + std::string(key) + "' has the wrong type");
    }
  }
}

ForecasterHeader parseHeader(const Json& j, const std::string& path) {
  ForecasterHeader h;
  h.kind = field<std::string>(j, "kind", path);
  if (h.kind != "mlp" && h.kind != "mixture")
    bad(path, 3, "field 'kind' = '" + h.kind + "'; must be one of: mlp, mixture");
  if (h.mixture()) {
    h.modes = field<int>(j, "modes", path);
    h.map_times_s = field<std::vector<double>>(j, "map_times_s", path);
    h.map_zero = field<bool>(j, "map_zero", path);
    if (j.contains("density")) {
      h.density = field<std::string>(j, "density", path);
      if (h.density != "gaussian" && h.density != "laplace" && h.density != "correlated")
        bad(path, 3,
            "field 'density' = '" + h.density + "'; must be one of: gaussian, laplace, correlated");
    }
    if (j.contains("point_head")) h.point_head = field<bool>(j, "point_head", path);
    if (j.contains("map_radius_m")) {
      h.map_radius_m = field<double>(j, "map_radius_m", path);
      if (!(h.map_radius_m > 0 && h.map_radius_m <= 1e6))
        bad(path, 3,
            "field 'map_radius_m' = " + formatNumber(h.map_radius_m) + "; must be in (0, 1e6] m");
    }
    if (j.contains("map_path")) {
      h.map_path = field<std::string>(j, "map_path", path);
      if (h.map_path != "cv" && h.map_path != "flow")
        bad(path, 3, "field 'map_path' = '" + h.map_path + "'; must be one of: cv, flow");
    }
  } else if (j.contains("density")) {
    bad(path, 3, "field 'density': the map-free MLP (kind 'mlp') has no mode density");
  } else if (j.contains("point_head")) {
    bad(path, 3, "field 'point_head': the map-free MLP (kind 'mlp') is a point forecaster");
  } else if (j.contains("map_path")) {
    bad(path, 3, "field 'map_path': the map-free MLP (kind 'mlp') reads no map");
  }
  if (j.contains("frame")) {
    h.frame = field<std::string>(j, "frame", path);
    if (h.frame != "world" && h.frame != "heading")
      bad(path, 3, "field 'frame' = '" + h.frame + "'; must be one of: world, heading");
  }
  if (j.contains("target")) {
    h.target = field<std::string>(j, "target", path);
    if (h.target != "last" && h.target != "cv")
      bad(path, 3, "field 'target' = '" + h.target + "'; must be one of: last, cv");
  }
  if (j.contains("position")) {
    h.position = field<std::string>(j, "position", path);
    if (h.position != "absolute" && h.position != "none")
      bad(path, 3, "field 'position' = '" + h.position + "'; must be one of: absolute, none");
  }
  h.dt_s = field<double>(j, "dt_s", path);
  h.observe_points = field<int>(j, "observe_points", path);
  h.horizon_steps = field<int>(j, "horizon_steps", path);
  const auto b = field<std::vector<double>>(j, "bounds", path);
  if (b.size() != 4) bad(path, 3, "field 'bounds' must be [x_min, x_max, y_min, y_max]");
  h.bounds = Bounds{b[0], b[1], b[2], b[3]};
  h.time_mode = field<std::string>(j, "time_mode", path);
  if (h.time_mode != "day")
    bad(path, 3, "field 'time_mode' = '" + h.time_mode + "'; must be one of: day");
  h.widths = field<std::vector<int>>(j, "widths", path);
  h.map_type = field<std::string>(j, "map_type", path);
  h.map_hash = field<std::string>(j, "map_hash", path);
  try {
    checkForecasterHeader(h);
  } catch (const InvalidArgument& e) {
    const std::string what = e.what() + std::strlen("forecaster: ");  // "FIELD = …" or "FIELD …"
    const std::size_t space = what.find(' ');
    bad(path, 3, "field '" + what.substr(0, space) + "'" + what.substr(space));
  }
  return h;
}

std::vector<float> floats(const std::string& payload, std::size_t offset, std::size_t n) {
  std::vector<float> v(n);
  std::memcpy(v.data(), payload.data() + offset, n * sizeof(float));
  return v;
}

}  // namespace

void checkForecasterHeader(const ForecasterHeader& h) {
  const auto fail = [](const std::string& what) { throw InvalidArgument("forecaster: " + what); };
  if (!(h.dt_s >= kMinForecasterDt && h.dt_s <= kMaxForecasterDt))
    fail("dt_s = " + formatNumber(h.dt_s) + "; the grid step must be in [" +
         formatNumber(kMinForecasterDt) + ", " + formatNumber(kMaxForecasterDt) +
         "] s (predictor.dt_s)");
  if (h.observe_points < 2 || h.observe_points > 1000)
    fail("observe_points = " + std::to_string(h.observe_points) +
         "; must be in [2, 1000] (evaluation.observe_points)");
  if (h.horizon_steps < 1 || h.horizon_steps > 100000)
    fail("horizon_steps = " + std::to_string(h.horizon_steps) +
         "; must be in [1, 100000] (predictor.horizon_s / predictor.dt_s)");
  const Bounds& b = h.bounds;
  if (!std::isfinite(b.x_min) || !std::isfinite(b.x_max) || !std::isfinite(b.y_min) ||
      !std::isfinite(b.y_max) || !(b.x_max - b.x_min >= kMinForecasterExtent) ||
      !(b.y_max - b.y_min >= kMinForecasterExtent))
    fail("bounds = [" + formatNumber(b.x_min) + ", " + formatNumber(b.x_max) + ", " +
         formatNumber(b.y_min) + ", " + formatNumber(b.y_max) +
         "]; must be finite [x_min, x_max, y_min, y_max] with x_max - x_min and y_max - y_min at "
         "least " +
         formatNumber(kMinForecasterExtent) + " m (--scale-bounds)");
  if (h.mixture()) {
    if (h.modes < 1 || h.modes > 64)
      fail("modes = " + std::to_string(h.modes) + "; must be in [1, 64] (--modes)");
    if (h.map_times_s.empty() || h.map_times_s.size() > 64)
      fail("map_times_s holds " + std::to_string(h.map_times_s.size()) +
           " times; a mixture asks the map at 1 to 64 (--map-times)");
    double max_tau = 0;
    for (const double t : h.map_times_s) {
      if (!(t >= 0 && t <= 1e6))
        fail("map_times_s holds " + formatNumber(t) + "; every time must be in [0, 1e6] s " +
             "(--map-times)");
      max_tau = std::max(max_tau, t);
    }
    if (h.flow_path() && std::ceil(max_tau / h.dt_s - 1e-9) > 100000)
      fail("map_times_s holds " + formatNumber(max_tau) + " s; the flow path (map_path flow) " +
           "reaches it in grid steps of " + formatNumber(h.dt_s) + " s, at most 100000 of them " +
           "(--map-times)");
  }
  if (h.widths.size() < 2 || h.widths.size() > 66 || h.widths.front() != h.input_dim() ||
      h.widths.back() != h.output_dim())
    fail("widths must start with the input width " + std::to_string(h.input_dim()) +
         " and end with the output width " + std::to_string(h.output_dim()) +
         ", with at most 64 hidden layers");
  for (std::size_t l = 0; l < h.widths.size(); ++l)
    if (h.widths[l] < 1 || h.widths[l] > kMaxForecasterWidth)
      fail("widths holds " + std::to_string(h.widths[l]) + " units in layer " + std::to_string(l) +
           "; every layer must have 1 to " + std::to_string(kMaxForecasterWidth) +
           (l + 1 == h.widths.size()
                ? std::string(" (the output: ") +
                      (h.mixture() ? std::to_string(h.modes) + " modes × " : std::string()) +
                      std::to_string(h.horizon_steps) +
                      " steps; fewer --modes, a shorter horizon or a longer predictor.dt_s)"
                : std::string()));
}

int forecasterHorizonSteps(double dt_s, double horizon_s) {
  const double n = std::round(horizon_s / dt_s);
  if (!(n >= 1) || std::abs(n * dt_s - horizon_s) > 1e-6 * std::max(1.0, horizon_s))
    throw InvalidArgument("predictor.horizon_s = " + formatNumber(horizon_s) +
                          "; must be a whole number of predictor.dt_s = " + formatNumber(dt_s) +
                          " (a forecaster predicts the steps of its grid)");
  return n > 1e9 ? 1000000000 : static_cast<int>(n);  // beyond any model: checkForecasterHeader
}

std::string windowsHash(const std::vector<float>& inputs, const std::vector<float>& targets,
                        const std::vector<float>& mask) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (const auto* v : {&inputs, &targets, &mask}) {
    const auto* b = reinterpret_cast<const unsigned char*>(v->data());
    for (std::size_t i = 0; i < v->size() * sizeof(float); ++i) {
      h ^= b[i];
      h *= 0x100000001b3ull;
    }
  }
  return hex(h);
}

std::string trainingFingerprint(const ForecasterHeader& header, const ForecasterTraining& t,
                                std::size_t windows, const std::string& windows_hash) {
  Json j = headerJson(header);
  j["training"] = {{"hidden_width", t.hidden_width},
                   {"hidden_layers", t.hidden_layers},
                   {"batch_size", t.batch_size},
                   {"learning_rate", t.learning_rate},
                   {"beta1", t.beta1},
                   {"beta2", t.beta2},
                   {"epsilon", t.epsilon},
                   {"stride", t.window_stride_steps},
                   {"seed", t.seed},
                   {"threads", resolveThreads(t.threads)}};
  if (header.mixture()) j["training"]["mode_anchors"] = t.mode_anchors;
  if (t.lr_schedule != "constant") {  // constant: the fingerprint of the runs before the key
    j["training"]["lr_schedule"] = t.lr_schedule;
    j["training"]["epochs"] = trainingEpochs(t, windows);  // the schedule's length
  }
  if (t.weight_decay != 0.0) j["training"]["weight_decay"] = t.weight_decay;
  if (t.point_head_weight != kPointHeadWeight)
    j["training"]["point_head_weight"] = t.point_head_weight;
  j["windows"] = windows;
  if (!windows_hash.empty()) j["windows_fnv"] = windows_hash;
  return j.dump();
}

void saveForecaster(const ForecasterModel& model, const std::string& path) {
  Json meta = headerJson(model.header);
  meta["file"] = "model";
  meta["params"] = model.params.size();
  meta["fnv"] = hex(fnv(model.params));
  writeAtomically(path, encode(meta, {&model.params}));
}

ForecasterModel loadForecaster(const std::string& path) {
  const RawFile r = readRaw(path);
  const std::string file = field<std::string>(r.meta, "file", path);
  if (file == "checkpoint")
    bad(path, 3,
        "field 'file' = 'checkpoint'; a training checkpoint is not a model (train to the end "
        "first)");
  if (file != "model")
    bad(path, 3, "field 'file' = '" + file + "'; must be one of: model, checkpoint");
  ForecasterModel m;
  m.header = parseHeader(r.meta, path);
  const nn::Mlp<float> net(m.header.widths);
  const auto count = field<std::size_t>(r.meta, "params", path);
  if (count != net.numParams())
    bad(path, 3,
        "field 'params' = " + std::to_string(count) + "; the widths need " +
            std::to_string(net.numParams()));
  if (r.payload.size() != count * sizeof(float))
    throw ParseError(path + ": the parameter block holds " + std::to_string(r.payload.size()) +
                     " bytes; the header announces " + std::to_string(count * sizeof(float)) +
                     " (truncated or padded file)");
  m.params = floats(r.payload, 0, count);
  if (hex(fnv(m.params)) != field<std::string>(r.meta, "fnv", path))
    throw ParseError(path +
                     ": the parameters do not match the header's checksum 'fnv' (corrupted "
                     "file)");
  for (const float p : m.params)
    if (!std::isfinite(p)) throw ParseError(path + ": a parameter is not finite");
  return m;
}

void saveForecasterCheckpoint(const ForecasterHeader& header, const ForecasterCheckpointState& st,
                              const std::string& path) {
  Json meta = headerJson(header);
  meta["file"] = "checkpoint";
  meta["params"] = st.params.size();
  meta["epoch"] = st.epoch;
  meta["step"] = st.step;
  meta["fingerprint"] = st.fingerprint;
  std::vector<float> all = st.params;
  all.insert(all.end(), st.adam_m.begin(), st.adam_m.end());
  all.insert(all.end(), st.adam_v.begin(), st.adam_v.end());
  meta["fnv"] = hex(fnv(all));
  writeAtomically(path, encode(meta, {&all}));
}

ForecasterCheckpointState loadForecasterCheckpoint(const std::string& path) {
  const RawFile r = readRaw(path);
  if (field<std::string>(r.meta, "file", path) != "checkpoint")
    bad(path, 3, "field 'file' must be 'checkpoint' (not a training checkpoint)");
  ForecasterCheckpointState st;
  st.fingerprint = field<std::string>(r.meta, "fingerprint", path);
  st.epoch = field<int>(r.meta, "epoch", path);
  st.step = field<std::int64_t>(r.meta, "step", path);
  const auto P = field<std::size_t>(r.meta, "params", path);
  // P from the header's widths: a count of its own (2^62: 3 P · 4 bytes wraps to 0) would size
  // the parameter blocks before the payload could refuse it.
  const nn::Mlp<float> net(parseHeader(r.meta, path).widths);
  if (P != net.numParams())
    bad(path, 3,
        "field 'params' = " + std::to_string(P) + "; the widths need " +
            std::to_string(net.numParams()));
  if (r.payload.size() != 3 * P * sizeof(float))
    throw ParseError(path + ": truncated checkpoint (the parameter block is short)");
  const std::vector<float> all = floats(r.payload, 0, 3 * P);
  if (hex(fnv(all)) != field<std::string>(r.meta, "fnv", path))
    throw ParseError(path + ": the checkpoint does not match its checksum 'fnv' (corrupted file)");
  st.params.assign(all.begin(), all.begin() + P);
  st.adam_m.assign(all.begin() + P, all.begin() + 2 * P);
  st.adam_v.assign(all.begin() + 2 * P, all.end());
  return st;
}

std::string fileContentHash(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw IoError(path + ": cannot open the map to hash it");
  std::uint64_t h = 0xcbf29ce484222325ull;
  char buf[1 << 16];
  while (f) {
    f.read(buf, sizeof buf);
    for (std::streamsize i = 0; i < f.gcount(); ++i) {
      h ^= static_cast<unsigned char>(buf[i]);
      h *= 0x100000001b3ull;
    }
  }
  return hex(h);
}

ForecasterPredictor::ForecasterPredictor(std::shared_ptr<const ForecasterModel> model,
                                         std::shared_ptr<const MapOfDynamics> map, int rollouts,
                                         double spread_scale, double spread_exponent)
    : model_(std::move(model)), map_(std::move(map)), spread_scale_(spread_scale) {
  if (!model_) throw InvalidArgument("ForecasterPredictor: null model");
  const ForecasterHeader& h = model_->header;
  if (h.mixture() && !h.map_zero && !map_)
    throw InvalidArgument("the mixture forecaster needs its map (--map)");
  if (rollouts < 1) throw InvalidArgument("ForecasterPredictor: rollouts must be ≥ 1");
  if (!(spread_scale > 0.0 && spread_scale <= 100.0))
    throw InvalidArgument("forecaster.spread_scale = " + formatNumber(spread_scale) +
                          "; must be in (0, 100]");
  if (!(spread_exponent >= -1.0 && spread_exponent <= 1.0))
    throw InvalidArgument("forecaster.spread_exponent = " + formatNumber(spread_exponent) +
                          "; must be in [-1, 1]");
  if (spread_scale != 1.0 || spread_exponent != 0.0) {
    const int H = h.horizon_steps;
    step_scale_.resize(static_cast<std::size_t>(H));
    for (int i = 0; i < H; ++i)
      step_scale_[i] =
          spread_exponent == 0.0
              ? spread_scale
              : spread_scale * std::pow(static_cast<double>(i + 1) / H, -spread_exponent);
  }
  params_.assign(model_->params.begin(), model_->params.end());
  options_.dt_s = model_->header.dt_s;
  options_.horizon_s = model_->header.dt_s * model_->header.horizon_steps;
  options_.num_rollouts = h.mixture() ? rollouts : 1;
  options_.group_radius_m = 0.0;  // the forecaster reads its own window only
}

Prediction ForecasterPredictor::predict(const StartState&, Rng&) const {
  throw InvalidArgument(
      "the forecaster predicts from the observed window (predictObserved), not a start state");
}

Prediction ForecasterPredictor::predictObserved(const Observation& obs, Rng& rng) const {
  const ForecasterHeader& h = model_->header;
  if (static_cast<int>(obs.observed.size()) != h.observe_points)
    throw InvalidArgument("the forecaster needs " + std::to_string(h.observe_points) +
                          " observed points (evaluation.observe_points); got " +
                          std::to_string(obs.observed.size()));
  const nn::Mlp<float> net(h.widths);
  Eigen::MatrixXf x(h.input_dim(), 1);
  forecasterInput(h, obs.observed.data(), x.data());
  if (h.mixture())
    mapFeatures(h, map_.get(), obs.observed.data(), x.data() + 2 * h.observe_points + 2);
  nn::Mlp<float>::Workspace ws;
  const Eigen::MatrixXf& y = net.forward(params_.data(), x, ws);
  // Far outside anything the model was trained on (positions ~1e35 m from its bounds, steps of
  // 1e30 m) the float network overflows: refuse the window rather than forecast NaN.
  if (!x.allFinite() || !y.allFinite())
    throw InvalidArgument(
        "the forecaster's network gives no finite forecast for the window "
        "ending at (" +
        formatNumber(obs.observed.back().x_m) + ", " + formatNumber(obs.observed.back().y_m) +
        ") m, t = " + formatNumber(obs.observed.back().t_s) +
        " s: its inputs are far outside the model's range (bounds, steps)");
  Prediction p;
  p.start = obs.start;
  const TrajectoryPoint& last = obs.observed.back();
  // The model's offsets are in its frame (heading: rotated by −φ); R(φ) turns them back.
  const double phi = forecasterFrameAngle(h, obs.observed.data());
  const double c = std::cos(phi), sn = std::sin(phi);
  const auto toWorld = [c, sn](double ox, double oy) {
    return Eigen::Vector2d(c * ox - sn * oy, sn * ox + c * oy);
  };
  // target cv: the network's offsets are from the constant-velocity point of each step
  const Eigen::Vector2d cv = forecasterCvStep(h, obs.observed.data());
  if (h.mixture()) {
    const bool laplace = h.laplace(), correlated = h.correlated();
    auto f = std::make_shared<MixtureForecast>(
        decodeMixture(y.data(), h.modes, h.horizon_steps,
                      parseForecasterDensity(h.density, "density"), h.loadings_offset()));
    if (h.cv_target())
      for (auto& mode : f->means)
        for (std::size_t i = 0; i < mode.size(); ++i) mode[i] += static_cast<double>(i + 1) * cv;
    if (!step_scale_.empty()) {  // the correlated loadings alike: step i's covariance × scale²
      for (auto& mode : f->spreads)
        for (std::size_t i = 0; i < mode.size(); ++i) mode[i] *= step_scale_[i];
      for (auto& mode : f->loadings)
        for (std::size_t i = 0; i < mode.size(); ++i) mode[i] *= step_scale_[i];
    }
    std::discrete_distribution<int> pick(f->weights.begin(), f->weights.end());
    std::normal_distribution<double> n01(0.0, 1.0);
    std::exponential_distribution<double> e1(1.0);
    // A standard Laplace draw: the difference of two independent Exp(1) draws.
    const auto noise = [&] { return laplace ? e1(rng) - e1(rng) : n01(rng); };
    for (int r = 0; r < options_.num_rollouts; ++r) {
      const int k = pick(rng);
      Rollout ro;
      // correlated: the draw's shared latent offset a ~ N(0, I) (drawn before its steps)
      double ax = 0, ay = 0;
      if (correlated) {
        ax = n01(rng);
        ay = n01(rng);
      }
      for (int i = 0; i < h.horizon_steps; ++i) {
        Rollout::Point q;
        q.t_s = obs.start.t_s + (i + 1) * h.dt_s;
        const double s = f->spreads[k][i];
        double ox = f->means[k][i].x() + s * noise();
        double oy = f->means[k][i].y() + s * noise();
        if (correlated) {
          ox += f->loadings[k][i] * ax;
          oy += f->loadings[k][i] * ay;
        }
        const Eigen::Vector2d o = toWorld(ox, oy);
        q.x_m = last.x_m + o.x();
        q.y_m = last.y_m + o.y();
        ro.points.push_back(q);
      }
      p.rollouts.push_back(std::move(ro));
    }
    const std::size_t best = f->mostLikelyMode();
    const float* head = y.data() + 3 * h.horizon_steps * h.modes + h.modes;
    for (int i = 0; i < h.horizon_steps; ++i) {
      const Eigen::Vector2d o = h.point_head ? Eigen::Vector2d(head[2 * i], head[2 * i + 1]) +
                                                   static_cast<double>(i + 1) * cv
                                             : f->means[best][i];
      p.point.push_back(Eigen::Vector2d(last.x_m, last.y_m) + toWorld(o.x(), o.y()));
    }
    const Eigen::Vector2d origin(last.x_m, last.y_m);
    auto modes = std::make_shared<MixtureModes>();
    modes->weights = f->weights;
    modes->spreads = f->spreads;  // one step's marginal spread (correlated: √(b² + σ²))
    if (correlated)
      for (std::size_t k = 0; k < f->spreads.size(); ++k)
        for (int i = 0; i < h.horizon_steps; ++i) modes->spreads[k][i] = f->marginalSpread(k, i);
    modes->laplace = laplace;
    for (const auto& mean : f->means) {
      modes->means.emplace_back();
      for (const Eigen::Vector2d& m : mean)
        modes->means.back().push_back(origin + toWorld(m.x(), m.y()));
    }
    p.modes = std::move(modes);
    p.nll_at = [f, origin, c, sn](int step, double px, double py) {
      const Eigen::Vector2d d = Eigen::Vector2d(px, py) - origin;  // into the model's frame: R(−φ)
      return f->nllAt(step, Eigen::Vector2d(c * d.x() + sn * d.y(), -sn * d.x() + c * d.y()));
    };
    return p;
  }
  Rollout r;
  for (int i = 0; i < h.horizon_steps; ++i) {
    Rollout::Point q;
    q.t_s = obs.start.t_s + (i + 1) * h.dt_s;
    const Eigen::Vector2d o =
        toWorld(y(2 * i, 0) + (i + 1) * cv.x(), y(2 * i + 1, 0) + (i + 1) * cv.y());
    q.x_m = last.x_m + o.x();
    q.y_m = last.y_m + o.y();
    r.points.push_back(q);
  }
  p.rollouts.push_back(std::move(r));
  return p;
}

PointPrediction forecasterPointPrediction(const ForecasterHeader& h, PointPrediction configured) {
  return h.mixture() && configured == PointPrediction::kSampledDensity ? PointPrediction::kModel
                                                                       : configured;
}

void checkForecasterConfig(const ForecasterHeader& h, double dt_s, double horizon_s,
                           int observe_points, const std::string& model_path) {
  if (std::abs(dt_s - h.dt_s) > 1e-9 * std::max(1.0, h.dt_s))
    throw InvalidArgument("predictor.dt_s = " + formatNumber(dt_s) + "; must be the model's " +
                          formatNumber(h.dt_s) + " (" + model_path + ")");
  const double model_h = h.dt_s * h.horizon_steps;
  if (std::abs(horizon_s - model_h) > 1e-6 * std::max(1.0, model_h))
    throw InvalidArgument("predictor.horizon_s = " + formatNumber(horizon_s) +
                          "; must be the model's " + formatNumber(model_h) + " (" + model_path +
                          ")");
  if (observe_points != h.observe_points)
    throw InvalidArgument("evaluation.observe_points = " + std::to_string(observe_points) +
                          "; must be the model's " + std::to_string(h.observe_points) + " (" +
                          model_path + ")");
}

}  // namespace lhmp::predictor
