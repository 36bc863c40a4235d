// Fuzz target: the torch-import intermediate file ("lhmp-tensors", written by
// scripts/torch_to_lhmp.py and read by `lhmp import-torch`): the reader, its promises (values match
// each shape), the model guess and the import into a tiny config of the guessed class.
#include <cstdint>
#include <cstdlib>

#include "FuzzCommon.hpp"
#include "lhmp/nemo/TorchImport.hpp"

namespace {

// The tiny architecture the seed corpus files are written for (tests/fuzz/corpus/tensors).
lhmp::nemo::NemoConfig tiny(lhmp::nemo::OfficialModel m) {
  using lhmp::nemo::OfficialModel;
  using lhmp::nemo::TimeEncoding;
  lhmp::nemo::NemoConfig c;
  c.network.grid_height = 2;
  c.network.grid_width = 3;
  c.network.grid_features = 2;
  c.network.spatial_hidden = 3;
  c.network.spatial_out = 2;
  c.network.siren_hidden = 2;
  c.network.time_grid_bins = 2;
  c.network.time_grid_features = 2;
  c.network.fourier_frequencies = 1;
  c.network.components = 1;
  c.network.time_encoding = m == OfficialModel::kTimeGrid  ? TimeEncoding::kGrid
                            : m == OfficialModel::kFourier ? TimeEncoding::kFourier
                                                           : TimeEncoding::kSiren;
  c.network.layer_norm = m == OfficialModel::kSirenHybridV2;
  return c;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  lhmp::fuzz::TempInput in(data, size, ".tensors");
  lhmp::fuzz::expectOnlyLhmpErrors([&] {
    const auto f = lhmp::nemo::readTensorFile(in.path());
    for (const auto& t : f.tensors) {
      std::uint64_t n = 1;
      for (auto d : t.shape) {
        if (d < 0 || __builtin_mul_overflow(n, static_cast<std::uint64_t>(d), &n)) std::abort();
      }
      if (n != t.values.size()) std::abort();
    }
    const auto m = lhmp::nemo::guessOfficialModel(f);
    if (!m) return;
    lhmp::nemo::importOfficialStateDict(f, tiny(*m), "<fuzz>");
  });
  return 0;
}
