#pragma once
// Reading NeMo training configs (configs/atc/nemo.yaml). Unknown keys are errors; every value not
// given keeps the struct's default.

#include <string>

#include "lhmp/nemo/NemoConfig.hpp"

namespace lhmp::nemo {

/// Parses a YAML document with optional top-level maps `network`, `normalization`, `training`.
/// Throws ParseError (bad YAML, wrong type, unknown key — naming the source and key) or
/// InvalidArgument (a value breaking a rule). `source` names the file in messages.
NemoConfig parseNemoConfig(const std::string& yaml_text, const std::string& source = "<yaml>");

/// Reads and parses a config file. Throws IoError if it cannot be read.
NemoConfig loadNemoConfig(const std::string& path);

/// The config as YAML text (the effective config written next to outputs).
std::string toYaml(const NemoConfig& config);

}  // namespace lhmp::nemo
