// The shipped CLiFF / Online CLiFF build configs load and validate; bad keys and values are
// rejected with the key named.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <limits>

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
  for (const char* f : {"configs/ethucy/cliff.yaml", "configs/ethucy/online_cliff.yaml"}) {
    if (std::filesystem::exists(config(f))) {
      EXPECT_NO_THROW(loadCliffBuildConfig(config(f))) << f;
    }
  }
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

std::string messageOf(const std::string& path) {
  try {
    loadCliffBuildConfig(path);
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(CliffConfig, MessagesNameFileLineKeyValueAndRule) {
  const auto p = writeTemp("msg.yaml", "type: cliff\ncliff:\n  mean_shift:\n    valley_ratio: 2\n");
  EXPECT_EQ(messageOf(p), p + ":4: cliff.mean_shift.valley_ratio = 2; must be in [0, 1]");
  const auto q = writeTemp("msg2.yaml", "type: online-cliff\nonline:\n  decay: 0\nsequence: {}\n");
  EXPECT_EQ(messageOf(q), q + ":3: online.decay = 0; must be in (0, 1]");
  const auto r = writeTemp("msg3.yaml", "type: batch\n");
  EXPECT_EQ(messageOf(r), r + ":1: type = 'batch'; must be one of cliff, online-cliff");
  const auto t = writeTemp("msg4.yaml", "sequence:\n  time_base: weekly\n");
  EXPECT_EQ(messageOf(t),
            t + ":2: sequence.time_base = 'weekly'; must be one of hour_of_day, absolute");
  const auto u = writeTemp("msg5.yaml", "cliff:\n  em:\n    tol: 1\n");
  EXPECT_EQ(
      messageOf(u),
      u + ":3: unknown key 'cliff.em.tol'; known keys: tolerance, max_iterations, stop, init, "
          "data, zero_below_eps");
  const auto v = writeTemp("msg6.yaml", "sequence:\n  interval_s: 7000\n");
  EXPECT_EQ(messageOf(v),
            v + ":2: sequence.interval_s = 7000; must divide 86400 for time_base hour_of_day");
  CliffFitOptions f;
  f.min_cluster_size = 0;
  try {
    f.validate();
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_STREQ(e.what(), "cliff.min_cluster_size = 0; must be >= 1");
  }
}

TEST(CliffConfig, EffectiveConfigReadsBack) {
  for (const char* f : {"configs/atc/cliff_hourly.yaml", "configs/atc/online_cliff.yaml"}) {
    const auto c = loadCliffBuildConfig(config(f));
    const auto back = loadCliffBuildConfig(writeTemp("eff.yaml", toYaml(c)));
    EXPECT_EQ(toYaml(back), toYaml(c)) << f;
  }
  CliffBuildConfig c;
  c.cliff.fit.max_condition = std::numeric_limits<double>::infinity();
  c.cliff.fit.mode_valley_ratio = 0.1;
  c.sequence = SequenceOptions{};
  c.sequence->time_base = TimeBase::kAbsolute;
  c.sequence->interval_s = 200;
  const std::string y = toYaml(c);
  EXPECT_EQ(y.find("online:"), std::string::npos) << y;  // batch CLiFF: no online section
  const auto back = loadCliffBuildConfig(writeTemp("eff2.yaml", y));
  EXPECT_EQ(toYaml(back), y);
  EXPECT_EQ(back.cliff.fit.max_condition, c.cliff.fit.max_condition);
  ASSERT_TRUE(back.sequence);
  EXPECT_EQ(back.sequence->time_base, TimeBase::kAbsolute);
}

}  // namespace
}  // namespace lhmp::cliff
