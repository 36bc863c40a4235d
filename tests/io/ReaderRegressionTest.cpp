// What the fuzz targets of issue 37 found in the replay buffer, torch tensor file and .lhmpd
// readers, each as a test: the input is refused with a ParseError naming the file (before: a
// std::bad_alloc / std::length_error / std::out_of_range escaping the reader, or a silently wrong
// person id).

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "lhmp/io/DataCache.hpp"
#include "lhmp/io/DataReaders.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/nemo/TorchImport.hpp"
#include "lhmp/nemo/Update.hpp"

namespace lhmp {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

fs::path tmpDir() {
  const fs::path d = fs::temp_directory_path() /
                     ("lhmp_readers_" +
                      std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void writeBytes(const fs::path& p, const std::string& bytes) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

template <class F>
std::string parseErrorOf(F&& f) {
  try {
    f();
  } catch (const ParseError& e) {
    return e.what();
  }
  return "no ParseError";
}

std::string replay(const std::string& header, const std::string& rows) {
  return "# lhmp-nemo-replay 1\n" + header + "\nbatch,t,person_id,x,y,speed,heading\n" + rows;
}

TEST(ReplayFile, RefusesWhatSaveReplayNeverWrites) {
  const auto d = tmpDir();
  const fs::path p = d / "m.replay";
  const std::string h = "# capacity 10 batches 2 seen 4 samples 1";
  auto err = [&](const std::string& text) {
    writeBytes(p, text);
    return parseErrorOf([&] { nemo::loadReplay(p.string()); });
  };
  // The valid file, for reference: read exactly.
  writeBytes(p, replay(h, "1,1351065600.5,-12,3.25,-4,0.5,6.25\n"));
  const auto r = nemo::loadReplay(p.string());
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r.samples[0].person_id, -12);
  EXPECT_EQ(r.samples[0].heading_rad, 6.25);
  // std::stoll read "1e3" as person 1 (silently) and threw std::out_of_range on "1e30".
  EXPECT_THAT(err(replay(h, "1,1,1e3,3,4,0.5,1\n")),
              HasSubstr(p.string() + ":4: field 3 (person_id) = 1e3; must be an integer"));
  EXPECT_THAT(err(replay(h, "1,1,1e30,3,4,0.5,1\n")), HasSubstr("field 3 (person_id) = 1e30"));
  EXPECT_THAT(err(replay(h, "1,1,99999999999999999999,3,4,0.5,1\n")),
              HasSubstr("must be an integer"));
  // The readers' promises, which the update relies on: speed >= 0, heading in [0, 2π).
  EXPECT_THAT(err(replay(h, "1,1,5,3,4,-0.5,1\n")), HasSubstr(":4: field 6 (speed) = -0.5"));
  EXPECT_THAT(err(replay(h, "1,1,5,3,4,0.5,6.2832\n")),
              HasSubstr(":4: field 7 (heading) = 6.2832"));
  EXPECT_THAT(err(replay(h, "1,1,5,3,4,0.5,-1\n")), HasSubstr("field 7 (heading) = -1"));
  // A capacity beyond int (it was cast to a negative int) and one whose samples the reader
  // reserved up front (std::bad_alloc).
  EXPECT_THAT(err(replay("# capacity 9000000000000 batches 1 seen 0 samples 8000000000000",
                         "0,1,2,3,4,0.5,1\n")),
              HasSubstr(p.string() + ":2: capacity 9000000000000 and batches 1 must be at most"));
  EXPECT_THAT(
      err(replay("# capacity 2000000000 batches 1 seen 0 samples 2000000000", "0,1,2,3,4,0.5,1\n")),
      HasSubstr("the header declares 2000000000 samples, the file holds 1"));
}

std::string tensorFile(const std::string& json_header, std::size_t payload_bytes) {
  std::string s = nemo::kTensorFileMagic;
  const std::uint64_t n = json_header.size();
  s.append(reinterpret_cast<const char*>(&n), 8);
  return s + json_header + std::string(payload_bytes, '\0');
}

TEST(TensorFile, CountsThatOverflowAreRefused) {
  const auto d = tmpDir();
  const fs::path p = d / "t.tensors";
  // count × 4 wrapped to 0 and passed the payload check; resize(2^62) then threw length_error.
  writeBytes(
      p, tensorFile(R"({"format":"lhmp-tensors","version":1,"tensors":[{"name":"a",)"
                    R"("shape":[4611686018427387904],"offset":0,"count":4611686018427387904}]})",
                    16));
  EXPECT_THAT(parseErrorOf([&] { nemo::readTensorFile(p.string()); }),
              HasSubstr(p.string() + ": tensor 'a' lies outside the payload"));
  // A shape whose product wraps to 0 matched a count of 0.
  writeBytes(p, tensorFile(R"({"format":"lhmp-tensors","version":1,"tensors":[{"name":"b",)"
                           R"("shape":[4294967296,4294967296],"offset":0,"count":0}]})",
                           16));
  EXPECT_THAT(parseErrorOf([&] { nemo::readTensorFile(p.string()); }),
              HasSubstr(p.string() + ": tensor 'b' has shape [4294967296, 4294967296], more"));
  // The same layout with honest sizes reads.
  writeBytes(p, tensorFile(R"({"format":"lhmp-tensors","version":1,"tensors":[{"name":"c",)"
                           R"("shape":[2,2],"offset":0,"count":4}]})",
                           16));
  const auto f = nemo::readTensorFile(p.string());
  ASSERT_EQ(f.tensors.size(), 1u);
  EXPECT_EQ(f.tensors[0].values.size(), 4u);
}

TEST(DataCacheRows, NeverMoreThanTheFileCanHold) {
  const auto d = tmpDir();
  // A header stating 2^39 rows in a 192-byte file: loadDataset reserved 26 TB for them before the
  // cache was checked (std::bad_alloc).
  std::string h(192, '\0');
  std::memcpy(&h[0], "lhmp-data 1\n", 12);
  const std::uint64_t probe = 0x0102030405060708ull, rows = 1ull << 39;
  std::memcpy(&h[16], &probe, 8);
  std::memcpy(&h[24], &rows, 8);
  const fs::path p = d / "big.lhmpd";
  writeBytes(p, h);
  EXPECT_EQ(io::dataCacheRows(p.string()), 0u);
  EXPECT_THAT(parseErrorOf([&] { io::loadDataset({p.string()}, io::DataOptions{}); }),
              HasSubstr(p.string() + ": "));
  // A real cache states its rows.
  std::vector<VelocitySample> s(5);
  for (int i = 0; i < 5; ++i) s[i] = {1.0 * i, 3, 0.5 * i, 1.0, 0.7, 0.1};
  const fs::path ok = d / "ok.lhmpd";
  io::writeDataCache(ok.string(), s, {0}, io::DataFormat::kAtc);
  EXPECT_EQ(io::dataCacheRows(ok.string()), 5u);
  EXPECT_EQ(io::loadDataset({ok.string()}, io::DataOptions{}).samples.size(), 5u);
}

}  // namespace
}  // namespace lhmp
