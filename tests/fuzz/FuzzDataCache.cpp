// Fuzz target: the packed recordings (`lhmp pack` output, .lhmpd) through their public reader API
// only, so it serves every version of the format: the magic test, the stated row count, the
// memory-mapped DataCache (whose constructor checks the header, the sizes and the checksum) and
// loadDataset, as every --data option reads a cache. The first byte picks the read options.
#include <cstdint>
#include <cstdlib>

#include "FuzzCommon.hpp"
#include "lhmp/io/DataCache.hpp"
#include "lhmp/io/DataReaders.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  lhmp::fuzz::TempInput in(data + 1, size - 1, ".lhmpd");
  const std::string& p = in.path();
  lhmp::fuzz::expectOnlyLhmpErrors([&] {
    if (!lhmp::io::isDataCache(p)) return;
    // The stated count is unverified, but it must never promise more rows than the file can hold
    // (loadDataset reserves that much memory up front).
    if (lhmp::io::dataCacheRows(p) > size / 48) std::abort();
    {
      const lhmp::io::DataCache c(p);
      const auto& seg = c.segments();
      if (seg.empty() || seg.front() != 0) std::abort();
      for (std::size_t k = 0; k < seg.size(); ++k)
        if (seg[k] > c.size() || (k > 0 && seg[k] < seg[k - 1])) std::abort();
      double sum = 0.0;
      for (std::size_t i = 0; i < c.size(); ++i) sum += c.sample(i).x_m;
      (void)sum;
    }
    lhmp::io::DataOptions o;
    o.persons = static_cast<lhmp::io::PersonSelection>(data[0] % 3);
    o.trajectories = (data[0] & 4) != 0;
    if (data[0] & 8) o.bounds = lhmp::Bounds{-10.0, 10.0, -10.0, 10.0};
    lhmp::io::loadDataset({p}, o);
  });
  return 0;
}
