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

/// Version 2 adds the full training config to the header ("training_config"); version 3 adds seed
/// ensembles (arrays "params_2" … "params_K", header extra "ensemble_members": K); version 4 adds
/// the static network (network "time_encoding": "none") and the feature-grid lookup (network
/// "grid_index": "centered" | "unit", absent = centered), which an older build must not misread.
/// Version-1 to version-3 files are still read.
inline constexpr unsigned kNemoFormatVersion = 4;
inline constexpr unsigned kNemoOldestReadableVersion = 1;
inline constexpr char kNemoMagic[9] = "LHMPNEMO";
/// The most members a seed ensemble may have (training.ensemble_members).
inline constexpr int kMaxEnsembleMembers = 64;

/// A trained model: architecture, normalisation and the flat parameter buffer (or, for a seed
/// ensemble, one buffer per member, all of the same architecture and normalisation).
struct NemoModel {
  NetworkConfig network;
  Normalization normalization;
  std::vector<float> params;  ///< the (first) network's parameters
  /// A seed ensemble's further members (training.ensemble_members; version 3): members 2 … K.
  /// The map answers with the equal-weight mixture of all K members' mixtures. Empty: one network.
  std::vector<std::vector<float>> ensemble_params;
  /// K: 1 + ensemble_params.size().
  int memberCount() const { return 1 + static_cast<int>(ensemble_params.size()); }
  /// Member k's parameters (0 ≤ k < memberCount(); 0 is params).
  const std::vector<float>& memberParams(int k) const {
    return k == 0 ? params : ensemble_params[static_cast<std::size_t>(k - 1)];
  }
  std::string info_json = "{}";  ///< free-form JSON object (training summary)
  /// The full training config as YAML (NemoYaml.hpp; version 2); empty for version-1 files.
  std::string training_config_yaml;
  /// Where the training data was (optional; files without it have none): intensity() of the map.
  /// Stored as the array "coverage" with {nx, ny, nt} in the header's "extra".
  std::optional<Coverage> coverage;
  /// Throws InvalidArgument if the configs are invalid or a member's params have the wrong size.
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
