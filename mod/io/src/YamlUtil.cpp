#include "lhmp/io/YamlUtil.hpp"

#include <algorithm>
#include <cstring>
#include <sstream>

#include "lhmp/io/TextFile.hpp"

namespace lhmp::io {
namespace {

// A conservative bound on nesting: counts flow brackets and indentation-based block depth.
void checkDepth(const std::string& text, const std::string& name) {
  int flow = 0, max_flow = 0;
  std::size_t line = 1;
  bool in_single = false, in_double = false, in_comment = false;
  std::size_t col = 0;
  std::size_t max_indent = 0;
  bool line_start = true;
  for (char c : text) {
    if (c == '\n') {
      ++line;
      in_comment = false;
      line_start = true;
      col = 0;
      continue;
    }
    if (line_start) {
      if (c == ' ' || c == '-') {
        ++col;
        continue;
      }
      line_start = false;
      max_indent = std::max(max_indent, col);
    }
    if (in_comment) continue;
    if (in_single) {
      if (c == '\'') in_single = false;
      continue;
    }
    if (in_double) {
      if (c == '"') in_double = false;
      continue;
    }
    if (c == '#')
      in_comment = true;
    else if (c == '\'')
      in_single = true;
    else if (c == '"')
      in_double = true;
    else if (c == '[' || c == '{') {
      max_flow = std::max(max_flow, ++flow);
      if (max_flow > kMaxYamlDepth)
        throw ParseError(name + ":" + std::to_string(line) + ": YAML nested deeper than " +
                         std::to_string(kMaxYamlDepth) + " levels");
    } else if (c == ']' || c == '}')
      flow = std::max(0, flow - 1);
  }
  if (max_indent > static_cast<std::size_t>(2 * kMaxYamlDepth))
    throw ParseError(name + ": YAML indented deeper than " + std::to_string(2 * kMaxYamlDepth) +
                     " columns");
}

}  // namespace

YAML::Node loadYamlString(const std::string& text, const std::string& name) {
  checkDepth(text, name);
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ParseError(name + ":" + std::to_string(e.mark.line + 1) + ": malformed YAML (" + e.msg +
                     ")");
  }
}

YAML::Node loadYamlFile(const std::string& path) {
  return loadYamlString(readWholeFile(path), path);
}

void requireMap(const YAML::Node& node, const std::string& file, const std::string& key) {
  if (!node || !node.IsMap())
    throw ParseError(file + ": " + key + " must be a mapping of keys to values");
}

void checkKeys(const YAML::Node& node, const std::string& file, const std::string& prefix,
               std::initializer_list<const char*> known) {
  for (const auto& kv : node) {
    const std::string k = kv.first.as<std::string>();
    const bool ok = std::any_of(known.begin(), known.end(), [&](const char* n) { return k == n; });
    if (!ok) {
      std::string list;
      for (const char* n : known) list += (list.empty() ? "" : ", ") + std::string(n);
      throw ParseError(file + ":" + std::to_string(kv.first.Mark().line + 1) + ": unknown key '" +
                       prefix + k + "'; known keys: " + list);
    }
  }
}

std::string applyPresetKey(const YAML::Node& root, const std::string& file,
                           const std::function<void(const std::string&)>& apply) {
  const YAML::Node p = root["preset"];
  if (!p) return "";
  std::string name;
  try {
    name = p.as<std::string>();
  } catch (const YAML::Exception&) {
    name = "(not a name)";
  }
  try {
    apply(name);
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(file + ":" + std::to_string(p.Mark().line + 1) + ": " + e.what());
  }
  return name;
}

}  // namespace lhmp::io
