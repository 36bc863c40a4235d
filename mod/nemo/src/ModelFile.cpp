#include "lhmp/nemo/ModelFile.hpp"

#include <zlib.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "lhmp/io/TextFile.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/nemo/Network.hpp"

namespace lhmp::nemo {
namespace {

using Json = nlohmann::json;
constexpr std::size_t kPrefix = 8 + 4 + 8 + 8;

template <class V>
void put(std::string& s, V v) {
  char b[sizeof(V)];
  std::memcpy(b, &v, sizeof(V));
  s.append(b, sizeof(V));
}

template <class V>
V get(const std::string& s, std::size_t off) {
  V v;
  std::memcpy(&v, s.data() + off, sizeof(V));
  return v;
}

Json toJson(const NetworkConfig& n) {
  return Json{{"grid_height", n.grid_height},
              {"grid_width", n.grid_width},
              {"grid_features", n.grid_features},
              {"spatial_hidden", n.spatial_hidden},
              {"spatial_out", n.spatial_out},
              {"time_encoding", toString(n.time_encoding)},
              {"siren_hidden", n.siren_hidden},
              {"siren_omega_first", n.siren_omega_first},
              {"siren_omega_hidden", n.siren_omega_hidden},
              {"time_grid_bins", n.time_grid_bins},
              {"time_grid_features", n.time_grid_features},
              {"fourier_frequencies", n.fourier_frequencies},
              {"components", n.components},
              {"dropout", n.dropout},
              {"layer_norm", n.layer_norm},
              {"grid_index", toString(n.grid_index)}};
}

Json toJson(const Normalization& n) {
  return Json{{"x_min", n.x_min},
              {"x_max", n.x_max},
              {"y_min", n.y_min},
              {"y_max", n.y_max},
              {"time_mode", toString(n.time_mode)},
              {"utc_offset_s", n.utc_offset_s},
              {"t_min", n.t_min},
              {"t_max", n.t_max}};
}

NetworkConfig networkFromJson(const Json& j) {
  NetworkConfig n;
  n.grid_height = j.at("grid_height").get<int>();
  n.grid_width = j.at("grid_width").get<int>();
  n.grid_features = j.at("grid_features").get<int>();
  n.spatial_hidden = j.at("spatial_hidden").get<int>();
  n.spatial_out = j.at("spatial_out").get<int>();
  n.time_encoding = parseTimeEncoding(j.at("time_encoding").get<std::string>());
  n.siren_hidden = j.at("siren_hidden").get<int>();
  n.siren_omega_first = j.at("siren_omega_first").get<double>();
  n.siren_omega_hidden = j.at("siren_omega_hidden").get<double>();
  n.time_grid_bins = j.at("time_grid_bins").get<int>();
  n.time_grid_features = j.at("time_grid_features").get<int>();
  n.fourier_frequencies = j.at("fourier_frequencies").get<int>();
  n.components = j.at("components").get<int>();
  n.dropout = j.at("dropout").get<double>();
  n.layer_norm = j.at("layer_norm").get<bool>();
  // Version 4; older files have none (and were all centered).
  if (j.contains("grid_index"))
    n.grid_index = parseGridIndex(j.at("grid_index").get<std::string>());
  return n;
}

Normalization normalizationFromJson(const Json& j) {
  Normalization n;
  n.x_min = j.at("x_min").get<double>();
  n.x_max = j.at("x_max").get<double>();
  n.y_min = j.at("y_min").get<double>();
  n.y_max = j.at("y_max").get<double>();
  n.time_mode = parseTimeMode(j.at("time_mode").get<std::string>());
  n.utc_offset_s = j.at("utc_offset_s").get<double>();
  n.t_min = j.at("t_min").get<double>();
  n.t_max = j.at("t_max").get<double>();
  return n;
}

}  // namespace

void NemoModel::validate() const {
  network.validate();
  normalization.validate();
  checkTimeInput(network, normalization);
  if (coverage) coverage->validate();
  const ParamLayout layout(network);
  if (memberCount() > kMaxEnsembleMembers)
    throw InvalidArgument("NeMo model: " + std::to_string(memberCount()) +
                          " ensemble members; at most " + std::to_string(kMaxEnsembleMembers));
  for (int k = 0; k < memberCount(); ++k)
    if (memberParams(k).size() != layout.total)
      throw InvalidArgument(
          "NeMo model: " + std::to_string(memberParams(k).size()) + " parameters" +
          (memberCount() > 1 ? " in ensemble member " + std::to_string(k + 1) : std::string()) +
          "; the architecture needs " + std::to_string(layout.total));
}

const std::vector<float>& NemoFile::array(const std::string& name, const std::string& path) const {
  for (const auto& [n, a] : arrays)
    if (n == name) return a;
  throw ParseError(path + ": NeMo " + kind + " file has no array '" + name + "'");
}

void writeNemoFile(const std::string& path, const NemoFile& file) {
  Json header{{"format", "lhmp-nemo"},
              {"version", kNemoFormatVersion},
              {"kind", file.kind},
              {"network", toJson(file.network)},
              {"normalization", toJson(file.normalization)},
              {"extra", Json::parse(file.extra_json)}};
  if (!file.training_config_yaml.empty()) header["training_config"] = file.training_config_yaml;
  Json arrays = Json::array();
  std::size_t payload = 0;
  for (const auto& [name, a] : file.arrays) {
    arrays.push_back(Json{{"name", name}, {"count", a.size()}});
    payload += a.size() * sizeof(float);
  }
  header["arrays"] = arrays;
  const std::string htext = header.dump(1);
  const std::uint64_t total = kPrefix + htext.size() + payload + 4;
  std::string out;
  out.reserve(total);
  out.append(kNemoMagic, 8);
  put<std::uint32_t>(out, kNemoFormatVersion);
  put<std::uint64_t>(out, total);
  put<std::uint64_t>(out, htext.size());
  out += htext;
  for (const auto& [name, a] : file.arrays)
    out.append(reinterpret_cast<const char*>(a.data()), a.size() * sizeof(float));
  const std::uint32_t crc = static_cast<std::uint32_t>(
      crc32(0L, reinterpret_cast<const Bytef*>(out.data()), static_cast<uInt>(out.size())));
  put<std::uint32_t>(out, crc);
  io::writeFileAtomically(path, out);
}

NemoFile readNemoFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path + ": cannot open NeMo model file");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string s = ss.str();
  const std::string where = path + ": ";
  if (s.size() < 8 || std::memcmp(s.data(), kNemoMagic, 8) != 0)
    throw ParseError(where + "not a NeMo model file (missing the 'LHMPNEMO' magic)");
  if (s.size() < kPrefix + 4)
    throw ParseError(where + "truncated NeMo file (" + std::to_string(s.size()) + " bytes)");
  const auto version = get<std::uint32_t>(s, 8);
  if (version < kNemoOldestReadableVersion || version > kNemoFormatVersion)
    throw ParseError(where + "NeMo file format version " + std::to_string(version) +
                     "; this build reads versions " + std::to_string(kNemoOldestReadableVersion) +
                     " to " + std::to_string(kNemoFormatVersion));
  const auto total = get<std::uint64_t>(s, 12);
  if (s.size() < total)
    throw ParseError(where + "truncated NeMo file: " + std::to_string(s.size()) + " of " +
                     std::to_string(total) + " bytes");
  if (s.size() > total)
    throw ParseError(where + "NeMo file has " + std::to_string(s.size() - total) +
                     " trailing bytes after its declared size " + std::to_string(total));
  const std::uint32_t stored = get<std::uint32_t>(s, s.size() - 4);
  const std::uint32_t crc = static_cast<std::uint32_t>(
      crc32(0L, reinterpret_cast<const Bytef*>(s.data()), static_cast<uInt>(s.size() - 4)));
  if (crc != stored) throw ParseError(where + "checksum mismatch: the NeMo file is corrupted");
  const auto hlen = get<std::uint64_t>(s, 20);
  if (hlen > s.size() - kPrefix - 4) throw ParseError(where + "header length out of range");
  NemoFile f;
  std::size_t payload = 0;
  Json h;
  try {
    h = Json::parse(s.substr(kPrefix, hlen));
    if (h.at("format").get<std::string>() != "lhmp-nemo")
      throw ParseError(where + "header format is not 'lhmp-nemo'");
    f.kind = h.at("kind").get<std::string>();
    f.network = networkFromJson(h.at("network"));
    f.normalization = normalizationFromJson(h.at("normalization"));
    f.extra_json = h.at("extra").dump();
    f.version = version;
    if (version >= 2 && h.contains("training_config"))
      f.training_config_yaml = h.at("training_config").get<std::string>();
    for (const auto& a : h.at("arrays")) {
      f.arrays.emplace_back(a.at("name").get<std::string>(),
                            std::vector<float>(a.at("count").get<std::size_t>()));
      payload += f.arrays.back().second.size() * sizeof(float);
    }
  } catch (const Json::exception& e) {
    throw ParseError(where + "malformed NeMo header: " + e.what());
  } catch (const InvalidArgument& e) {
    throw ParseError(where + "invalid NeMo header: " + e.what());
  }
  if (kPrefix + hlen + payload + 4 != s.size())
    throw ParseError(where + "array sizes in the header do not match the file size");
  std::size_t off = kPrefix + hlen;
  for (auto& [name, a] : f.arrays) {
    std::memcpy(a.data(), s.data() + off, a.size() * sizeof(float));
    off += a.size() * sizeof(float);
  }
  try {
    f.network.validate();
    f.normalization.validate();
    checkTimeInput(f.network, f.normalization);
  } catch (const InvalidArgument& e) {
    throw ParseError(where + "invalid NeMo header: " + e.what());
  }
  return f;
}

