#pragma once
// Helpers of the CLI integration tests: run the built `lhmp` binary, read its JSON, get a fresh
// temporary folder per test.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "lhmp/io/DataDir.hpp"

namespace lhmp::test {

namespace fs = std::filesystem;

inline const std::string kLhmp = std::string(LHMP_BINARY_DIR) + "/apps/lhmp";
inline const std::string kSrc = LHMP_SOURCE_DIR;
/// The data location (scripts/get-data installs the recordings there); tests that need it skip
/// when it is absent.
inline const std::string kDataDir = lhmp::io::dataDir();

struct Run {
  int status;          ///< exit code (−1 if the process did not exit normally)
  std::string output;  ///< stdout and stderr together
};

/// Runs `lhmp ARGS` through the shell.
inline Run run(const std::string& args) {
  const std::string cmd = kLhmp + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf{};
  while (p && fgets(buf.data(), buf.size(), p)) out += buf.data();
  const int st = p ? pclose(p) : -1;
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, out};
}

inline nlohmann::json readJson(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

/// An empty folder named after the prefix and the running test.
inline fs::path tmpDir(const std::string& prefix = "lhmp_cli_") {
  const fs::path d =
      fs::temp_directory_path() /
      (prefix + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

}  // namespace lhmp::test
