#pragma once
// The tiny NeMo network of the scale tests (tests/scale/): small enough to train in milliseconds.
// TrainGoldenTest's recorded parameter hashes were made with exactly these values: changing one
// changes every golden hash.

#include "lhmp/nemo/NemoConfig.hpp"

namespace lhmp::nemo::testing {

inline NemoConfig tinyNemoConfig() {
  NemoConfig c;
  c.network.grid_height = 4;
  c.network.grid_width = 5;
  c.network.grid_features = 4;
  c.network.spatial_hidden = 16;
  c.network.spatial_out = 8;
  c.network.siren_hidden = 8;
  c.network.components = 2;
  c.normalization.x_min = 0;
  c.normalization.x_max = 10;
  c.normalization.y_min = -5;
  c.normalization.y_max = 5;
  c.training.epochs = 3;
  c.training.batch_size = 32;
  c.training.learning_rate = 3e-3;
  c.training.threads = 2;
  c.training.seed = 11;
  return c;
}

}  // namespace lhmp::nemo::testing
