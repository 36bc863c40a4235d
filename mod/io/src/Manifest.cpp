#include "lhmp/io/Manifest.hpp"

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <map>
#include <set>

#include "lhmp/io/TextFile.hpp"
#include "lhmp/io/YamlUtil.hpp"
#include "lhmp/mod/Error.hpp"

namespace lhmp::io {

Manifest readManifest(const std::string& path) {
  const YAML::Node root = loadYamlFile(path);
  requireMap(root, path, "(top level)");
  checkKeys(root, path, "", {"type", "time_base", "utc_offset_h", "maps"});
  Manifest m;
  const std::string type = getScalar<std::string>(root, path, "type", std::string());
  if (type != "sequence") throw ParseError(path + ": type = '" + type + "'; must be 'sequence'");
  const std::string base =
      getScalar<std::string>(root, path, "time_base", std::string("hour_of_day"));
  if (base == "hour_of_day")
    m.time_base = TimeBase::kHourOfDay;
  else if (base == "absolute")
    m.time_base = TimeBase::kAbsolute;
  else
    throw ParseError(path + ": time_base = '" + base + "'; must be hour_of_day or absolute");
  m.utc_offset_h = getScalar<double>(root, path, "utc_offset_h", 0.0);
  const YAML::Node maps = root["maps"];
  if (!maps || !maps.IsSequence() || maps.size() == 0)
    throw ParseError(path + ": maps must be a non-empty list of {start, end, file[, format]}");
  for (std::size_t i = 0; i < maps.size(); ++i) {
    const std::string key = "maps[" + std::to_string(i) + "]";
    const YAML::Node e = maps[i];
    requireMap(e, path, key);
    checkKeys(e, path, key + ".", {"start", "end", "file", "format"});
    ManifestEntry me;
    me.start = getScalar<double>(e, path, key + ".start", std::nullopt, "start");
    me.end = getScalar<double>(e, path, key + ".end", std::nullopt, "end");
    me.file = getScalar<std::string>(e, path, key + ".file", std::nullopt, "file");
    me.format = getScalar<std::string>(e, path, key + ".format", std::string(), "format");
    if (!(me.start < me.end))
      throw ParseError(path + ": " + key + ": start = " + formatDouble(me.start) +
                       ", end = " + formatDouble(me.end) + "; start must be < end");
    m.maps.push_back(me);
  }
  return m;
}

void writeManifest(const std::string& path, const Manifest& m) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "type" << YAML::Value << "sequence";
  out << YAML::Key << "time_base" << YAML::Value
      << (m.time_base == TimeBase::kHourOfDay ? "hour_of_day" : "absolute");
  out << YAML::Key << "utc_offset_h" << YAML::Value << m.utc_offset_h;
  out << YAML::Key << "maps" << YAML::Value << YAML::BeginSeq;
  for (const auto& e : m.maps) {
    out << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "start" << YAML::Value << formatDouble(e.start);
    out << YAML::Key << "end" << YAML::Value << formatDouble(e.end);
    out << YAML::Key << "file" << YAML::Value << e.file;
    if (!e.format.empty()) out << YAML::Key << "format" << YAML::Value << e.format;
    out << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  writeFileAtomically(path, std::string(out.c_str()) + "\n");
}

std::shared_ptr<const MapSequence> loadManifest(const std::string& path,
                                                const MapLoadOptions& options) {
  const Manifest m = readManifest(path);
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  std::map<std::string, std::shared_ptr<const MapOfDynamics>> cache;
  std::vector<SequenceEntry> entries;
  for (std::size_t i = 0; i < m.maps.size(); ++i) {
    const auto& e = m.maps[i];
    std::filesystem::path file(e.file);
    if (file.is_relative()) file = dir / file;
    const std::string key = file.lexically_normal().string() + "|" + e.format;
    if (e.format == "manifest" ||
        (e.format.empty() && (file.extension() == ".yaml" || file.extension() == ".yml")))
      throw ParseError(path + ": maps[" + std::to_string(i) + "].file = '" + e.file +
                       "'; manifests cannot nest");
    auto it = cache.find(key);
    if (it == cache.end()) {
      std::shared_ptr<const MapOfDynamics> map;
      try {
        map = loadMap(file.string(), e.format, options);
      } catch (const Error& err) {
        throw ParseError(path + ": maps[" + std::to_string(i) + "] (" + e.file +
                         "): " + err.what());
      }
      it = cache.emplace(key, map).first;
    }
    entries.push_back(SequenceEntry{e.start, e.end, it->second});
  }
  try {
    return std::make_shared<MapSequence>(m.time_base, m.utc_offset_h, std::move(entries));
  } catch (const InvalidArgument& err) {
    throw ParseError(path + ": " + err.what());
  }
}

}  // namespace lhmp::io
