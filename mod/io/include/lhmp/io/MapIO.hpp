#pragma once
// Reading and writing maps of dynamics: our own formats, the published CLiFF-map formats and YAML
// manifests of time-indexed sequences (docs/formats.md). Backends in other targets (NeMo, STeF)
// add their formats to the registry with registerMapFormat().

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "lhmp/mod/DiscreteMap.hpp"
#include "lhmp/mod/MapOfDynamics.hpp"

namespace lhmp::io {

/// Options that apply when a map is loaded.
struct MapLoadOptions {
  double radius_m = 1.0;  ///< lookup radius of discrete maps (docs/math.md)
};

/// A map file format: a name (the --map-format value), sniffing tests used when no format is
/// given, and a loader.
///
/// Detection without --map-format runs in two passes (docs/formats.md): first every format's
/// `detect` on the file's content (a magic first line or bytes; for the published formats their
/// layout), then, only if none accepted the file, every `detect_fallback` (by the file name's
/// extension). So a file reads back under any name, and the extension only decides for files whose
/// content is not recognised (they then get that format's reader and its error message).
struct MapFormat {
  std::string name;
  std::string description;
  /// Given the path and the file's first bytes (up to 4 KiB), true if the content is this format.
  /// Must not look at the file name.
  std::function<bool(const std::string& path, const std::string& head)> detect;
  std::function<std::shared_ptr<const MapOfDynamics>(const std::string& path,
                                                     const MapLoadOptions& options)>
      load;
  /// Last resort, asked only when no format's `detect` accepted the file (empty = none): usually
  /// the extension, e.g. `.yaml` for a manifest.
  std::function<bool(const std::string& path, const std::string& head)> detect_fallback;
};

/// Adds a format to the global registry. Throws InvalidArgument on a duplicate name. Thread-safe.
void registerMapFormat(MapFormat format);
/// Names of the registered formats.
std::vector<std::string> mapFormatNames();

/// The format a file would be loaded as without --map-format: content first, then extension.
/// Throws IoError if the file cannot be read, ParseError naming the file if no format matches.
std::string detectMapFormat(const std::string& path);

/// Loads a map. format "" (or "auto") sniffs the file (detectMapFormat); otherwise the named
/// format is used.
/// Throws IoError / ParseError naming the file, InvalidArgument for an unknown format.
std::shared_ptr<const MapOfDynamics> loadMap(const std::string& path,
                                             const std::string& format = "",
                                             const MapLoadOptions& options = {});

// --- Discrete maps (CLiFF-maps) --------------------------------------------------------------

/// Published CLiFF-map files; readers keep every row as read (docs/formats.md).
std::vector<MapLocation> readCliffMatlabCsv(const std::string& path);  ///< 11 columns, (θ, ρ)
std::vector<MapLocation> readCliffPythonCsv(const std::string& path);  ///< 10 columns, (ρ, θ)
std::vector<MapLocation> readCliffXml(const std::string& path);        ///< Matlab SaveXML
/// Our own discrete format (`lhmp-discrete-map`, docs/formats.md).
std::vector<MapLocation> readLhmpDiscrete(const std::string& path);

/// What a writer put into the file, and what the target format could not hold.
struct DiscreteWriteReport {
  std::size_t written = 0;  ///< locations in the file
  /// One line per kind of loss, e.g. "cliff-python-csv has no q column: ..."; empty if none.
  std::vector<std::string> notes;
};

/// Writers; each writes atomically (temp file + rename) and returns what it wrote. The published
/// writers emit exactly the columns the readers take, so a file read from a format writes back
/// to the same format unchanged. Into another format, each keeps what the target can hold
/// (docs/formats.md, "Converting"): cliff-matlab-csv writes q and p into columns 10 and 11 (NaN
/// where unknown); cliff-python-csv writes p as the count (p then reads back relative to the
/// largest p) and has no q; the CSV formats have no row for a location without components. The
/// report's notes name each such loss.
DiscreteWriteReport writeCliffMatlabCsv(const std::string& path,
                                        const std::vector<MapLocation>& locations);
DiscreteWriteReport writeCliffPythonCsv(const std::string& path,
                                        const std::vector<MapLocation>& locations);
DiscreteWriteReport writeCliffXml(const std::string& path,
                                  const std::vector<MapLocation>& locations);
DiscreteWriteReport writeLhmpDiscrete(const std::string& path,
                                      const std::vector<MapLocation>& locations);

/// Reads a discrete map in one of the four formats above ("lhmp-discrete", "cliff-matlab-csv",
/// "cliff-python-csv", "cliff-xml").
std::vector<MapLocation> readDiscreteLocations(const std::string& path, const std::string& format);
DiscreteWriteReport writeDiscreteLocations(const std::string& path, const std::string& format,
                                           const std::vector<MapLocation>& locations);

}  // namespace lhmp::io
