#pragma once
// YAML manifests: a time-indexed sequence of map files as one MoD (format in configs/README.md).
//
//   type: sequence
//   time_base: hour_of_day      # or: absolute (seconds in the data's time base)
//   utc_offset_h: 9             # hour_of_day only: local = UTC + offset (ATC: 9)
//   maps:
//     - {start: 9, end: 10, file: atc_1024_9_10.csv, format: cliff-python-csv}
//
// `file` paths are relative to the manifest's own folder; `format` is optional (detected).

#include <memory>
#include <string>
#include <vector>

#include "lhmp/io/MapIO.hpp"
#include "lhmp/mod/MapSequence.hpp"

namespace lhmp::io {

struct ManifestEntry {
  double start = 0.0;
  double end = 0.0;
  std::string file;    ///< as written in the manifest (relative to its folder, or absolute)
  std::string format;  ///< "" = detect
};

struct Manifest {
  TimeBase time_base = TimeBase::kHourOfDay;
  double utc_offset_h = 0.0;
  std::vector<ManifestEntry> maps;
};

/// Parses a manifest; errors name the file, the key, the value and the rule. Unknown keys are
/// errors.
Manifest readManifest(const std::string& path);

/// Writes a manifest atomically.
void writeManifest(const std::string& path, const Manifest& manifest);

/// Reads the manifest and loads each map (a file listed twice is loaded once).
std::shared_ptr<const MapSequence> loadManifest(const std::string& path,
                                                const MapLoadOptions& options = {});

}  // namespace lhmp::io
