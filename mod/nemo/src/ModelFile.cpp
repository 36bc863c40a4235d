#include "lhmp/nemo/ModelFile.hpp"

#include <zlib.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "HeaderFields.hpp"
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

NetworkConfig networkFromJson(const detail::HeaderFields& j) {
  NetworkConfig n;
  n.grid_height = j.integer32("grid_height");
  n.grid_width = j.integer32("grid_width");
  n.grid_features = j.integer32("grid_features");
  n.spatial_hidden = j.integer32("spatial_hidden");
  n.spatial_out = j.integer32("spatial_out");
  n.time_encoding = parseTimeEncoding(j.text("time_encoding"));
  n.siren_hidden = j.integer32("siren_hidden");
  n.siren_omega_first = j.number("siren_omega_first");
  n.siren_omega_hidden = j.number("siren_omega_hidden");
  n.time_grid_bins = j.integer32("time_grid_bins");
  n.time_grid_features = j.integer32("time_grid_features");
  n.fourier_frequencies = j.integer32("fourier_frequencies");
  n.components = j.integer32("components");
  n.dropout = j.number("dropout");
  n.layer_norm = j.flag("layer_norm");
  // Version 4; older files have none (and were all centered).
  if (j.has("grid_index")) n.grid_index = parseGridIndex(j.text("grid_index"));
  return n;
}

Normalization normalizationFromJson(const detail::HeaderFields& j) {
  Normalization n;
  n.x_min = j.number("x_min");
  n.x_max = j.number("x_max");
  n.y_min = j.number("y_min");
  n.y_max = j.number("y_max");
  n.time_mode = parseTimeMode(j.text("time_mode"));
  n.utc_offset_s = j.number("utc_offset_s");
  n.t_min = j.number("t_min");
  n.t_max = j.number("t_max");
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
  const std::string htext = header.dump(1, ' ', false, Json::error_handler_t::replace);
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
  const std::string where = path + ": ";
  // The magic before the rest: /dev/urandom given as a model was read to the memory limit.
  char magic[8] = {};
  in.read(magic, 8);
  if (in.gcount() < 8 || std::memcmp(magic, kNemoMagic, 8) != 0)
    throw ParseError(where + "not a NeMo model file (missing the 'LHMPNEMO' magic)");
  std::stringstream ss;
  ss.write(magic, 8);
  ss << in.rdbuf();
  const std::string s = ss.str();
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
  } catch (const Json::exception& e) {
    throw ParseError(where + "malformed NeMo header: " + e.what());
  }
  try {
    const detail::HeaderFields top(h, where, "");
    if (top.text("format") != "lhmp-nemo")
      throw ParseError(where + "header format is not 'lhmp-nemo'");
    f.kind = top.text("kind");
    f.network = networkFromJson(top.object("network"));
    f.normalization = normalizationFromJson(top.object("normalization"));
    top.object("extra");  // must be an object
    f.extra_json = top.at("extra").dump();
    f.version = version;
    if (version >= 2 && top.has("training_config"))
      f.training_config_yaml = top.text("training_config");
    // Each count is checked against the bytes left before anything is allocated.
    const std::size_t data_bytes = s.size() - kPrefix - hlen - 4;
    int index = 0;
    for (const auto& a : top.array("arrays")) {
      const detail::HeaderFields array(a, where, "arrays[" + std::to_string(index++) + "]");
      std::string name = array.text("name");
      const std::uint64_t count = array.unsignedInteger("count");
      const std::uint64_t left = (data_bytes - payload) / sizeof(float);
      if (count > left)
        array.fail("count", array.at("count"),
                   "more floats than the " + std::to_string(left) + " the file has left for it");
      f.arrays.emplace_back(std::move(name), std::vector<float>(count));
      payload += count * sizeof(float);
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
      // Each size within Coverage's own rule (an int cast would read 2^33 + 8 as 8).
      const detail::HeaderFields c(extra["coverage"], path + ": ", "extra.coverage");
      Coverage cov;
      cov.nx = c.integer32("nx", 1, 1 << 16);
      cov.ny = c.integer32("ny", 1, 1 << 16);
      cov.nt = c.integer32("nt", 1, 1 << 16);
      cov.counts = f.array("coverage", path);
      cov.reference_count = cov.referenceCount();
      checkModelCoverageGrid(cov, m.network, m.normalization);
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
