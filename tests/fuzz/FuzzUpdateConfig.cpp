// Fuzz target: `lhmp update`'s config (the `update:` section, configs/atc/online_nemo.yaml). A
// config that parses must validate and survive a round trip through toYaml unchanged.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "FuzzCommon.hpp"
#include "lhmp/nemo/Update.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  lhmp::fuzz::TempInput in(data, size, ".yaml");
  lhmp::fuzz::expectOnlyLhmpErrors([&] {
    const auto o = lhmp::nemo::loadUpdateConfig(in.path());
    o.validate();
    const std::string y = lhmp::nemo::toYaml(o);
    const std::string again = lhmp::nemo::toYaml(lhmp::nemo::parseUpdateConfig(y, "<round trip>"));
    if (again != y) {
      std::fprintf(stderr, "round trip differs:\n%s\n---\n%s\n", y.c_str(), again.c_str());
      std::abort();
    }
  });
  return 0;
}
