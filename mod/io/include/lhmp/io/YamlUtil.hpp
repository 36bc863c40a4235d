#pragma once
// Helpers for reading YAML configs into options structs: unknown keys are errors, every error names
// the file, the key, the value and the rule. Deeply nested documents are refused before yaml-cpp
// sees them (its recursive parser overflows the stack), and so is a key given twice in a mapping.

#include <yaml-cpp/yaml.h>

#include <functional>
#include <initializer_list>
#include <optional>
#include <string>

#include "lhmp/mod/Error.hpp"

namespace lhmp::io {

/// Loads a YAML file. Throws IoError if missing, ParseError with the line on malformed YAML,
/// nesting deeper than kMaxYamlDepth, or a mapping that names a key twice ("FILE:LINE: key
/// 'predictor.dt_s' appears twice in this mapping (also line N)"; yaml-cpp would keep the first).
/// Also refuses a folder, a file over 16 MiB and an empty document (nothing, or only comments).
YAML::Node loadYamlFile(const std::string& path);

/// The text of a YAML file under loadYamlFile's rules (for parsers that take the text).
std::string readYamlFile(const std::string& path);
/// Parses YAML text (same checks); `name` is used in messages.
YAML::Node loadYamlString(const std::string& text, const std::string& name);

inline constexpr int kMaxYamlDepth = 64;

/// Throws ParseError unless node is a map.
void requireMap(const YAML::Node& node, const std::string& file, const std::string& key);

/// Throws ParseError naming the first key of `node` that is not in `known` (prefix is prepended
/// to key names in the message, e.g. "predictor.").
void checkKeys(const YAML::Node& node, const std::string& file, const std::string& prefix,
               std::initializer_list<const char*> known);

/// Reads node[leaf] (leaf defaults to the last part of `key`) as T; `fallback` is used when the key
/// is absent (std::nullopt = required). Throws ParseError "file: key = 'value'; must be a <type>".
template <class T>
T getScalar(const YAML::Node& node, const std::string& file, const std::string& key,
            std::optional<T> fallback, const std::string& leaf = "") {
  const std::string name = leaf.empty() ? key.substr(key.rfind('.') + 1) : leaf;
  const YAML::Node v = node[name];
  if (!v) {
    if (fallback) return *fallback;
    throw ParseError(file + ": required key '" + key + "' is missing");
  }
  if (!v.IsScalar())
    throw ParseError(file + ":" + std::to_string(v.Mark().line + 1) + ": " + key +
                     " must be a single value");
  try {
    return v.as<T>();
  } catch (const YAML::Exception&) {
    throw ParseError(file + ":" + std::to_string(v.Mark().line + 1) + ": " + key + " = '" +
                     v.Scalar() + "'; must be a " +
                     (std::is_same_v<T, bool>       ? "boolean"
                      : std::is_integral_v<T>       ? "integer"
                      : std::is_floating_point_v<T> ? "number"
                                                    : "string"));
  }
}

/// Reads the top-level `preset:` key of a config, if there is one, and calls apply(name) with it
/// (a value that is not a name is passed as "(not a name)"). An InvalidArgument thrown by apply
/// (an unknown preset) is rethrown as "file:line: message". Returns the name ("" without a key).
std::string applyPresetKey(const YAML::Node& root, const std::string& file,
                           const std::function<void(const std::string&)>& apply);

}  // namespace lhmp::io
