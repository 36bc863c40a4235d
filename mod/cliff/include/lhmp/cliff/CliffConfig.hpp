#pragma once
// YAML configs of CLiFF-map and Online CLiFF-map builds (configs/atc/cliff_hourly.yaml,
// configs/atc/online_cliff.yaml; keys in docs/classical.md). Unknown keys are errors; absent keys
// keep the options structs' defaults.

#include <optional>
#include <string>

#include "lhmp/cliff/CliffMap.hpp"

namespace lhmp::cliff {

struct CliffBuildConfig {
  std::string type = "cliff";  ///< "cliff" or "online-cliff"
  /// The defaults the keys start from: "lhmp" (ours) or "authors_python" (the authors' Python
  /// CLiFF-map, online-mod; docs/classical.md). Keys in the file override it.
  std::string preset = "lhmp";
  CliffMapOptions cliff;
  OnlineCliffOptions online;  ///< online.map is a copy of `cliff`
  /// Absent: one static map (batch CLiFF only). Online CLiFF requires it.
  std::optional<SequenceOptions> sequence;
  void validate() const;
};

/// The CLiFF presets' names.
inline constexpr const char* kCliffPresets = "lhmp, authors_python";

/// Sets every option a preset defines (the rest keep their values). Throws InvalidArgument
/// "preset = 'name'; must be one of lhmp, authors_python" for any other name.
void applyCliffPreset(CliffBuildConfig& config, const std::string& preset);

/// Reads a config file; a `preset:` key sets the defaults first, then the other keys override;
/// ParseError / InvalidArgument name the file, key, value and rule.
CliffBuildConfig loadCliffBuildConfig(const std::string& path);

/// The effective config as YAML text (every key, with its value), for writing next to outputs.
std::string toYaml(const CliffBuildConfig& config);

}  // namespace lhmp::cliff