void saveModel(const std::string& path, const NemoModel& model) {
  model.validate();
  NemoFile f;
  f.kind = "model";
  f.network = model.network;
  f.normalization = model.normalization;
  f.extra_json = Json{{"info", Json::parse(model.info_json)}}.dump();
  f.training_config_yaml = model.training_config_yaml;
  f.arrays.emplace_back("params", model.params);
  if (model.memberCount() > 1) {  // a seed ensemble (version 3): params_2 … params_K
    Json extra = Json::parse(f.extra_json);
    extra["ensemble_members"] = model.memberCount();
    f.extra_json = extra.dump();
    for (int k = 1; k < model.memberCount(); ++k)
      f.arrays.emplace_back("params_" + std::to_string(k + 1), model.memberParams(k));
  }
  if (model.coverage) {  // optional: where the training data was (Coverage.hpp)
    Json extra = Json::parse(f.extra_json);
    extra["coverage"] = {
        {"nx", model.coverage->nx}, {"ny", model.coverage->ny}, {"nt", model.coverage->nt}};
    f.extra_json = extra.dump();
    f.arrays.emplace_back("coverage", model.coverage->counts);
  }
  writeNemoFile(path, f);
}

NemoModel loadModel(const std::string& path) {
  NemoFile f = readNemoFile(path);
  NemoModel m;
  m.network = f.network;
  m.normalization = f.normalization;
  m.training_config_yaml = f.training_config_yaml;
  if (f.kind == "model") {
    m.params = f.array("params", path);
  } else if (f.kind == "checkpoint") {
    m.params = f.array("best_params", path);
  } else {
    throw ParseError(path + ": unknown NeMo file kind '" + f.kind + "'");
  }
  try {
    const Json extra = Json::parse(f.extra_json);
    if (extra.contains("info")) m.info_json = extra["info"].dump();
    if (extra.contains("ensemble_members")) {
      const Json& k = extra["ensemble_members"];
      if (f.kind != "model" || !k.is_number_integer() || k.get<long long>() < 1 ||
          k.get<long long>() > kMaxEnsembleMembers)
        throw ParseError(path + ": NeMo header 'ensemble_members' must be an integer in [1, " +
                         std::to_string(kMaxEnsembleMembers) + "] in a model file");
      for (int j = 2; j <= k.get<int>(); ++j)
        m.ensemble_params.push_back(f.array("params_" + std::to_string(j), path));
    }
    if (extra.contains("coverage")) {
      const Json& c = extra["coverage"];
      if (!c.is_object() || !c.contains("nx") || !c.contains("ny") || !c.contains("nt") ||
          !c["nx"].is_number_integer() || !c["ny"].is_number_integer() ||
          !c["nt"].is_number_integer())
        throw ParseError(path + ": NeMo header 'coverage' must be {nx, ny, nt} integers");
      Coverage cov;
      cov.nx = c["nx"].get<int>();
      cov.ny = c["ny"].get<int>();
      cov.nt = c["nt"].get<int>();
      cov.counts = f.array("coverage", path);
      cov.reference_count = cov.referenceCount();
      m.coverage = std::move(cov);
    }
    m.validate();
  } catch (const InvalidArgument& e) {
    throw ParseError(path + ": " + e.what());
  }
  return m;
}

bool isNemoFileHead(const std::string& head) {
  return head.size() >= 8 && std::memcmp(head.data(), kNemoMagic, 8) == 0;
}

}  // namespace lhmp::nemo
