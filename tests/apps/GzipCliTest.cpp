// lhmp eval-nll on a truncated .gz recording (issue 37, item 1): a clear error naming the file and
// an exit status in 1-123, no JSON written. Before, the rows decoded so far were scored as if they
// were the whole file and the command exited 0.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <zlib.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "support/LhmpCli.hpp"

namespace {

namespace fs = std::filesystem;
using lhmp::test::kSrc;
using lhmp::test::readJson;
using lhmp::test::run;
using ::testing::HasSubstr;

// The decoded text of a gzip file (zlib's own reader, not lhmp's).
std::string gunzip(const std::string& path) {
  gzFile g = gzopen(path.c_str(), "rb");
  EXPECT_NE(g, nullptr) << path;
  std::string out;
  char buf[1 << 16];
  int n;
  while ((n = gzread(g, buf, sizeof buf)) > 0) out.append(buf, static_cast<std::size_t>(n));
  gzclose(g);
  return out;
}

std::string gzipOf(const std::string& text) {
  uLongf cap = compressBound(static_cast<uLong>(text.size())) + 64;
  std::string out(cap, '\0');
  z_stream zs{};
  EXPECT_EQ(deflateInit2(&zs, 6, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY), Z_OK);
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(text.data()));
  zs.avail_in = static_cast<uInt>(text.size());
  zs.next_out = reinterpret_cast<Bytef*>(out.data());
  zs.avail_out = static_cast<uInt>(cap);
  EXPECT_EQ(deflate(&zs, Z_FINISH), Z_STREAM_END);
  out.resize(zs.total_out);
  deflateEnd(&zs);
  return out;
}

void writeBytes(const fs::path& p, const std::string& bytes) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

TEST(EvalNllGzip, ATruncatedRecordingIsAnErrorNamingTheFile) {
  const auto d = lhmp::test::tmpDir("lhmp_gzip_cli_");
  const std::string text = gunzip(kSrc + "/data/atc/atc-1024-20_test.csv.gz");
  ASSERT_GT(text.size(), 10000u);
  const std::string gz = gzipOf(text);
  const std::string map = " --map " + kSrc + "/data/atc/cliff_map_20121024_full_day.csv";
  // The same recording, intact: scored (the control).
  writeBytes(d / "ok.csv.gz", gz);
  auto r = run("eval-nll" + map + " --data " + (d / "ok.csv.gz").string() + " --json " +
               (d / "ok.json").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(
      readJson(d / "ok.json")["n"].get<int>() + readJson(d / "ok.json")["excluded"].get<int>(),
      1332);
  // Without its 8-byte trailer (CRC-32 and length): every row is there, yet the file is cut.
  const fs::path bad = d / "no_trailer.csv.gz";
  writeBytes(bad, gz.substr(0, gz.size() - 8));
  r = run("eval-nll" + map + " --data " + bad.string() + " --json " + (d / "o.json").string());
  EXPECT_GE(r.status, 1) << r.output;
  EXPECT_LE(r.status, 123) << r.output;
  EXPECT_THAT(r.output, HasSubstr(bad.string() + ": truncated gzip stream"));
  EXPECT_FALSE(fs::exists(d / "o.json"));
  // Cut in the middle of the compressed data.
  const fs::path half = d / "half.csv.gz";
  writeBytes(half, gz.substr(0, gz.size() / 2));
  r = run("eval-nll" + map + " --data " + half.string() + " --json " + (d / "o.json").string());
  EXPECT_GE(r.status, 1) << r.output;
  EXPECT_LE(r.status, 123) << r.output;
  EXPECT_THAT(r.output, HasSubstr(half.string() + ":"));
  EXPECT_FALSE(fs::exists(d / "o.json"));
}

}  // namespace
