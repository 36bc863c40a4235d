#pragma once
// The small NeMo training set-up shared by the trainer and update tests (tests/nemo/): a tiny
// network over x ∈ [0, 10], y ∈ [−5, 5] m, and samples of a synthetic flow field.

#include <cstdint>
#include <random>
#include <vector>

#include "lhmp/mod/Angles.hpp"
#include "lhmp/mod/Data.hpp"
#include "lhmp/nemo/NemoConfig.hpp"

namespace lhmp::nemo::testing {

/// 4 × 4 × 4 grid, J = 2, 30 epochs of batch 64 at 3e-3, 2 threads, seed 3.
inline NemoConfig tinyTrainingConfig() {
  NemoConfig c;
  c.network.grid_height = 4;
  c.network.grid_width = 4;
  c.network.grid_features = 4;
  c.network.spatial_hidden = 32;
  c.network.spatial_out = 16;
  c.network.siren_hidden = 16;
  c.network.components = 2;
  c.normalization.x_min = 0;
  c.normalization.x_max = 10;
  c.normalization.y_min = -5;
  c.normalization.y_max = 5;
  c.training.epochs = 30;
  c.training.batch_size = 64;
  c.training.learning_rate = 3e-3;
  c.training.threads = 2;
  c.training.seed = 3;
  return c;
}

/// n samples of the flow heading(x, y, t) with speed 1.2 m/s and N(0, 0.05) noise on speed and
/// heading, uniform over the box and t ∈ [t0, t1), 4 samples per person (ids from id0).
template <class Heading>
std::vector<VelocitySample> flowWorld(int n, std::uint64_t seed, Heading heading, double t0 = 0,
                                      double t1 = 86400, std::int64_t id0 = 0) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> ux(0, 10), uy(-5, 5), ut(t0, t1);
  std::normal_distribution<double> noise(0.0, 0.05);
  std::vector<VelocitySample> s;
  for (int i = 0; i < n; ++i) {
    VelocitySample v;
    v.x_m = ux(rng);
    v.y_m = uy(rng);
    v.t_s = ut(rng);
    v.person_id = id0 + i / 4;
    v.speed_mps = 1.2 + noise(rng);
    v.heading_rad = wrapTo2Pi(heading(v.x_m, v.y_m, v.t_s) + noise(rng));
    s.push_back(v);
  }
  return s;
}

}  // namespace lhmp::nemo::testing
