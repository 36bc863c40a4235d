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
  CliffMapOptions cliff;
  OnlineCliffOptions online;  ///< online.map is a copy of `cliff`
  /// Absent: one static map (batch CLiFF only). Online CLiFF requires it.
  std::optional<SequenceOptions> sequence;
  void validate() const;
};

/// Reads a config file; ParseError / InvalidArgument name the file, key, value and rule.
CliffBuildConfig loadCliffBuildConfig(const std::string& path);

/// The effective config as YAML text (every key, with its value), for writing next to outputs.
std::string toYaml(const CliffBuildConfig& config);

}  // namespace lhmp::cliff
