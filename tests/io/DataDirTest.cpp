// The data location and the paths configs write relative to it (docs/data.md).

#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "lhmp/io/DataDir.hpp"

namespace {

using lhmp::io::dataDir;
using lhmp::io::resolveConfigPath;

/// Sets LHMP_DATA_DIR for one test and restores what was there.
class DataDirEnv : public ::testing::Test {
 protected:
  void SetUp() override {
    const char* old = std::getenv("LHMP_DATA_DIR");
    had_ = old != nullptr;
    if (had_) old_ = old;
  }
  void TearDown() override {
    if (had_)
      setenv("LHMP_DATA_DIR", old_.c_str(), 1);
    else
      unsetenv("LHMP_DATA_DIR");
  }

 private:
  bool had_ = false;
  std::string old_;
};

TEST_F(DataDirEnv, EnvironmentWinsOverTheBuildDefault) {
  setenv("LHMP_DATA_DIR", "/data/recordings", 1);
  EXPECT_EQ(dataDir(), "/data/recordings");
  unsetenv("LHMP_DATA_DIR");
  EXPECT_FALSE(dataDir().empty());
  EXPECT_NE(dataDir(), "/data/recordings");
  setenv("LHMP_DATA_DIR", "", 1);  // empty counts as unset
  EXPECT_NE(dataDir(), "");
}

TEST_F(DataDirEnv, ConfigPathsResolveAgainstTheDataLocationOrTheConfigFolder) {
  setenv("LHMP_DATA_DIR", "/data/recordings", 1);
  EXPECT_EQ(resolveConfigPath("${LHMP_DATA_DIR}/atc/maps/m.png", "/cfg/atc"),
            "/data/recordings/atc/maps/m.png");
  EXPECT_EQ(resolveConfigPath("$LHMP_DATA_DIR/atc/../eth/x.txt", "/cfg"),
            "/data/recordings/eth/x.txt");
  EXPECT_EQ(resolveConfigPath("${LHMP_DATA_DIR}", "/cfg"), "/data/recordings");
  EXPECT_EQ(resolveConfigPath("maps/h09.csv", "/cfg/atc"), "/cfg/atc/maps/h09.csv");
  EXPECT_EQ(resolveConfigPath("../../x.csv", "/cfg/atc/deep"), "/cfg/x.csv");
  EXPECT_EQ(resolveConfigPath("/abs/x.csv", "/cfg"), "/abs/x.csv");
  // Only the whole variable name at the start counts; anything else is an ordinary relative path.
  EXPECT_EQ(resolveConfigPath("$LHMP_DATA_DIRX/a", "/cfg"), "/cfg/$LHMP_DATA_DIRX/a");
  EXPECT_EQ(resolveConfigPath("sub/${LHMP_DATA_DIR}/a", "/cfg"), "/cfg/sub/${LHMP_DATA_DIR}/a");
}

}  // namespace
