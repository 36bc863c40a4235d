// Fuzz target: YAML manifests (and through them the YAML guard against deep nesting).
#include <cstdint>

#include "FuzzCommon.hpp"
#include "lhmp/io/Manifest.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  lhmp::fuzz::TempInput in(data, size, ".yaml");
  lhmp::fuzz::expectOnlyLhmpErrors([&] { lhmp::io::readManifest(in.path()); });
  return 0;
}
