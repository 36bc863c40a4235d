#include "lhmp/io/Manifest.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <string_view>
#include <vector>

#include "lhmp/io/DataDir.hpp"
#include "lhmp/io/TextFile.hpp"
#include "lhmp/io/YamlUtil.hpp"
#include "lhmp/mod/Error.hpp"

namespace lhmp::io {
namespace {

// The lines of a file head, each without its "\r\n" or "\n"; a UTF-8 byte order mark is dropped.
std::vector<std::string_view> headLines(std::string_view head) {
  if (head.rfind("\xEF\xBB\xBF", 0) == 0) head.remove_prefix(3);
  std::vector<std::string_view> lines;
  while (!head.empty()) {
    const std::size_t end = std::min(head.find('\n'), head.size());
    std::string_view line = head.substr(0, end);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    lines.push_back(line);
    head.remove_prefix(std::min(end + 1, head.size()));
  }
  return lines;
}

std::string_view trimmed(std::string_view s) {
  const std::size_t b = s.find_first_not_of(" \t");
  if (b == std::string_view::npos) return {};
  const std::size_t e = s.find_last_not_of(" \t");
  return s.substr(b, e - b + 1);
}

// "key: value  # comment" at the top level (column 0) -> value without quotes or comment; nullopt
// if the line is not that key.
std::optional<std::string_view> topLevelValue(std::string_view line, std::string_view key) {
  if (line.rfind(key, 0) != 0 || line.size() <= key.size() || line[key.size()] != ':')
    return std::nullopt;
  std::string_view v = line.substr(key.size() + 1);
  if (!v.empty() && v.front() != ' ' && v.front() != '\t') return std::nullopt;
  v = trimmed(v);
  if (!v.empty() && (v.front() == '"' || v.front() == '\'')) {
    const std::size_t close = v.find(v.front(), 1);
    if (close == std::string_view::npos) return std::nullopt;
    return v.substr(1, close - 1);
  }
  if (const std::size_t hash = v.find(" #"); hash != std::string_view::npos)
    v = trimmed(v.substr(0, hash));
  return v;
}

}  // namespace

bool hasManifestMagic(const std::string& head) {
  for (const std::string_view line : headLines(head)) {
    const std::string_view t = trimmed(line);
    if (t.empty() || t.front() == '#' || t.front() == '%' || t == "---") continue;
    const auto v = topLevelValue(line, kManifestMagicKey);
    return v && v->rfind("manifest", 0) == 0;
  }
  return false;
}

bool looksLikeManifest(const std::string& head) {
  if (head.find('\0') != std::string::npos) return false;  // binary, not YAML
  for (const std::string_view line : headLines(head)) {
    const auto v = topLevelValue(line, "type");
    if (v && *v == "sequence") return true;
  }
  return false;
}

Manifest readManifest(const std::string& path) {
  const YAML::Node root = loadYamlFile(path);
  requireMap(root, path, "(top level)");
  checkKeys(root, path, "", {kManifestMagicKey, "type", "time_base", "utc_offset_h", "maps"});
  if (root[kManifestMagicKey]) {
    const std::string magic = getScalar<std::string>(root, path, kManifestMagicKey, std::string());
    if (magic != kManifestMagicValue)
      throw ParseError(path + ": " + kManifestMagicKey + " = '" + magic + "'; must be '" +
                       kManifestMagicValue + "'" +
                       (magic.rfind("manifest", 0) == 0
                            ? " (this build reads manifest version 1; written by a newer lhmp?)"
                            : ""));
  }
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
  out << YAML::Key << kManifestMagicKey << YAML::Value << kManifestMagicValue;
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
    const std::filesystem::path file(resolveConfigPath(e.file, dir.string()));
    const std::string key = file.lexically_normal().string() + "|" + e.format;
    auto it = cache.find(key);
    if (it == cache.end()) {
      // The entry's format as loadMap would take it (by content, whatever the file's name), so a
      // manifest listing a manifest (itself, say) is refused instead of recursing.
      std::string format = e.format;
      std::shared_ptr<const MapOfDynamics> map;
      try {
        if (format.empty() || format == "auto") format = detectMapFormat(file.string());
        if (format != "manifest") map = loadMap(file.string(), format, options);
      } catch (const Error& err) {
        throw ParseError(path + ": maps[" + std::to_string(i) + "] (" + e.file +
                         "): " + err.what());
      }
      if (format == "manifest")
        throw ParseError(path + ": maps[" + std::to_string(i) + "].file = '" + e.file +
                         "'; manifests cannot nest");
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
