// Issue 37 item 7: `lhmp eval-nll` reads and scores its samples in chunks. A run in chunks of a
// few samples (the hidden --chunk-samples) gives exactly the results of a run in one chunk: the
// same summary JSON (every key but the timings), the same per-sample CSV bytes, the same by-hour
// and time-covered breakdowns; from recordings and from a .lhmpd cache; and the JSON times the
// reading of the data alone (data_load_s).

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "support/LhmpCli.hpp"

namespace {

using lhmp::test::kDataDir;
using lhmp::test::kSrc;
using lhmp::test::readJson;
using lhmp::test::run;

namespace fs = std::filesystem;
using ::testing::HasSubstr;

const std::string kCliff = kSrc + "/data/atc/cliff_map_20121024_full_day.csv";
const std::string kTrain = kSrc + "/data/atc/atc-1024-20_train.csv.gz";
const std::string kTest = kSrc + "/data/atc/atc-1024-20_test.csv.gz";

std::string bytesOf(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Runs eval-nll with `args` twice, in one chunk and in chunks of `chunk`, and checks that the two
// give the same results; returns the one-chunk JSON.
nlohmann::json expectChunkedIsWhole(const fs::path& d, const std::string& args, int chunk) {
  const std::string one = (d / "one").string(), many = (d / "many").string();
  auto r = run("eval-nll --quiet " + args + " --chunk-samples 100000000 --json " + one +
               ".json --per-sample " + one + ".csv");
  EXPECT_EQ(r.status, 0) << r.output;
  r = run("eval-nll --quiet " + args + " --chunk-samples " + std::to_string(chunk) + " --json " +
          many + ".json --per-sample " + many + ".csv");
  EXPECT_EQ(r.status, 0) << r.output;
  nlohmann::json a = readJson(one + ".json"), b = readJson(many + ".json");
  for (const char* k : {"load_s", "data_load_s", "data_load_cpu_s", "score_s"}) {
    EXPECT_TRUE(a.contains(k)) << k;
    EXPECT_TRUE(b.contains(k)) << k;
    a.erase(k);
    b.erase(k);
  }
  EXPECT_EQ(a.dump(), b.dump()) << args;
  const std::string ca = bytesOf(one + ".csv"), cb = bytesOf(many + ".csv");
  EXPECT_EQ(ca, cb) << args;
  // One CSV row per scored sample, more samples than chunks.
  EXPECT_EQ(static_cast<long>(std::count(ca.begin(), ca.end(), '\n')), a["n"].get<long>() + 1);
  EXPECT_GT(a["n"].get<long>(), 3 * chunk);
  return a;
}

TEST(EvalNllStream, ChunksGiveTheWholeFileResults) {
  const auto d = lhmp::test::tmpDir("lhmp_eval_stream_");
  // Two recordings (the chunks straddle the file boundary), bounds, the person split, by hour.
  const auto j =
      expectChunkedIsWhole(d,
                           "--map " + kCliff + " --data " + kTrain + " " + kTest +
                               " --bounds -40 40 -30 20 --persons test --utc-offset-h 8.75",
                           7);
  EXPECT_GT(j["excluded"].get<int>(), 0);
  EXPECT_GT(j["excluded_by_persons"].get<int>(), 0);
  // The 20:00 recording (UTC+9) spans 19:45-20:11 at UTC+8.75: two local hours.
  ASSERT_EQ(j["by_local_hour"].size(), 2u);
  EXPECT_EQ(j["by_local_hour"][0]["hour"], 19);
  EXPECT_EQ(j["by_local_hour"][0]["n"].get<int>() + j["by_local_hour"][1]["n"].get<int>(),
            j["n"].get<int>());
  // Samples of one hour left out, in chunks of 1000 (a chunk may lose all its samples).
  const auto x = expectChunkedIsWhole(
      d, "--map " + kCliff + " --data " + kTest + " --utc-offset-h 8.75 --exclude-hours 19", 50);
  EXPECT_GT(x["excluded_by_time"].get<int>(), 0);
  ASSERT_EQ(x["by_local_hour"].size(), 1u);
  EXPECT_EQ(x["by_local_hour"][0]["hour"], 20);
}

TEST(EvalNllStream, TimeFallbackBreakdownIsTheWholeFileOne) {
  // A time-indexed map whose one interval covers the first part of the 20:00 recording only: the
  // later samples fall back to it, and the time-covered summary is written.
  const auto d = lhmp::test::tmpDir("lhmp_eval_stream_");
  std::ofstream(d / "seq.yaml") << "type: sequence\ntime_base: hour_of_day\nutc_offset_h: 9\n"
                                << "maps:\n  - {start: 20, end: 20.2, file: \"" << kCliff
                                << "\", format: cliff-matlab-csv}\n";
  const auto j = expectChunkedIsWhole(
      d, "--map " + (d / "seq.yaml").string() + " --data " + kTest + " --utc-offset-h 9", 13);
  EXPECT_GT(j["time_fallback"].get<int>(), 0);
  ASSERT_TRUE(j.contains("time_covered"));
  EXPECT_GT(j["time_covered"]["n"].get<int>(), 0);
  EXPECT_LT(j["time_covered"]["n"].get<int>(), j["n"].get<int>());
}

TEST(EvalNllStream, PackedCacheGivesTheRecordingsResults) {
  const auto d = lhmp::test::tmpDir("lhmp_eval_stream_");
  const std::string cache = (d / "atc.lhmpd").string();
  auto r = run("pack " + kTrain + " " + kTest + " --out " + cache);
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string sel = " --bounds -60 80 -40 20 --persons train";
  const auto c = expectChunkedIsWhole(d, "--map " + kCliff + " --data " + cache + sel, 100);
  const auto rec =
      expectChunkedIsWhole(d, "--map " + kCliff + " --data " + kTrain + " " + kTest + sel, 100);
  for (const char* k : {"n", "nll_mean", "nll_std", "not_found", "excluded", "excluded_by_persons"})
    EXPECT_EQ(c[k], rec[k]) << k;
}

TEST(EvalNllStream, JsonTimesTheDataReadingAlone) {
  const auto d = lhmp::test::tmpDir("lhmp_eval_stream_");
  const auto r = run("eval-nll --quiet --map " + kCliff + " --data " + kTest + " --json " +
                     (d / "o.json").string());
  ASSERT_EQ(r.status, 0) << r.output;
  const auto j = readJson(d / "o.json");
  ASSERT_TRUE(j.contains("data_load_s"));
  const double data_s = j["data_load_s"].get<double>(), load_s = j["load_s"].get<double>();
  EXPECT_GT(data_s, 0.0);
  EXPECT_LE(data_s, load_s);  // load_s is the map and the data together, as before
  EXPECT_TRUE(j.contains("score_s"));
  // A bad chunk size is refused like any numeric option.
  const auto bad = run("eval-nll --map " + kCliff + " --data " + kTest +
                       " --chunk-samples 0 --json " + (d / "b.json").string());
  EXPECT_NE(bad.status, 0);
  EXPECT_THAT(bad.output, HasSubstr("--chunk-samples = 0"));
  EXPECT_FALSE(fs::exists(d / "b.json"));
}

TEST(EvalNllStream, FailedReadLeavesNoPerSampleFile) {
  // An error in the second file comes after the first file's chunks were scored and written to
  // the temporary CSV: neither output may appear, and no temporary file may be left.
  const auto d = lhmp::test::tmpDir("lhmp_eval_stream_");
  const auto r = run("eval-nll --map " + kCliff + " --data " + kTest + " " + kSrc +
                     "/tests/data/atc_non_numeric.csv --chunk-samples 10 --json " +
                     (d / "o.json").string() + " --per-sample " + (d / "o.csv").string());
  EXPECT_NE(r.status, 0);
  EXPECT_THAT(r.output, HasSubstr("atc_non_numeric.csv:2: field 4 (y)"));
  EXPECT_FALSE(fs::exists(d / "o.json"));
  EXPECT_FALSE(fs::exists(d / "o.csv"));
  EXPECT_TRUE(fs::is_empty(d));
}

}  // namespace
