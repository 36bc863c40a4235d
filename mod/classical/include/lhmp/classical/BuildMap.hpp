#pragma once
// Building a classical map of dynamics (docs/classical.md) as `lhmp build` does, for the command
// and the Python build_map alike: which builder a type and an optional config file choose, the
// build, and the files it writes.

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "lhmp/cliff/CliffConfig.hpp"
#include "lhmp/cliff/CliffMap.hpp"
#include "lhmp/mod/Data.hpp"
#include "lhmp/stef/StefConfig.hpp"
#include "lhmp/stef/StefMap.hpp"

namespace lhmp::classical {

/// What a build makes: one STeF-map, one static CLiFF-map, or an interval sequence of CLiFF-maps
/// or Online CLiFF-maps.
enum class BuildOutput { kStef, kCliffMap, kSequence };

/// The chosen builder and its effective config.
struct BuildSpec {
  std::string type;  ///< cliff | online-cliff | stef
  /// No config file was given: one static CLiFF-map with the shipped defaults.
  bool defaults = false;
  cliff::CliffBuildConfig cliff;  ///< types cliff and online-cliff
  stef::StefOptions stef;         ///< type stef
  BuildOutput output() const;
  /// The effective config as YAML (what `lhmp build` writes to OUT.config.yaml).
  std::string effectiveYaml() const;
};

/// How the caller names the type and the config in error messages: `lhmp build`'s options
/// (--type, --config) by default, the Python arguments (type, config) there.
struct BuildInputNames {
  std::string type = "--type";
  std::string config = "--config";
};

/// The builder of `type` (cliff, online-cliff or stef) with the config file at config_path; without
/// one, only type cliff builds (one static map with the defaults). Throws InvalidArgument naming
/// the type (a type other than cliff without a config, an unknown type, or a config file whose
/// `type:` differs), and the config readers' errors naming the file, key, value and rule.
BuildSpec chooseBuild(const std::string& type, const std::optional<std::string>& config_path,
                      const BuildInputNames& names = {});

/// A built map: `stef` (BuildOutput::kStef), `locations` (kCliffMap) or `sequence` (kSequence).
struct BuiltMap {
  std::optional<stef::StefMap> stef;
  std::vector<MapLocation> locations;
  std::vector<cliff::SequenceMap> sequence;
};

/// Progress: done of total units (STeF cells, CLiFF locations, intervals or online batches).
using ProgressFn = std::function<void(std::size_t done, std::size_t total)>;

/// Builds spec's map from samples with `threads` workers (as lhmp::resolveThreads); deterministic.
BuiltMap buildMap(const BuildSpec& spec, const std::vector<VelocitySample>& samples, int threads,
                  const ProgressFn& progress = {});

/// Writes a built map to path (atomically): an lhmp-stef file, an lhmp-discrete file, or a YAML
/// manifest with the interval maps next to it. The folder must exist.
void writeBuiltMap(const std::string& path, const BuildSpec& spec, const BuiltMap& map);

}  // namespace lhmp::classical
