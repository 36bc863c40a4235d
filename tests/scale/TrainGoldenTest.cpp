// Guards "results at today's sizes are unchanged" (issue 20): tiny deterministic training runs
// whose parameters were hashed before the trainer's data structures became compact (columnar rows,
// 32-bit indices, the streaming input, data-parallel workers and the MPI path). The final
// validation NLL is checked on every machine (to 1e-4 where the vector width differs); the
// parameter bytes are checked where the build has the same vector instruction set as the machine
// that recorded them (the float sums of Eigen's kernels depend on the vector width,
// -march=native).

#include <gtest/gtest.h>

#include <cstdio>
#include <random>
#include <string>

#include "lhmp/mod/Angles.hpp"
#include "lhmp/nemo/Trainer.hpp"
#include "scale/TinyNemo.hpp"

namespace lhmp::nemo {
namespace {

NemoConfig tiny() { return testing::tinyNemoConfig(); }

// A flow world with hand-rolled draws (no <random> distributions: their algorithms are the
// library's) so the data is the same everywhere.
std::vector<VelocitySample> world(int n) {
  std::mt19937_64 rng(5);
  auto u = [&] { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };
  std::vector<VelocitySample> s;
  for (int i = 0; i < n; ++i) {
    VelocitySample v;
    v.x_m = 10 * u();
    v.y_m = -5 + 10 * u();
    v.t_s = 1351040400.0 + 43200 * u();
    v.person_id = 1000 + i / 5;
    v.speed_mps = 1.0 + 0.4 * u();
    v.heading_rad = wrapTo2Pi((v.y_m > 0 ? 0.0 : 3.1) + 0.3 * (u() - 0.5));
    s.push_back(v);
  }
  return s;
}

std::uint64_t hashParams(const std::vector<float>& p) {
  std::uint64_t h = 1469598103934665603ull;
  const auto* b = reinterpret_cast<const unsigned char*>(p.data());
  for (std::size_t i = 0; i < p.size() * sizeof(float); ++i) h = (h ^ b[i]) * 1099511628211ull;
  return h;
}

struct Golden {
  const char* name;
  std::uint64_t hash;
  double val_nll;
};

NemoConfig variant(const std::string& name) {
  NemoConfig c = tiny();
  if (name == "rows") c.training.split = SplitMode::kRow;
  if (name == "blocks") {
    c.training.split = SplitMode::kTimeBlocks;
    c.training.block_s = 3600;
    c.training.block_modulus = 4;
  }
  if (name == "dropout_wd") {
    c.network.dropout = 0.2;
    c.training.weight_decay = 0.01;
    c.training.grid_smoothness = 0.001;
  }
  if (name == "linear_1thread") {
    c.normalization.time_mode = TimeMode::kLinear;
    c.training.threads = 1;
  }
  return c;
}

#if defined(__AVX512F__)
constexpr const char* kIsa = "avx512";
#elif defined(__AVX2__)
constexpr const char* kIsa = "avx2";
#else
constexpr const char* kIsa = "other";
#endif
// Recorded on the machine whose instruction set is kRecordedIsa, before issue 20's changes.
constexpr const char* kRecordedIsa = "avx512";

TEST(TrainGolden, TinyRunsAreTheOnesRecordedBeforeTheCompactTrainer) {
  const Golden golden[] = {
      {"person", 0x39effb61baddcaf5ull, 1.2704962541659672},
      {"rows", 0x4be45856c78368fcull, 1.4088941742976506},
      {"blocks", 0x396074388f000936ull, 3.8167250415905802},
      {"dropout_wd", 0x2f9cc145913f7186ull, 1.8107431381940842},
      {"linear_1thread", 0x31ae9f1d393e96caull, 1.8867446074883143},
  };
  const auto data = world(600);
  for (const auto& g : golden) {
    const TrainResult r = train(variant(g.name), data);
    std::printf("      {\"%s\", 0x%016llxull, %.17g},\n", g.name,
                static_cast<unsigned long long>(hashParams(r.model.params)), r.best_validation_nll);
    // Same vector width: the very same numbers; another: the float sums' order differs a little.
    const double tol = std::string(kIsa) == kRecordedIsa ? 1e-12 : 1e-4;
    EXPECT_NEAR(r.best_validation_nll, g.val_nll, tol) << g.name;
    if (std::string(kIsa) == kRecordedIsa) {
      EXPECT_EQ(hashParams(r.model.params), g.hash) << g.name;
    }
  }
  std::printf("isa %s\n", kIsa);
}

}  // namespace
}  // namespace lhmp::nemo
