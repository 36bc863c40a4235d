#pragma once
// YAML config of a STeF-map build (configs/atc/stef.yaml; keys in docs/classical.md).

#include <string>

#include "lhmp/stef/StefMap.hpp"

namespace lhmp::stef {

/// Reads `type: stef` and a `stef:` section into StefOptions (absent keys keep the defaults).
/// Unknown keys are errors; errors name the file, key, value and rule.
StefOptions loadStefConfig(const std::string& path);

/// The effective options as YAML text.
std::string toYaml(const StefOptions& options);

}  // namespace lhmp::stef
