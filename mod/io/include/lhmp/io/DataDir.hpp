#pragma once
// The data location: where the larger recordings and the authors' map files live (docs/data.md).
// scripts/get-data installs them there; configs and manifests name them as ${LHMP_DATA_DIR}/...

#include <string>

namespace lhmp::io {

/// The data location: the environment variable LHMP_DATA_DIR when it is set and not empty, else
/// the build's default (the CMake cache variable LHMP_DATA_DIR, by default `datasets/` in the
/// source tree). The folder need not exist. Thread-safe as long as nobody changes the environment.
std::string dataDir();

/// Resolves a path written in a config file or manifest. A leading `${LHMP_DATA_DIR}` or
/// `$LHMP_DATA_DIR` (followed by `/` or the end) is replaced by dataDir(); any other relative path
/// is taken relative to `base_dir` (the config file's folder); absolute paths stay as they are.
/// The result is lexically normalised.
std::string resolveConfigPath(const std::string& written, const std::string& base_dir);

}  // namespace lhmp::io
