#pragma once
// YAML manifests: a time-indexed sequence of map files as one MoD (format in configs/README.md).
//
//   lhmp: manifest 1            # magic first key (format and version); writers emit it
//   type: sequence
//   time_base: hour_of_day      # or: absolute (seconds in the data's time base)
//   utc_offset_h: 9             # hour_of_day only: local = UTC + offset (ATC: 9)
//   maps:
//     - {start: 9, end: 10, file: atc_1024_9_10.csv, format: cliff-python-csv}
//
// `file` paths are relative to the manifest's own folder, absolute, or start with ${LHMP_DATA_DIR}/
// (the data location, lhmp/io/DataDir.hpp); `format` is optional (detected).

#include <memory>
#include <string>
#include <vector>

#include "lhmp/io/MapIO.hpp"
#include "lhmp/mod/MapSequence.hpp"

namespace lhmp::io {

/// The magic key and value writers put first (`lhmp: manifest 1`). Readers accept manifests
/// without it (hand-written ones); with it, the version must be one this build reads.
inline constexpr const char* kManifestMagicKey = "lhmp";
inline constexpr const char* kManifestMagicValue = "manifest 1";

/// True if the file's first bytes begin (after blank and `#` comment lines) with the magic key
/// `lhmp: manifest ...` (any version, so a newer one is refused by the reader with a message).
bool hasManifestMagic(const std::string& head);
/// The content fallback for manifests without the magic: text whose top level has a line
/// `type: sequence` (quoted or not, comment allowed).
bool looksLikeManifest(const std::string& head);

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
