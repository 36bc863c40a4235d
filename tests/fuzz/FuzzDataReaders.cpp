// Fuzz target: the recording readers (atc, sgan, csv). The first byte picks the format.
#include <cstdint>

#include "FuzzCommon.hpp"
#include "lhmp/io/DataReaders.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  using lhmp::io::DataFormat;
  const DataFormat formats[] = {DataFormat::kAtc, DataFormat::kSgan, DataFormat::kCsv};
  lhmp::io::DataOptions o;
  o.format = formats[data[0] % 3];
  o.persons = static_cast<lhmp::io::PersonSelection>((data[0] / 3) % 3);
  lhmp::fuzz::TempInput in(data + 1, size - 1, ".data");
  lhmp::fuzz::expectOnlyLhmpErrors([&] {
    const auto d = lhmp::io::loadDataset({in.path()}, o);
    for (const auto& s : d.samples)
      if (!(s.speed_mps >= 0.0) || !(s.heading_rad >= 0.0 && s.heading_rad < 6.2831853071795865))
        std::abort();  // readers promise finite speed ≥ 0 and heading in [0, 2π)
  });
  return 0;
}
