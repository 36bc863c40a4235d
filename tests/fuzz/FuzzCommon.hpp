#pragma once
// Shared pieces of the fuzz targets: inputs go through a temporary file (the readers take paths),
// and only lhmp::Error may escape a reader — anything else is a finding.

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "lhmp/mod/Error.hpp"

namespace lhmp::fuzz {

/// A file holding the fuzz input, removed on destruction.
class TempInput {
 public:
  TempInput(const std::uint8_t* data, std::size_t size, const char* suffix) {
    const char* dir = std::getenv("TMPDIR");
    path_ = std::string(dir ? dir : "/tmp") + "/lhmp_fuzz_" + std::to_string(::getpid()) + suffix;
    FILE* f = std::fopen(path_.c_str(), "wb");
    if (!f) std::abort();
    if (size) std::fwrite(data, 1, size, f);
    std::fclose(f);
  }
  ~TempInput() { std::remove(path_.c_str()); }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

/// Runs f; lhmp::Error is the expected outcome for bad input (printed if $LHMP_FUZZ_VERBOSE is
/// set). Any other exception aborts so the fuzzer (or the corpus test) reports it.
template <class F>
void expectOnlyLhmpErrors(F&& f) {
  try {
    f();
  } catch (const lhmp::Error& e) {
    // LHMP_FUZZ_VERBOSE=1: print what each input was refused for (to check a seed corpus).
    static const bool verbose = std::getenv("LHMP_FUZZ_VERBOSE") != nullptr;
    if (verbose) std::fprintf(stderr, "refused: %s\n", e.what());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "unexpected exception: %s\n", e.what());
    std::abort();
  }
}

}  // namespace lhmp::fuzz
