#pragma once
// Scratch files of the predictor tests: a per-process directory under the system's temp
// directory, and whole-file reads and writes (model files edited byte for byte).
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace lhmp::predictor::testing {

/// TEMP/PREFIX<pid>/name (the directory created).
inline std::filesystem::path scratchPath(const std::string& prefix, const std::string& name) {
  const std::filesystem::path d =
      std::filesystem::temp_directory_path() / (prefix + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  return d / name;
}

/// The file's bytes.
inline std::string readBytes(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

/// Writes `bytes` as the whole file.
inline void writeBytes(const std::filesystem::path& p, const std::string& bytes) {
  std::ofstream(p, std::ios::binary) << bytes;
}

}  // namespace lhmp::predictor::testing
