#pragma once
// Importing the official NeMo PyTorch models (docs/import-torch.md): a state_dict of
// MoDGMMSirenHybridModel, its ETH/UCY variant MoDGMMSirenHybridModel_v2, MoDGMMFeatureTimeModel
// (time grid), MoDGMMFeatureFFModel (Fourier) or the static MoDGMMFeatureModel, read from an lhmp
// tensor file (written by scripts/torch_to_lhmp.py from a .pt), becomes our model by the official
// key names. The network is the same function as the official forward(): only the memory layout of
// the parameters differs (Linear weights [out, in] row-major → column-major; the concatenated
// models' first-layer input columns are reordered). No torch is linked or needed here.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "lhmp/nemo/ModelFile.hpp"
#include "lhmp/nemo/NemoConfig.hpp"

namespace lhmp::nemo {

/// One tensor of a state_dict, as float32 in C (row-major) order.
struct NamedTensor {
  std::string name;
  std::string dtype;  ///< the checkpoint's dtype ("float32", "float64", ...), converted to float32
  std::vector<std::int64_t> shape;
  std::vector<float> values;
};

/// The tensors of one state_dict ("lhmp-tensors" file, scripts/torch_to_lhmp.py).
struct TensorFile {
  std::string container;  ///< the checkpoint key that held the state_dict ("" for a plain one)
  std::vector<NamedTensor> tensors;
  const NamedTensor* find(const std::string& name) const;
};

inline constexpr char kTensorFileMagic[9] = "LHMPTNSR";

/// Reads an "lhmp-tensors" file. Throws IoError if it cannot be read, ParseError naming the file
/// for a wrong magic, a malformed header, a tensor whose count differs from its shape's product,
/// or offsets outside the payload.
TensorFile readTensorFile(const std::string& path);

/// The official model classes (models.py of the official NeMo code).
enum class OfficialModel { kSirenHybrid, kSirenHybridV2, kTimeGrid, kFourier, kFeature };
/// The class name, e.g. "MoDGMMSirenHybridModel".
std::string toString(OfficialModel m);
/// The class a network config corresponds to: siren → MoDGMMSirenHybridModel (layer_norm false) or
/// MoDGMMSirenHybridModel_v2 (layer_norm true); grid → MoDGMMFeatureTimeModel; fourier →
/// MoDGMMFeatureFFModel; none → MoDGMMFeatureModel (static).
OfficialModel officialModelFor(const NetworkConfig& network);
/// A class that a state_dict fits, with the network config (sizes read from the shapes) under
/// which its keys and shapes are exactly the state_dict's.
struct OfficialFit {
  OfficialModel model;
  NetworkConfig network;
};
/// Every class whose keys AND shapes the state_dict has exactly (the sizes read from the shapes;
/// the rest of the config from base). Empty if none fits.
std::vector<OfficialFit> fittingOfficialModels(const TensorFile& tensors,
                                               const NetworkConfig& base);
/// The first class that fits (fittingOfficialModels with the default config), or std::nullopt.
std::optional<OfficialModel> guessOfficialModel(const TensorFile& tensors);

/// Builds our model from an official state_dict. config gives the architecture (the sizes every
/// tensor must have) and the normalisation; for time_mode linear, config.normalization.t_min /
/// t_max must be set by the caller (the YAML does not hold them). The training section is kept in
/// the model's training config. Every mismatch — a missing key, an unexpected key, a wrong shape
/// (naming the expected and the found shape and the config keys that set each size) — is
/// collected and thrown as one InvalidArgument, prefixed with `source`. Also refused: SIREN
/// frequencies other than the official ω0 = 30 / 1 (models.py hard-codes them; a checkpoint does
/// not store them), non-finite values, and a config whose network.layer_norm / network.grid_index
/// differ from the class's (MoDGMMFeatureModel: true / unit; the others: centered, LayerNorm only
/// in MoDGMMSirenHybridModel_v2). A mismatch message ends with a hint for every class whose keys
/// and shapes really fit (fittingOfficialModels), with the settings and sizes to use.
NemoModel importOfficialStateDict(const TensorFile& tensors, const NemoConfig& config,
                                  const std::string& source);

}  // namespace lhmp::nemo
