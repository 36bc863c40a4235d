#pragma once
// YAML config of a STeF-map build (configs/atc/stef.yaml; keys in docs/classical.md).

#include <string>

#include "lhmp/stef/StefMap.hpp"

namespace lhmp::stef {

/// Sets the defaults of a preset: "lhmp" (ours) or "stefmap_ros" (the STeF reference; keys of
/// the file override it). Throws InvalidArgument "preset = 'name'; must be one of ..." otherwise.
void applyStefPreset(StefOptions& options, const std::string& preset);

/// Reads `type: stef`, an optional `preset:` (applied first) and a `stef:` section into StefOptions
/// (absent keys keep the defaults). Unknown keys are errors; errors name the file, key, value and
/// rule.
StefOptions loadStefConfig(const std::string& path);

/// The effective options as YAML text.
std::string toYaml(const StefOptions& options);

}  // namespace lhmp::stef
