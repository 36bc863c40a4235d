// Fuzz target: NeMo replay buffers (MODEL.replay, `lhmp update`'s bounded sample of the past;
// plain or gzip), then the promises the update relies on: at most `capacity` samples, each with a
// batch in [0, batches) and finite values.
#include <cmath>
#include <cstdint>
#include <cstdlib>

#include "FuzzCommon.hpp"
#include "lhmp/nemo/Update.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  lhmp::fuzz::TempInput in(data, size, ".replay");
  lhmp::fuzz::expectOnlyLhmpErrors([&] {
    const auto r = lhmp::nemo::loadReplay(in.path());
    if (r.capacity < 0 || r.batches < 0 || r.batch.size() != r.samples.size() ||
        r.size() > static_cast<std::size_t>(r.capacity))
      std::abort();
    for (std::size_t i = 0; i < r.size(); ++i) {
      const auto& s = r.samples[i];
      if (r.batch[i] < 0 || r.batch[i] >= r.batches) std::abort();
      if (!std::isfinite(s.t_s) || !std::isfinite(s.x_m) || !std::isfinite(s.y_m) ||
          !(s.speed_mps >= 0.0) || !(s.heading_rad >= 0.0 && s.heading_rad < 6.2831853071795865))
        std::abort();
    }
  });
  return 0;
}
