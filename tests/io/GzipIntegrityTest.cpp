// Compressed input must end properly (issue 37, item 1): a gzip stream that is truncated (without
// its trailer, or cut at a line boundary inside the compressed data), corrupt (a flipped body
// byte, a CRC or length mismatch) or followed by garbage is a ParseError naming the file, for every
// reader built on LineReader (recordings, maps, replay buffers). The streams are made here with
// zlib's deflate, so the expected decoded text is known independently of the reader.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <zlib.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "lhmp/io/DataReaders.hpp"
#include "lhmp/io/MapIO.hpp"
#include "lhmp/io/TextFile.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/nemo/Update.hpp"

namespace lhmp::io {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

fs::path tmpDir() {
  const fs::path d =
      fs::temp_directory_path() /
      ("lhmp_gzip_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void writeBytes(const fs::path& p, const std::string& bytes) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

std::string readBytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// One gzip member of text. flush_after: offsets into text after which a full flush is made; the
// compressed size at each of them is returned in flushed (the bytes up to there decode to exactly
// text.substr(0, offset) and hold no end-of-data block and no trailer).
std::string gzipOf(const std::string& text, const std::vector<std::size_t>& flush_after = {},
                   std::vector<std::size_t>* flushed = nullptr) {
  z_stream zs{};
  EXPECT_EQ(deflateInit2(&zs, 6, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY), Z_OK);
  std::string out;
  std::vector<unsigned char> buf(1 << 16);
  std::size_t done = 0;
  auto pump = [&](std::size_t upto, int flush) {
    zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(text.data() + done));
    zs.avail_in = static_cast<uInt>(upto - done);
    int ret;
    do {
      zs.next_out = buf.data();
      zs.avail_out = static_cast<uInt>(buf.size());
      ret = deflate(&zs, flush);
      out.append(reinterpret_cast<char*>(buf.data()), buf.size() - zs.avail_out);
    } while (zs.avail_out == 0 || (flush == Z_FINISH && ret != Z_STREAM_END));
    done = upto;
  };
  for (std::size_t f : flush_after) {
    pump(f, Z_FULL_FLUSH);
    if (flushed) flushed->push_back(out.size());
  }
  pump(text.size(), Z_FINISH);
  deflateEnd(&zs);
  return out;
}

// ATC-like rows (t, person_id, x, y, speed, heading) with varied digits, so the stream spans many
// deflate blocks and more than one read buffer; the byte offset after each row in ends.
std::string atcText(int rows, std::vector<std::size_t>* ends = nullptr) {
  std::string s;
  std::uint64_t r = 12345;
  auto next = [&r] {
    r = r * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(r >> 11) / 9007199254740992.0;
  };
  for (int i = 0; i < rows; ++i) {
    s += std::to_string(1351065600.0 + i * 0.1) + "," + std::to_string(9000000 + i % 97) + "," +
         std::to_string(-40.0 + 80.0 * next()) + "," + std::to_string(-20.0 + 30.0 * next()) + "," +
         std::to_string(0.1 + 1.5 * next()) + "," + std::to_string(6.28 * next()) + "\n";
    if (ends) ends->push_back(s.size());
  }
  return s;
}

// Every line the reader returns, then the message of the error it throws ("" if none).
struct ReadResult {
  std::string text;
  std::string error;
};
ReadResult readAll(const fs::path& p) {
  ReadResult r;
  try {
    LineReader reader(p.string());
    std::string line;
    while (reader.next(line)) r.text += line + "\n";
  } catch (const Error& e) {
    r.error = e.what();
  }
  return r;
}

class GzipIntegrity : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = tmpDir();
    text = atcText(60000, &ends);
    gz = gzipOf(text);
  }
  fs::path dir;
  std::string text, gz;
  std::vector<std::size_t> ends;
};

TEST_F(GzipIntegrity, AnIntactStreamReadsAsTheTextItHolds) {
  ASSERT_GT(text.size(), 3u << 20);  // more than the reader's buffers
  writeBytes(dir / "ok.csv.gz", gz);
  const auto r = readAll(dir / "ok.csv.gz");
  EXPECT_EQ(r.error, "");
  EXPECT_TRUE(r.text == text);
  writeBytes(dir / "ok.csv", text);
  EXPECT_TRUE(readAll(dir / "ok.csv").text == text);
}

