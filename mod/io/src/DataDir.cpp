#include "lhmp/io/DataDir.hpp"

#include <cstdlib>
#include <filesystem>
#include <string_view>

#ifndef LHMP_DEFAULT_DATA_DIR
#define LHMP_DEFAULT_DATA_DIR "datasets"
#endif

namespace lhmp::io {

std::string dataDir() {
  const char* env = std::getenv("LHMP_DATA_DIR");  // NOLINT(concurrency-mt-unsafe): read only
  if (env != nullptr && *env != '\0') return env;
  return LHMP_DEFAULT_DATA_DIR;
}

std::string resolveConfigPath(const std::string& written, const std::string& base_dir) {
  namespace fs = std::filesystem;
  for (const std::string_view prefix : {"${LHMP_DATA_DIR}", "$LHMP_DATA_DIR"}) {
    if (written.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string rest = written.substr(prefix.size());
    if (!rest.empty() && rest.front() != '/') continue;  // e.g. $LHMP_DATA_DIRX: not ours
    fs::path p(dataDir());
    if (rest.size() > 1) p /= rest.substr(1);
    return p.lexically_normal().string();
  }
  fs::path p(written);
  if (p.is_relative()) p = fs::path(base_dir) / p;
  return p.lexically_normal().string();
}

}  // namespace lhmp::io
