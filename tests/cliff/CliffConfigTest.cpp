// The shipped CLiFF / Online CLiFF build configs load and validate; bad keys and values are
// rejected with the key named.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "lhmp/cliff/CliffConfig.hpp"
#include "lhmp/mod/Error.hpp"

namespace lhmp::cliff {
namespace {

std::string config(const std::string& rel) { return std::string(LHMP_SOURCE_DIR) + "/" + rel; }

TEST(CliffConfig, ShippedConfigsLoadAndValidate) {
  const auto hourly = loadCliffBuildConfig(config("configs/atc/cliff_hourly.yaml"));
  EXPECT_EQ(hourly.type, "cliff");
  ASSERT_TRUE(hourly.sequence);
  EXPECT_EQ(hourly.sequence->utc_offset_h, 9.0);
  EXPECT_EQ(hourly.sequence->time_base, TimeBase::kHourOfDay);
  const auto online = loadCliffBuildConfig(config("configs/atc/online_cliff.yaml"));
  EXPECT_EQ(online.type, "online-cliff");
  EXPECT_EQ(online.online.decay, 0.5);
  EXPECT_EQ(online.online.novelty_threshold, 0.1);
  for (const char* f : {"configs/ethucy/cliff.yaml", "configs/ethucy/online_cliff.yaml"})
    if (std::filesystem::exists(config(f))) EXPECT_NO_THROW(loadCliffBuildConfig(config(f))) << f;
}

std::string writeTemp(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::path(LHMP_BINARY_DIR) / "test_cliff_tmp";
  std::filesystem::create_directories(dir);
  const auto p = (dir / name).string();
  std::ofstream(p) << text;
  return p;
}

TEST(CliffConfig, UnknownKeyIsAnErrorNamingIt) {
  const auto p = writeTemp("bad_key.yaml", "type: cliff\ncliff:\n  grid_step: 1\n");
  try {
    loadCliffBuildConfig(p);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("grid_step"), std::string::npos) << e.what();
  }
}

TEST(CliffConfig, BadValueNamesTheRule) {
  const auto p = writeTemp("bad_value.yaml", "type: cliff\ncliff:\n  radius_m: -1\n");
  try {
    loadCliffBuildConfig(p);
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("cliff.radius_m"), std::string::npos) << e.what();
  }
  const auto q = writeTemp("online_no_seq.yaml", "type: online-cliff\n");
  EXPECT_THROW(loadCliffBuildConfig(q), InvalidArgument);
}

}  // namespace
}  // namespace lhmp::cliff