TEST_F(GzipIntegrity, AStreamWithoutItsTrailerIsTruncated) {
  const fs::path p = dir / "no_trailer.csv.gz";
  writeBytes(p, gz.substr(0, gz.size() - 8));
  const auto r = readAll(p);
  EXPECT_THAT(r.error, HasSubstr(p.string() + ": truncated gzip stream"));
  EXPECT_THAT(r.error, HasSubstr("8-byte trailer"));
  // Every byte of the data was there: only the trailer (CRC-32, length) is missing.
  EXPECT_TRUE(r.text == text);
  // Any shorter trailer too.
  for (int cut : {1, 4, 7}) {
    writeBytes(p, gz.substr(0, gz.size() - cut));
    EXPECT_THAT(readAll(p).error, HasSubstr("truncated gzip stream")) << "cut " << cut;
  }
}

TEST_F(GzipIntegrity, AStreamCutAtALineBoundaryInsideTheDataIsTruncated) {
  // A full flush after row 30000: the compressed bytes up to there decode to exactly the first
  // 30000 rows, every one complete, so no field is cut and the rows parse.
  const std::size_t row = 30000;
  std::vector<std::size_t> at;
  const std::string flushed_gz = gzipOf(text, {ends[row - 1]}, &at);
  ASSERT_EQ(at.size(), 1u);
  ASSERT_LT(at[0], flushed_gz.size() / 2 + flushed_gz.size() / 4);
  const fs::path p = dir / "cut.csv.gz";
  writeBytes(p, flushed_gz.substr(0, at[0]));
  const auto r = readAll(p);
  EXPECT_THAT(r.error, HasSubstr(p.string() + ": truncated gzip stream"));
  EXPECT_THAT(r.error, HasSubstr("gzip member 1"));
  EXPECT_THAT(r.error, HasSubstr("decoded up to line " + std::to_string(row)));
  EXPECT_TRUE(r.text == text.substr(0, ends[row - 1]));
  // The recording reader refuses it too (before: 30000 rows read as the whole file).
  DataOptions o;
  try {
    loadDataset({p.string()}, o);
    ADD_FAILURE() << "the cut recording was read";
  } catch (const ParseError& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr(p.string() + ": truncated gzip stream"));
  }
  // Cut in the header, and a header alone.
  for (std::size_t n : {std::size_t{2}, std::size_t{5}, std::size_t{10}}) {
    writeBytes(p, gz.substr(0, n));
    EXPECT_THAT(readAll(p).error, HasSubstr("truncated gzip stream")) << n << " bytes";
  }
}

TEST_F(GzipIntegrity, AFlippedByteInTheCompressedBodyIsAnError) {
  // Bytes inside the deflate data (past the 10-byte header, before the 8-byte trailer).
  for (std::size_t at : {gz.size() / 3, gz.size() / 2, gz.size() - 100}) {
    std::string bad = gz;
    bad[at] = static_cast<char>(bad[at] ^ 0x5a);
    const fs::path p = dir / "flipped.csv.gz";
    writeBytes(p, bad);
    const auto r = readAll(p);
    // An error naming the file (before this check too: zlib's own message through gzread).
    EXPECT_THAT(r.error, HasSubstr(p.string() + ": ")) << "byte " << at;
    EXPECT_FALSE(r.text == text);
  }
}

TEST_F(GzipIntegrity, ACrcOrLengthMismatchIsAnError) {
  const fs::path p = dir / "crc.csv.gz";
  std::string bad = gz;
  bad[gz.size() - 8] = static_cast<char>(bad[gz.size() - 8] ^ 1);  // CRC-32, first byte
  writeBytes(p, bad);
  auto r = readAll(p);
  EXPECT_THAT(r.error, HasSubstr(p.string() + ": "));
  EXPECT_THAT(r.error, HasSubstr("incorrect data check"));
  bad = gz;
  bad[gz.size() - 4] = static_cast<char>(bad[gz.size() - 4] ^ 1);  // ISIZE, first byte
  writeBytes(p, bad);
  r = readAll(p);
  EXPECT_THAT(r.error, HasSubstr(p.string() + ": "));
  EXPECT_THAT(r.error, HasSubstr("incorrect length check"));
}

