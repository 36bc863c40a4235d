#pragma once
// The NeMo model file (`lhmp-nemo`, docs/nemo.md): a versioned, self-describing binary container.
//
//   "LHMPNEMO"            8 bytes magic
//   u32 format version    (kNemoFormatVersion)
//   u64 total file size   (bytes, so truncation is told apart from corruption)
//   u64 header length     followed by the header: JSON with kind, architecture, normalisation,
//                         the list of arrays (name, count) and free-form info
//   float32 arrays        in header order, little-endian
//   u32 CRC-32            (zlib) of every byte before it
//
// Model files (kind "model") hold the parameters; training checkpoints (kind "checkpoint") add
// the optimizer state and the best parameters.

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "lhmp/nemo/Coverage.hpp"
#include "lhmp/nemo/NemoConfig.hpp"

namespace lhmp::nemo {

/// Version 2 adds the full training config to the header ("training_config"); version-1 files
/// (without it) are still read.
inline constexpr unsigned kNemoFormatVersion = 2;
inline constexpr unsigned kNemoOldestReadableVersion = 1;
inline constexpr char kNemoMagic[9] = "LHMPNEMO";

/// A trained model: architecture, normalisation and the flat parameter buffer.
struct NemoModel {
  NetworkConfig network;
  Normalization normalization;
  std::vector<float> params;
  std::string info_json = "{}";  ///< free-form JSON object (training summary)
  /// The full training config as YAML (NemoYaml.hpp; version 2); empty for version-1 files.
  std::string training_config_yaml;
  /// Where the training data was (optional; files without it have none): intensity() of the map.
  /// Stored as the array "coverage" with {nx, ny, nt} in the header's "extra".
  std::optional<Coverage> coverage;
  /// Throws InvalidArgument if the configs are invalid or params has the wrong size.
  void validate() const;
};

/// A generic container: kind, a JSON header object (extra fields) and named float arrays.
struct NemoFile {
  std::string kind;
  NetworkConfig network;
  Normalization normalization;
  std::string extra_json = "{}";          ///< JSON object of kind-specific fields
  std::string training_config_yaml;       ///< header "training_config" (version 2; may be empty)
  unsigned version = kNemoFormatVersion;  ///< the version read (writing always writes the current)
  std::vector<std::pair<std::string, std::vector<float>>> arrays;
  /// The array called name; throws ParseError naming the file if it is missing.
  const std::vector<float>& array(const std::string& name, const std::string& path) const;
};

/// Writes atomically (temp file + rename). Throws IoError.
void writeNemoFile(const std::string& path, const NemoFile& file);
/// Reads and verifies a container. Throws ParseError naming the file for a wrong magic, an
/// unsupported version, truncation, trailing bytes, a checksum mismatch or a malformed header;
/// IoError if it cannot be read.
NemoFile readNemoFile(const std::string& path);

/// Saves a model (kind "model").
void saveModel(const std::string& path, const NemoModel& model);
/// Loads a model; also accepts a checkpoint (its best parameters). Throws as readNemoFile.
NemoModel loadModel(const std::string& path);

/// True if the first bytes of a file are the NeMo magic.
bool isNemoFileHead(const std::string& head);

}  // namespace lhmp::nemo
