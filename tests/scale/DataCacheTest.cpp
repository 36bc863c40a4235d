// Issue 20: the fast readers give the values strtod gives and the messages of before (the value
// and message cases of tests/io/DataReadersTest.cpp run on the same code); the .lhmpd cache reads
// back exactly what the recording gives, is known by its content, and refuses a corrupt,
// truncated or other-version file with a message naming it (version 2: every header byte under the
// checksum; version 1 refused, issue 37); forEachSample is loadDataset's
// samples; the trainer's streaming input is the vector input; data-parallel workers average the
// micro-batch gradients (the same step as one batch of workers × batch_size, up to float sums).

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <zlib.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "lhmp/io/DataCache.hpp"
#include "lhmp/io/DataReaders.hpp"
#include "lhmp/mod/Angles.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/nemo/Trainer.hpp"
#include "scale/TinyNemo.hpp"

namespace lhmp::io {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

std::string data(const std::string& f) { return std::string(LHMP_TEST_DATA_DIR) + "/" + f; }

std::string tmp(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("lhmp_scale_test_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return (d / name).string();
}

std::string bytesOf(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A second recording for the tests that read two: atc_small.csv two hours later, gzip-compressed
// (atc_small.csv.gz holds the same rows, and a person twice at one time is refused).
std::string laterGzip() {
  const std::string path = tmp("atc_small_later.csv.gz");
  std::ifstream in(data("atc_small.csv"));
  gzFile gz = gzopen(path.c_str(), "wb");
  std::string line;
  while (std::getline(in, line)) {
    const std::size_t comma = line.find(',');
    gzprintf(gz, "%.3f%s\n", std::stod(line.substr(0, comma)) + 7200.0, line.substr(comma).c_str());
  }
  gzclose(gz);
  return path;
}

void writeBytes(const std::string& path, const std::string& b) {
  std::ofstream(path, std::ios::binary) << b;
}

std::string errorOf(const std::string& path) {
  try {
    loadDataset({path}, DataOptions{});
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

void expectSameDataset(const Dataset& a, const Dataset& b) {
  ASSERT_EQ(a.samples.size(), b.samples.size());
  for (std::size_t i = 0; i < a.samples.size(); ++i) {
    EXPECT_EQ(a.samples[i].t_s, b.samples[i].t_s);
    EXPECT_EQ(a.samples[i].person_id, b.samples[i].person_id);
    EXPECT_EQ(a.samples[i].x_m, b.samples[i].x_m);
    EXPECT_EQ(a.samples[i].y_m, b.samples[i].y_m);
    EXPECT_EQ(a.samples[i].speed_mps, b.samples[i].speed_mps);
    EXPECT_EQ(a.samples[i].heading_rad, b.samples[i].heading_rad);
  }
  ASSERT_EQ(a.trajectories.size(), b.trajectories.size());
  for (std::size_t i = 0; i < a.trajectories.size(); ++i) {
    EXPECT_EQ(a.trajectories[i].person_id, b.trajectories[i].person_id);
    EXPECT_EQ(a.trajectories[i].points.size(), b.trajectories[i].points.size());
    EXPECT_EQ(a.trajectories[i].velocities_from_positions,
              b.trajectories[i].velocities_from_positions);
    EXPECT_EQ(a.trajectories[i].source, b.trajectories[i].source);
  }
  EXPECT_EQ(a.excluded_by_bounds, b.excluded_by_bounds);
  EXPECT_EQ(a.excluded_by_persons, b.excluded_by_persons);
}

TEST(FastReader, ValuesAreTheOnesStrtodGives) {
  // Every field of the file parsed independently with strtod (correctly rounded in glibc).
  std::ifstream in(data("atc_small.csv"));
  std::string line;
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> r;
    std::stringstream ss(line);
    std::string f;
    while (std::getline(ss, f, ',')) r.push_back(std::strtod(f.c_str(), nullptr));
    rows.push_back(r);
  }
  const Dataset d = loadDataset({data("atc_small.csv")}, DataOptions{});
  ASSERT_EQ(d.samples.size(), rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(d.samples[i].t_s, rows[i][0]);
    EXPECT_EQ(d.samples[i].person_id, static_cast<std::int64_t>(rows[i][1]));
    EXPECT_EQ(d.samples[i].x_m, rows[i][2]);
    EXPECT_EQ(d.samples[i].y_m, rows[i][3]);
    EXPECT_EQ(d.samples[i].speed_mps, rows[i][4]);
    EXPECT_EQ(d.samples[i].heading_rad, wrapTo2Pi(rows[i][5]));
  }
}

TEST(FastReader, SlowPathCasesKeepTheirValues) {
  // A leading '+', a zero speed, spaces around fields and CRLF endings go through the original
  // per-line code: same values as the plain spelling.
  const std::string a = tmp("plain.csv"), b = tmp("odd.csv");
  writeBytes(a, "10.5,7,1.25,-2,0,3.5\n11.5,7,1.5,-2,1,3\n");
  writeBytes(b, "+10.5, 7 ,1.25,-2.0,0.0,3.5\r\n11.5,+7,1.5,-2,1e0, 3\r\n");
  const Dataset da = loadDataset({a}, DataOptions{}), db = loadDataset({b}, DataOptions{});
  expectSameDataset(da, db);
  EXPECT_EQ(da.samples[0].speed_mps, 0.0);
}

TEST(DataCache, ReadsBackExactlyWhatTheRecordingGives) {
  DataOptions o;
  const std::string c = tmp("atc.lhmpd");
  packRecordings({data("atc_small.csv"), laterGzip()}, o, c);
  o.bounds = Bounds{-40, 0, -10, 10};
  o.persons = PersonSelection::kTrain;
  expectSameDataset(loadDataset({data("atc_small.csv"), laterGzip()}, o), loadDataset({c}, o));
  const DataCache cache(c);
  EXPECT_EQ(cache.size(), 80u);
  EXPECT_EQ(cache.segments(), (std::vector<std::uint64_t>{0, 40}));
  // Known by its content: any name, any --data-format.
  const std::string renamed = tmp("atc_cache.csv");
  fs::copy_file(c, renamed, fs::copy_options::overwrite_existing);
  o.format = DataFormat::kSgan;
  expectSameDataset(loadDataset({c}, o), loadDataset({renamed}, o));
}

TEST(DataCache, SganScenesKeepTheirPerFileTrajectories) {
  DataOptions o;
  o.format = DataFormat::kSgan;
  const std::string c = tmp("sgan.lhmpd");
  packRecordings({data("sgan_small.txt"), data("sgan_small.txt")}, o, c);
  const Dataset a = loadDataset({data("sgan_small.txt"), data("sgan_small.txt")}, o);
  const Dataset b = loadDataset({c}, DataOptions{});
  expectSameDataset(a, b);
  EXPECT_EQ(b.trajectories.size(),
            2 * loadDataset({data("sgan_small.txt")}, o).trajectories.size());
}

TEST(DataCache, KeepsWhetherTheVelocitiesCameFromPositions) {
  DataOptions o;
  o.format = DataFormat::kCsv;
  const std::string derived = tmp("positions.lhmpd"), recorded = tmp("velocities.lhmpd");
  packRecordings({data("generic_positions.csv")}, o, derived);
  packRecordings({data("generic_velocities.csv")}, o, recorded);
  EXPECT_TRUE(DataCache(derived).velocitiesFromPositions());
  EXPECT_FALSE(DataCache(recorded).velocitiesFromPositions());
  const Dataset d = loadDataset({derived}, DataOptions{});
  ASSERT_FALSE(d.trajectories.empty());
  for (const auto& t : d.trajectories) EXPECT_TRUE(t.velocities_from_positions);
  for (const auto& t : loadDataset({recorded}, DataOptions{}).trajectories)
    EXPECT_FALSE(t.velocities_from_positions);
}

TEST(DataCache, CorruptTruncatedAndOtherVersionsAreRefusedByName) {
  const std::string c = tmp("good.lhmpd");
  packRecordings({data("atc_small.csv")}, DataOptions{}, c);
  const std::string good = bytesOf(c);
  std::string bad = good;
  bad[bad.size() - 100] ^= 0x10;  // one bit of a heading
  writeBytes(tmp("bad.lhmpd"), bad);
  EXPECT_THAT(errorOf(tmp("bad.lhmpd")),
              HasSubstr("bad.lhmpd: data cache checksum mismatch (stored XXH64"));
  writeBytes(tmp("short.lhmpd"), good.substr(0, good.size() - 8));
  EXPECT_THAT(errorOf(tmp("short.lhmpd")), HasSubstr("short.lhmpd: data cache truncated"));
  writeBytes(tmp("header.lhmpd"), good.substr(0, 60));
  EXPECT_THAT(errorOf(tmp("header.lhmpd")),
              HasSubstr("header.lhmpd: data cache truncated: 60 bytes"));
  std::string v3 = good;
  v3[10] = '3';
  writeBytes(tmp("v3.lhmpd"), v3);
  EXPECT_THAT(errorOf(tmp("v3.lhmpd")),
              HasSubstr("v3.lhmpd: data cache version '3'; this build reads version 2"));
}

// Issue 37 item 5: version 2's checksum covers the whole header. Flipping any header byte outside
// the fields the reader checks on their own (the flags at byte 72, the source format at byte 40,
// the padding) was accepted silently by version 1.
TEST(DataCache, EveryHeaderByteIsCoveredByTheChecksum) {
  const std::string c = tmp("header_good.lhmpd");
  packRecordings({data("atc_small.csv")}, DataOptions{}, c);
  const std::string good = bytesOf(c);
  ASSERT_EQ(good.substr(0, 12), "lhmp-data 2\n");
  EXPECT_EQ(errorOf(c), "no error");
  struct Flip {
    std::size_t byte;
    unsigned char mask;
    const char* what;
  };
  for (const Flip f :
       {Flip{72, 0x01, "flags bit 0"}, Flip{40, 0x01, "format atc -> sgan"},
        Flip{41, 0x01, "format, high byte"}, Flip{12, 0x01, "after the magic"},
        Flip{76, 0x80, "padding after the flags"}, Flip{127, 0x01, "last header byte"}}) {
    std::string bad = good;
    bad[f.byte] = static_cast<char>(bad[f.byte] ^ f.mask);
    const std::string name = "header_" + std::to_string(f.byte) + ".lhmpd";
    writeBytes(tmp(name), bad);
    const std::string e = errorOf(tmp(name));
    EXPECT_THAT(e, HasSubstr(name + ": data cache")) << f.what;
    EXPECT_THAT(e, ::testing::AnyOf(HasSubstr("checksum mismatch"), HasSubstr("header is damaged")))
        << f.what;
  }
  // The flags byte is the case version 1 missed entirely: a silent switch of the velocities'
  // provenance. It must be the checksum that refuses it.
  std::string flags = good;
  flags[72] = static_cast<char>(flags[72] ^ 0x01);
  writeBytes(tmp("flags.lhmpd"), flags);
  EXPECT_THAT(errorOf(tmp("flags.lhmpd")),
              HasSubstr("flags.lhmpd: data cache checksum mismatch (stored XXH64"));
}

// The checksum is verified while the rows stream (DataCache::forEachBlock over the mapping, and
// DataCache::streamSamples, the readers' pread path, through loadDataset) as well as on open: a
// cache of several blocks, with segment starts that are not multiples of the block or of 4 and an
// empty segment, reads back exactly, and one flipped bit in any column, deep in a later block, is
// refused by name on both paths.
TEST(DataCache, VerifiedWhileStreamingAcrossBlocksAndSegments) {
  std::vector<VelocitySample> s;
  for (int i = 0; i < 150003; ++i)
    s.push_back({0.5 * i, 10 + i / 7, 0.001 * i, -0.002 * i, 1.0 + 1e-6 * i, 0.25 + 1e-7 * i});
  const std::vector<std::uint64_t> seg = {0, 70001, 70001, 131073};
  const std::string c = tmp("blocks.lhmpd");
  writeDataCache(c, s, seg, DataFormat::kAtc);
  EXPECT_NO_THROW(DataCache{c});  // verified on open
  std::vector<VelocitySample> got;
  std::vector<std::size_t> sources;
  const DataCache streamed(c, DataCache::Verify::kWhileReading);
  streamed.forEachBlock(1 << 16, [&](std::size_t k, std::size_t b, std::size_t e) {
    if (sources.empty() || sources.back() != k) sources.push_back(k);
    for (std::size_t i = b; i < e; ++i) got.push_back(streamed.sample(i));
  });
  ASSERT_EQ(got.size(), s.size());
  EXPECT_EQ(got[131073].x_m, s[131073].x_m);
  EXPECT_EQ(sources, (std::vector<std::size_t>{0, 1, 2, 3}));  // the empty segment too
  const Dataset d = loadDataset({c}, DataOptions{});
  ASSERT_EQ(d.samples.size(), s.size());
  for (std::size_t i = 0; i < s.size(); i += 997) {
    EXPECT_EQ(d.samples[i].t_s, s[i].t_s);
    EXPECT_EQ(d.samples[i].heading_rad, s[i].heading_rad);
  }
  const std::string good = bytesOf(c);
  const std::size_t payload = 128 + seg.size() * 8;
  for (int col = 0; col < 6; ++col) {
    for (const std::size_t row : {std::size_t{100001}, s.size() - 1}) {
      std::string bad = good;
      bad[payload + (col * s.size() + row) * 8 + 3] ^= 0x04;
      const std::string name = "blocks_bad_" + std::to_string(col) + "_" + std::to_string(row);
      writeBytes(tmp(name), bad);
      EXPECT_THAT(errorOf(tmp(name)), HasSubstr(name + ": data cache checksum mismatch"))
          << "column " << col << " row " << row;
      try {
        DataCache cache(tmp(name));
        ADD_FAILURE() << "opened " << name;
      } catch (const ParseError& e) {
        EXPECT_THAT(e.what(), HasSubstr(name + ": data cache checksum mismatch"));
      }
    }
  }
}

// DataCache::streamSamples (what loadDataset and forEachSample read a cache with: pread into a
// buffer, hashed as read) gives exactly the rows of the mapping, in order, split at the segment
// starts, in runs of at most the block (and 1 024), an empty segment included, for block sizes that
// are and are not multiples of 4 or of the segment starts; a flipped bit in any column, in the
// first block, a middle one or the partial last one, is refused at the end by name.
TEST(DataCache, StreamedSamplesAreTheRowsAndAreVerified) {
  std::vector<VelocitySample> s;
  for (int i = 0; i < 5003; ++i)
    s.push_back({0.25 * i, 3 + i / 5, -0.003 * i, 0.004 * i, 0.5 + 1e-5 * i, 1.5 - 1e-6 * i});
  const std::vector<std::uint64_t> seg = {0, 1, 1, 2050, 2051, 4999, 5003};  // the last empty
  const std::string c = tmp("stream.lhmpd");
  writeDataCache(c, s, seg, DataFormat::kAtc);
  for (const std::size_t block : {std::size_t{1}, std::size_t{6}, std::size_t{64},
                                  std::size_t{1000}, std::size_t{4096}, std::size_t{1} << 14}) {
    const DataCache cache(c, DataCache::Verify::kWhileReading);
    std::vector<VelocitySample> got;
    std::vector<std::size_t> calls_per_segment(seg.size(), 0);
    std::size_t largest = 0;
    cache.streamSamples(block, [&](std::size_t k, const VelocitySample* r, std::size_t n) {
      ASSERT_LT(k, seg.size());
      ++calls_per_segment[k];
      largest = std::max(largest, n);
      // Rows of segment k only, in order.
      EXPECT_GE(got.size(), seg[k]);
      if (k + 1 < seg.size()) {
        EXPECT_LE(got.size() + n, seg[k + 1]);
      }
      got.insert(got.end(), r, r + n);
    });
    ASSERT_EQ(got.size(), s.size()) << "block " << block;
    for (std::size_t i = 0; i < s.size(); ++i) {
      ASSERT_EQ(got[i].t_s, s[i].t_s) << i;
      ASSERT_EQ(got[i].person_id, s[i].person_id) << i;
      ASSERT_EQ(got[i].x_m, s[i].x_m) << i;
      ASSERT_EQ(got[i].y_m, s[i].y_m) << i;
      ASSERT_EQ(got[i].speed_mps, s[i].speed_mps) << i;
      ASSERT_EQ(got[i].heading_rad, s[i].heading_rad) << i;
    }
    for (std::size_t k = 0; k < seg.size(); ++k)
      EXPECT_GE(calls_per_segment[k], 1u) << "segment " << k << ", block " << block;
    EXPECT_LE(largest, std::min<std::size_t>((block + 3) / 4 * 4, 1024)) << block;
  }
  const std::string good = bytesOf(c);
  const std::size_t payload = 128 + seg.size() * 8;
  for (int col = 0; col < 6; ++col) {
    for (const std::size_t row : {std::size_t{0}, std::size_t{2500}, s.size() - 1}) {
      std::string bad = good;
      bad[payload + (col * s.size() + row) * 8] ^= 0x01;
      const std::string name = "stream_bad_" + std::to_string(col) + "_" + std::to_string(row);
      writeBytes(tmp(name), bad);
      const DataCache cache(tmp(name), DataCache::Verify::kWhileReading);
      std::size_t rows = 0;
      try {
        cache.streamSamples(1000,
                            [&](std::size_t, const VelocitySample*, std::size_t n) { rows += n; });
        ADD_FAILURE() << "column " << col << " row " << row << ": no error";
      } catch (const ParseError& e) {
        EXPECT_THAT(e.what(), HasSubstr(name + ": data cache checksum mismatch"));
        EXPECT_EQ(rows, s.size());  // thrown at the end, after the last row
      }
    }
  }
  // No rows at all: the empty segment is passed, and the checksum still checked.
  const std::string empty = tmp("stream_empty.lhmpd");
  writeDataCache(empty, {}, {0}, DataFormat::kAtc);
  std::size_t calls = 0;
  DataCache(empty, DataCache::Verify::kWhileReading)
      .streamSamples(64, [&](std::size_t k, const VelocitySample*, std::size_t n) {
        EXPECT_EQ(k, 0u);
        EXPECT_EQ(n, 0u);
        ++calls;
      });
  EXPECT_EQ(calls, 1u);
}

// The streamed read reads the file as it is while it streams: a cache cut short after it was
// opened (its header checked) is an error naming the file, not a crash (a mapping would fault with
// SIGBUS there), and a byte changed after the open is a checksum mismatch.
TEST(DataCache, ChangedAfterOpenIsAnErrorNamingTheFile) {
  std::vector<VelocitySample> s;
  for (int i = 0; i < 40000; ++i) s.push_back({1.0 * i, i / 3, 0.01 * i, 0.02 * i, 1.0, 0.5});
  const std::string c = tmp("shrinks.lhmpd");
  writeDataCache(c, s, {0}, DataFormat::kAtc);
  const std::string good = bytesOf(c);
  {
    const DataCache cache(c, DataCache::Verify::kWhileReading);
    fs::resize_file(c, good.size() / 2);
    try {
      cache.streamSamples(4096, [](std::size_t, const VelocitySample*, std::size_t) {});
      ADD_FAILURE() << "no error";
    } catch (const ParseError& e) {
      EXPECT_THAT(e.what(), HasSubstr("shrinks.lhmpd: data cache truncated while it was read"));
    }
  }
  writeBytes(c, good);
  {
    const DataCache cache(c, DataCache::Verify::kWhileReading);
    std::string changed = good;
    changed[good.size() - 5] ^= 0x20;  // the last heading, written in place (same inode)
    std::fstream f(c, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(good.size() - 5));
    f.put(changed[good.size() - 5]);
    f.close();
    EXPECT_THROW(
        {
          try {
            cache.streamSamples(4096, [](std::size_t, const VelocitySample*, std::size_t) {});
          } catch (const ParseError& e) {
            EXPECT_THAT(e.what(), HasSubstr("shrinks.lhmpd: data cache checksum mismatch"));
            throw;
          }
        },
        ParseError);
  }
}

// Version 1 (checksum over the payload only) is refused, as docs/formats.md says, with the command
// that packs the recordings again.
TEST(DataCache, VersionOneIsRefusedWithHowToPackAgain) {
  const std::string c = tmp("v1_src.lhmpd");
  packRecordings({data("atc_small.csv")}, DataOptions{}, c);
  std::string v1 = bytesOf(c);
  v1[10] = '1';
  writeBytes(tmp("v1.lhmpd"), v1);
  const std::string e = errorOf(tmp("v1.lhmpd"));
  EXPECT_THAT(e, HasSubstr("v1.lhmpd: data cache version 1, whose header the checksum does not "
                           "cover; this build reads version 2 only"));
  EXPECT_THAT(e, HasSubstr("lhmp pack RECORDINGS --out "));
  EXPECT_THAT(e, HasSubstr("v1.lhmpd)"));
}

TEST(ForEachSample, IsLoadDatasetsSamplesInChunks) {
  DataOptions o;
  o.bounds = Bounds{-40, 0, -10, 10};
  const Dataset d = loadDataset({data("atc_small.csv"), laterGzip()}, o);
  std::vector<VelocitySample> got;
  std::size_t calls = 0;
  const SampleCounts n = forEachSample(
      {data("atc_small.csv"), laterGzip()}, o,
      [&](const VelocitySample* s, std::size_t k) {
        ++calls;
        EXPECT_LE(k, 7u);
        got.insert(got.end(), s, s + k);
      },
      7);
  EXPECT_EQ(n.samples, d.samples.size());
  EXPECT_EQ(n.excluded_by_bounds, d.excluded_by_bounds);
  EXPECT_EQ(calls, (d.samples.size() + 6) / 7);
  Dataset g;
  g.samples = got;
  g.trajectories = d.trajectories;
  g.excluded_by_bounds = d.excluded_by_bounds;
  expectSameDataset(d, g);
}

}  // namespace
}  // namespace lhmp::io

namespace lhmp::nemo {
namespace {

NemoConfig tiny() { return testing::tinyNemoConfig(); }

std::vector<VelocitySample> world(int n) {
  std::mt19937_64 rng(9);
  auto u = [&] { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };
  std::vector<VelocitySample> s;
  for (int i = 0; i < n; ++i)
    s.push_back({43200 * u(), 10 + i / 4, 10 * u(), -5 + 10 * u(), 1 + 0.3 * u(),
                 wrapTo2Pi(u() < 0.5 ? 0.1 : 3.0)});
  return s;
}

TEST(TrainStreaming, ChunkedSourceIsTheVectorInput) {
  const auto s = world(500);
  const NemoConfig c = tiny();
  const TrainResult a = train(c, s);
  const SampleSource src = [&](const io::SampleChunkFn& fn) {
    for (std::size_t i = 0; i < s.size(); i += 37)
      fn(s.data() + i, std::min<std::size_t>(37, s.size() - i));
  };
  const TrainResult b = trainStreaming(c, src);
  EXPECT_EQ(a.model.params, b.model.params);
  EXPECT_EQ(a.train_samples, b.train_samples);
  EXPECT_LE(b.data_bytes_per_sample, 32.0);
  // A source that changes between its passes is refused.
  int calls = 0;
  const SampleSource fickle = [&](const io::SampleChunkFn& fn) {
    fn(s.data(), s.size() - (calls++ > 0 ? 1 : 0));
  };
  EXPECT_THROW(trainStreaming(c, fickle), InvalidArgument);
}

TEST(DataParallel, WorkersAverageTheirMicroBatchGradients) {
  const auto s = world(600);
  NemoConfig big = tiny();
  big.training.batch_size = 64;
  NemoConfig dp = tiny();
  dp.training.batch_size = 32;
  dp.training.data_parallel_workers = 2;
  const TrainResult a = train(big, s), b = train(dp, s);
  // The same steps (2 × 32 = 64 samples, the same shuffle), summed in another order.
  ASSERT_EQ(a.model.params.size(), b.model.params.size());
  EXPECT_NEAR(a.best_validation_nll, b.best_validation_nll, 1e-5);
  EXPECT_NE(a.model.params, train(tiny(), s).model.params);  // a different run from batch 32
  // Deterministic.
  EXPECT_EQ(b.model.params, train(dp, s).model.params);
}

}  // namespace
}  // namespace lhmp::nemo