TEST_F(GzipIntegrity, ConcatenatedMembersAndZeroPaddingReadAsOneText) {
  const std::string a = text.substr(0, ends[9999]), b = text.substr(ends[9999]);
  const fs::path p = dir / "multi.csv.gz";
  writeBytes(p, gzipOf(a) + gzipOf(b) + gzipOf(""));
  auto r = readAll(p);
  EXPECT_EQ(r.error, "");
  EXPECT_TRUE(r.text == text);
  // Zero bytes after the last member (tape or block padding) are ignored, as gzip does.
  writeBytes(p, gzipOf(a) + gzipOf(b) + std::string(3000, '\0'));
  r = readAll(p);
  EXPECT_EQ(r.error, "");
  EXPECT_TRUE(r.text == text);
}

TEST_F(GzipIntegrity, ASecondMemberCutShortIsTruncated) {
  const std::string a = text.substr(0, ends[9999]), b = text.substr(ends[9999]);
  const fs::path p = dir / "multi_cut.csv.gz";
  const std::string second = gzipOf(b);
  writeBytes(p, gzipOf(a) + second.substr(0, second.size() / 2));
  const auto r = readAll(p);
  EXPECT_THAT(r.error, HasSubstr(p.string() + ": truncated gzip stream"));
  EXPECT_THAT(r.error, HasSubstr("gzip member 2"));
}

TEST_F(GzipIntegrity, BytesAfterTheLastMemberThatAreNotAMemberAreAnError) {
  const fs::path p = dir / "garbage.csv.gz";
  for (const std::string& tail : {std::string("x"), std::string("\x1f"), std::string("\x1fz"),
                                  std::string("\0\0\0junk", 7)}) {
    writeBytes(p, gz + tail);
    const auto r = readAll(p);
    EXPECT_THAT(r.error, HasSubstr(p.string() + ": corrupt gzip stream")) << tail;
  }
}

TEST_F(GzipIntegrity, AnEmptyMemberIsAnEmptyFile) {
  writeBytes(dir / "empty.gz", gzipOf(""));
  const auto r = readAll(dir / "empty.gz");
  EXPECT_EQ(r.error, "");
  EXPECT_EQ(r.text, "");
}

// The other readers built on LineReader: published map files and replay buffers.
TEST_F(GzipIntegrity, MapsAndReplayBuffersRefuseATruncatedStream) {
  const std::string map_text = readBytes(fs::path(LHMP_TEST_DATA_DIR) / "cliff_matlab_small.csv");
  const std::string map_gz = gzipOf(map_text);
  writeBytes(dir / "map.csv.gz", map_gz);
  const auto ok = readCliffMatlabCsv((dir / "map.csv.gz").string());
  EXPECT_EQ(ok.size(),
            readCliffMatlabCsv(std::string(LHMP_TEST_DATA_DIR) + "/cliff_matlab_small.csv").size());
  writeBytes(dir / "map.csv.gz", map_gz.substr(0, map_gz.size() - 8));
  try {
    readCliffMatlabCsv((dir / "map.csv.gz").string());
    ADD_FAILURE() << "the truncated map was read";
  } catch (const ParseError& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr("map.csv.gz: truncated gzip stream"));
  }

  nemo::ReplayBuffer buf;
  buf.capacity = 5000;
  buf.batches = 1;
  for (int i = 0; i < 4000; ++i) {
    buf.samples.push_back(
        {1351065600.0 + i, 7 + i % 13, 0.01 * i, -0.02 * i, 1.0 + 1e-4 * i, 1e-3 * i});
    buf.batch.push_back(0);
  }
  buf.seen = buf.samples.size();
  const fs::path plain = dir / "model.replay";
  nemo::saveReplay(plain.string(), buf);
  const std::string replay_gz = gzipOf(readBytes(plain));
  const fs::path p = dir / "gz.replay";
  writeBytes(p, replay_gz);
  EXPECT_EQ(nemo::loadReplay(p.string()).size(), 4000u);
  // Without its trailer every sample line is still there, so the header's sample count matches:
  // only the stream check can notice.
  writeBytes(p, replay_gz.substr(0, replay_gz.size() - 8));
  try {
    nemo::loadReplay(p.string());
    ADD_FAILURE() << "the truncated replay buffer was read";
  } catch (const ParseError& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr(p.string() + ": truncated gzip stream"));
  }
}

}  // namespace
}  // namespace lhmp::io
