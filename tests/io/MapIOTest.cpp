// Published CLiFF-map formats: reading, the lossless round trip through our format, detection,
// manifests and malformed files.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "lhmp/io/Manifest.hpp"
#include "lhmp/io/MapIO.hpp"
#include "lhmp/io/TextFile.hpp"
#include "lhmp/mod/Error.hpp"

namespace lhmp::io {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

std::string data(const std::string& f) { return std::string(LHMP_TEST_DATA_DIR) + "/" + f; }

fs::path tmpDir() {
  const fs::path d =
      fs::temp_directory_path() /
      ("lhmp_mapio_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
       ::testing::UnitTest::GetInstance()->current_test_info()->name());
  fs::create_directories(d);
  return d;
}

// Exact equality of everything a file holds (NaN equals NaN).
void expectSame(const std::vector<MapLocation>& a, const std::vector<MapLocation>& b,
                bool ratios = true) {
  auto eq = [](double x, double y) { return (std::isnan(x) && std::isnan(y)) || x == y; };
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].x_m, b[i].x_m);
    EXPECT_EQ(a[i].y_m, b[i].y_m);
    if (ratios) {
      EXPECT_TRUE(eq(a[i].motion_ratio, b[i].motion_ratio)) << i;
      EXPECT_TRUE(eq(a[i].observation_ratio, b[i].observation_ratio)) << i;
    }
    ASSERT_EQ(a[i].components.size(), b[i].components.size()) << i;
    for (std::size_t j = 0; j < a[i].components.size(); ++j) {
      const auto &p = a[i].components[j], &q = b[i].components[j];
      EXPECT_EQ(p.weight, q.weight);
      EXPECT_EQ(p.mean_speed_mps, q.mean_speed_mps);
      EXPECT_EQ(p.mean_heading_rad, q.mean_heading_rad);
      EXPECT_EQ(p.covariance, q.covariance);
      EXPECT_TRUE(eq(p.extra[0], q.extra[0]));
      EXPECT_TRUE(eq(p.extra[1], q.extra[1]));
    }
  }
}

TEST(CliffMatlabCsv, ReadsThetaRhoOrderAndRatios) {
  const auto locs = readCliffMatlabCsv(data("cliff_matlab_small.csv"));
  // First row: -41.094,-2.754,2.8724,1.1546,0.11148,-0.050344,-0.050344,0.14176,1,1,0.0038478
  const auto& c = locs[0].components[0];
  EXPECT_EQ(c.mean_heading_rad, 2.8724);
  EXPECT_EQ(c.mean_speed_mps, 1.1546);
  EXPECT_EQ(c.covariance(1, 1), 0.11148);  // θθ
  EXPECT_EQ(c.covariance(0, 0), 0.14176);  // ρρ
  EXPECT_EQ(c.covariance(0, 1), -0.050344);
  EXPECT_EQ(locs[0].motion_ratio, 0.0038478);  // column 11
  EXPECT_EQ(locs[0].observation_ratio, 1.0);   // column 10
}

TEST(CliffPythonCsv, ReadsRhoThetaOrderAndCounts) {
  const auto locs = readCliffPythonCsv(data("cliff_python_small.csv"));
  ASSERT_FALSE(locs.empty());
  const auto& c = locs[0].components[0];
  EXPECT_GT(c.mean_speed_mps, 0.0);
  EXPECT_FALSE(std::isnan(c.extra[0]));
  // p is the count normalised by the largest count.
  for (const auto& l : locs) {
    EXPECT_GE(l.motion_ratio, 0.0);
    EXPECT_LE(l.motion_ratio, 1.0);
  }
}

TEST(CliffXml, ReadsLocationsWithAndWithoutDistributions) {
  const auto locs = readCliffXml(data("cliff_small.xml"));
  EXPECT_EQ(locs.size(), 25u);
  std::size_t with = 0, dists = 0;
  for (const auto& l : locs) {
    with += !l.components.empty();
    dists += l.components.size();
    EXPECT_TRUE(std::isnan(l.motion_ratio));  // empty <p/>
  }
  EXPECT_EQ(dists, 31u);
  EXPECT_GT(with, 0u);
  EXPECT_LT(with, locs.size());
}

TEST(MapFormats, RoundTripThroughOurFormatLosesNothing) {
  const auto dir = tmpDir();
  struct Case {
    std::string file, format;
  };
  for (const Case& c :
       {Case{"cliff_matlab_small.csv", "cliff-matlab-csv"},
        Case{"cliff_python_small.csv", "cliff-python-csv"}, Case{"cliff_small.xml", "cliff-xml"}}) {
    const auto original = readDiscreteLocations(data(c.file), c.format);
    const auto ours = (dir / "map.lhmp").string();
    writeLhmpDiscrete(ours, original);
    const auto back = readLhmpDiscrete(ours);
    expectSame(original, back);
    const auto published = (dir / ("again_" + c.file)).string();
    writeDiscreteLocations(published, c.format, back);
    const auto again = readDiscreteLocations(published, c.format);
    expectSame(original, again);
  }
  fs::remove_all(dir);
}

// Every convert between the four formats keeps what the target can hold, location by location:
// the mixture rows (weights, means, covariances as read) always; p and q in lhmp-discrete,
// cliff-xml and cliff-matlab-csv exactly; p in cliff-python-csv relative to the largest p (the
// reader's count over the largest count), q there unknown; locations without rows only in
// lhmp-discrete and cliff-xml (the CSV layouts have no row for them).
TEST(MapFormats, ConvertRoundTripsKeepPQAndTheMixtureLocationByLocation) {
  const auto dir = tmpDir();
  auto eq = [](double x, double y) { return (std::isnan(x) && std::isnan(y)) || x == y; };
  const std::pair<const char*, const char*> sources[] = {
      {"cliff_matlab_small.csv", "cliff-matlab-csv"},
      {"cliff_python_small.csv", "cliff-python-csv"},
      {"cliff_small.xml", "cliff-xml"}};
  for (const auto& [file, from] : sources) {
    const auto original = readDiscreteLocations(data(file), from);
    std::vector<const MapLocation*> with_rows;
    double max_p = 0.0;
    for (const auto& l : original) {
      if (!l.components.empty()) with_rows.push_back(&l);
      if (std::isfinite(l.motion_ratio)) max_p = std::max(max_p, l.motion_ratio);
    }
    for (const std::string to :
         {"lhmp-discrete", "cliff-matlab-csv", "cliff-python-csv", "cliff-xml"}) {
      SCOPED_TRACE(std::string(file) + " -> " + to);
      const auto path = (dir / ("out_" + to)).string();
      const auto report = writeDiscreteLocations(path, to, original);
      EXPECT_EQ(detectMapFormat(path), to);
      const auto back = readDiscreteLocations(path, to);
      const bool csv = to == "cliff-matlab-csv" || to == "cliff-python-csv";
      std::vector<const MapLocation*> expected;
      for (const auto& l : original)
        if (!csv || !l.components.empty()) expected.push_back(&l);
      EXPECT_EQ(report.written, expected.size());
      ASSERT_EQ(back.size(), expected.size());
      for (std::size_t i = 0; i < back.size(); ++i) {
        const MapLocation& a = *expected[i];
        const MapLocation& b = back[i];
        EXPECT_EQ(a.x_m, b.x_m) << i;
        EXPECT_EQ(a.y_m, b.y_m) << i;
        if (to == "cliff-python-csv") {
          // Exact for a python source (its counts are kept), else p / largest p.
          const double want = std::string(from) == "cliff-python-csv" ? a.motion_ratio
                              : max_p > 0.0                           ? a.motion_ratio / max_p
                                                                      : std::nan("");
          if (std::isnan(want))
            EXPECT_TRUE(std::isnan(b.motion_ratio)) << i;
          else
            EXPECT_NEAR(b.motion_ratio, want, 1e-15 * std::max(1.0, std::abs(want))) << i;
          EXPECT_TRUE(std::isnan(b.observation_ratio)) << i;
        } else {
          EXPECT_TRUE(eq(a.motion_ratio, b.motion_ratio)) << i << ": " << b.motion_ratio;
          EXPECT_TRUE(eq(a.observation_ratio, b.observation_ratio))
              << i << ": " << b.observation_ratio;
        }
        ASSERT_EQ(a.components.size(), b.components.size()) << i;
        for (std::size_t j = 0; j < a.components.size(); ++j) {
          const auto &p = a.components[j], &q = b.components[j];
          EXPECT_EQ(p.weight, q.weight);
          EXPECT_EQ(p.mean_speed_mps, q.mean_speed_mps);
          EXPECT_EQ(p.mean_heading_rad, q.mean_heading_rad);
          EXPECT_EQ(p.covariance, q.covariance);
        }
      }
    }
  }
  fs::remove_all(dir);
}

// Hand-checked columns of the published files (first rows of the shipped files).
TEST(MapFormats, ConvertWritesTheRatiosIntoTheColumnsTheReadersTakeThemFrom) {
  const auto dir = tmpDir();
  // Matlab row 1: ..., 1, 1, 0.0038478 (q = 1, p = 0.0038478). As python, column 10 (the count)
  // is p; q has no column.
  const auto matlab = readCliffMatlabCsv(data("cliff_matlab_small.csv"));
  const auto py = (dir / "py.csv").string();
  const auto r1 = writeCliffPythonCsv(py, matlab);
  EXPECT_THAT(readWholeFile(py).substr(0, readWholeFile(py).find('\n')),
              ::testing::EndsWith(",1,0.0038478"));
  ASSERT_EQ(r1.notes.size(), 2u);
  EXPECT_THAT(r1.notes[0], HasSubstr("holds p only relative to the map's largest"));
  EXPECT_THAT(r1.notes[1], HasSubstr("has no q column: the observation ratio q of 38 locations"));
  double max_p = 0.0;
  for (const auto& l : matlab) max_p = std::max(max_p, l.motion_ratio);
  EXPECT_DOUBLE_EQ(readCliffPythonCsv(py).front().motion_ratio, 0.0038478 / max_p);
  // Python row 1: ..., 1.0, 185 and the largest count 1197: p = 185 / 1197. As matlab, column 10
  // (q) is unknown (NaN) and column 11 is p; the count is not taken for q.
  const auto python = readCliffPythonCsv(data("cliff_python_small.csv"));
  EXPECT_DOUBLE_EQ(python.front().motion_ratio, 185.0 / 1197.0);
  const auto m = (dir / "m.csv").string();
  EXPECT_TRUE(writeCliffMatlabCsv(m, python).notes.empty());
  const std::string first = readWholeFile(m).substr(0, readWholeFile(m).find('\n'));
  EXPECT_THAT(first, ::testing::EndsWith(",1,NaN," + formatDouble(185.0 / 1197.0)));
  const auto back = readCliffMatlabCsv(m);
  EXPECT_TRUE(std::isnan(back.front().observation_ratio));
  EXPECT_EQ(back.front().motion_ratio, 185.0 / 1197.0);
  // Back to python: the same counts as the shipped file (p over the largest p = 1).
  const auto py2 = (dir / "py2.csv").string();
  writeCliffPythonCsv(py2, back);
  const auto again = readCliffPythonCsv(py2);
  ASSERT_EQ(again.size(), python.size());
  for (std::size_t i = 0; i < again.size(); ++i)
    EXPECT_DOUBLE_EQ(again[i].motion_ratio, python[i].motion_ratio) << i;
  // XML: 5 of its 25 locations have no distribution; the CSV formats cannot hold them, and say so.
  const auto xml = readCliffXml(data("cliff_small.xml"));
  const auto r3 = writeCliffMatlabCsv((dir / "x.csv").string(), xml);
  EXPECT_EQ(r3.written, 20u);
  ASSERT_EQ(r3.notes.size(), 1u);
  EXPECT_THAT(r3.notes[0], HasSubstr("5 of 25 locations not written"));
  EXPECT_EQ(writeCliffXml((dir / "x.xml").string(), xml).written, 25u);
  fs::remove_all(dir);
}

// Every writer refuses what its reader would refuse (a NaN position or speed was written, then
// the file could not be read back), naming the location.
TEST(MapFormats, WritersRefuseLocationsTheirReadersWouldRefuse) {
  const fs::path d = fs::temp_directory_path() / "lhmp_writers_nan";
  fs::create_directories(d);
  MapLocation good;
  good.x_m = 1.0;
  good.y_m = 2.0;
  RawComponent c;
  c.weight = 1.0;
  c.mean_speed_mps = 1.0;
  good.components.push_back(c);
  MapLocation nan_x = good;
  nan_x.x_m = NAN;
  MapLocation nan_speed = good;
  nan_speed.components[0].mean_speed_mps = NAN;
  for (const char* format :
       {"lhmp-discrete", "cliff-matlab-csv", "cliff-python-csv", "cliff-xml"}) {
    const std::string p = (d / (std::string("m.") + format)).string();
    try {
      writeDiscreteLocations(p, format, {good, nan_x});
      ADD_FAILURE() << format << " wrote a NaN position";
    } catch (const InvalidArgument& e) {
      EXPECT_THAT(e.what(), HasSubstr("cannot write location 1 (x nan, y 2): x = nan; must be "
                                      "finite"))
          << format;
    }
    try {
      writeDiscreteLocations(p, format, {nan_speed});
      ADD_FAILURE() << format << " wrote a NaN speed";
    } catch (const InvalidArgument& e) {
      EXPECT_THAT(e.what(), HasSubstr("component 0 mean speed = nan")) << format;
    }
    EXPECT_FALSE(fs::exists(p)) << format;
    writeDiscreteLocations(p, format, {good});  // NaN p and q (unknown) are fine
    EXPECT_EQ(readDiscreteLocations(p, format).size(), 1u) << format;
  }
  fs::remove_all(d);
}

// A NeMo model in a program that did not register the NeMo format: the message names the call.
TEST(MapFormats, AnUnregisteredNemoModelNamesTheRegistration) {
  try {
    loadMap(std::string(LHMP_SOURCE_DIR) + "/tests/data/nemo_v1_tiny.nemo");
    ADD_FAILURE() << "loaded without the NeMo format";
  } catch (const ParseError& e) {
    EXPECT_THAT(e.what(), HasSubstr("a NeMo model, but this program has not registered the NeMo "
                                    "format: call lhmp::nemo::registerMapFormats() first"));
  }
}

TEST(MapFormats, LoadMapDetectsTheFormat) {
  EXPECT_EQ(loadMap(data("cliff_matlab_small.csv"))->typeName(), "discrete");
  const auto xml = std::dynamic_pointer_cast<const DiscreteMap>(loadMap(data("cliff_small.xml")));
  ASSERT_TRUE(xml);
  EXPECT_EQ(xml->locations().size(), 25u);
  const auto py =
      std::dynamic_pointer_cast<const DiscreteMap>(loadMap(data("cliff_python_small.csv")));
  ASSERT_TRUE(py);
  EXPECT_EQ(
      py->locations().front().components.front().mean_speed_mps,
      readCliffPythonCsv(data("cliff_python_small.csv")).front().components.front().mean_speed_mps);
  EXPECT_THROW(loadMap(data("cliff_small.xml"), "no-such-format"), InvalidArgument);
  EXPECT_THROW(loadMap(data("missing.csv")), IoError);
}

TEST(MapFormats, MalformedFilesNameFileAndLine) {
  auto err = [](const std::string& f, const std::string& fmt) -> std::string {
    try {
      readDiscreteLocations(f.front() == '/' ? f : data(f), fmt);
    } catch (const Error& e) {
      return e.what();
    }
    return "no error";
  };
  EXPECT_THAT(err("cliff_matlab_wrong_columns.csv", "cliff-matlab-csv"),
              HasSubstr("cliff_matlab_wrong_columns.csv:1: expected 11"));
  EXPECT_THAT(err("cliff_matlab_small.csv", "cliff-python-csv"), HasSubstr(":1: expected 10"));
  EXPECT_THAT(err("cliff_bad_number.xml", "cliff-xml"),
              HasSubstr("cliff_bad_number.xml:2: field 1 (pose/y): 'oops'"));
  EXPECT_THAT(err("cliff_truncated.xml", "cliff-xml"), HasSubstr("malformed XML"));
  EXPECT_THAT(err("empty.csv", "cliff-matlab-csv"), HasSubstr("empty"));
  const auto dir = tmpDir();
  const auto ours = (dir / "m.lhmp").string();
  writeLhmpDiscrete(ours, readCliffMatlabCsv(data("cliff_matlab_small.csv")));
  // Truncate the file in the middle of a location's component lines.
  std::string text = readWholeFile(ours);
  text.resize(text.rfind("\nC,") + 1);
  { std::ofstream(ours) << text; }
  EXPECT_THAT(err(ours, "lhmp-discrete"), HasSubstr("truncated"));
  { std::ofstream(ours) << "# lhmp-discrete-map 7\n"; }
  EXPECT_THAT(err(ours, "lhmp-discrete"), HasSubstr("unsupported lhmp-discrete-map version"));
  // Version 2 ends with E,<locations>,<components>: a file cut at a location boundary (which
  // version 1 read as a smaller map), an edited count or a record after the end are refused.
  const auto locations = readCliffMatlabCsv(data("cliff_matlab_small.csv"));
  writeLhmpDiscrete(ours, locations);
  const std::string whole = readWholeFile(ours);
  ASSERT_EQ(whole.rfind("# lhmp-discrete-map 2\n", 0), 0u);
  ASSERT_EQ(readLhmpDiscrete(ours).size(), locations.size());
  const std::size_t last_l = whole.rfind("\nL,") + 1;
  { std::ofstream(ours) << whole.substr(0, last_l); }
  EXPECT_THAT(err(ours, "lhmp-discrete"),
              HasSubstr("file ends without its end line 'E,<locations>,<components>' after " +
                        std::to_string(locations.size() - 1) + " location(s) (truncated?)"));
  std::string edited = whole;
  const std::size_t e = edited.rfind("\nE,") + 1;
  edited.replace(e, std::string::npos, "E,3,3\n");
  { std::ofstream(ours) << edited; }
  EXPECT_THAT(err(ours, "lhmp-discrete"), HasSubstr("the end line counts 3 location(s)"));
  { std::ofstream(ours) << whole << "L,0,0,0.5,1,0\n"; }
  EXPECT_THAT(err(ours, "lhmp-discrete"), HasSubstr("a record after the end record of line"));
  // Version 1 (no end record) is still read, with what it holds.
  std::string v1 = whole.substr(0, whole.rfind("\nE,") + 1);
  v1.replace(0, std::string("# lhmp-discrete-map 2").size(), "# lhmp-discrete-map 1");
  { std::ofstream(ours) << v1; }
  EXPECT_EQ(readLhmpDiscrete(ours).size(), locations.size());
  { std::ofstream(ours) << v1 << "E,1,1\n"; }
  EXPECT_THAT(err(ours, "lhmp-discrete"), HasSubstr("expected 'L' or 'C', found 'E'"));
  fs::remove_all(dir);
}

TEST(Manifest, HourlySequenceWithRelativePaths) {
  const auto dir = tmpDir();
  fs::copy_file(data("cliff_python_small.csv"), dir / "a.csv");
  fs::copy_file(data("cliff_matlab_small.csv"), dir / "b.csv");
  Manifest m;
  m.time_base = TimeBase::kHourOfDay;
  m.utc_offset_h = 9;
  m.maps = {{9, 10, "a.csv", "cliff-python-csv"}, {10, 11, "b.csv", ""}};
  writeManifest((dir / "seq.yaml").string(), m);
  const auto seq =
      std::dynamic_pointer_cast<const MapSequence>(loadMap((dir / "seq.yaml").string()));
  ASSERT_TRUE(seq);
  ASSERT_EQ(seq->entries().size(), 2u);
  EXPECT_EQ(seq->utcOffsetHours(), 9);
  fs::remove_all(dir);
}

TEST(Manifest, ErrorsNameKeyValueAndRule) {
  const auto dir = tmpDir();
  auto err = [&](const std::string& text) -> std::string {
    { std::ofstream(dir / "m.yaml") << text; }
    try {
      loadMap((dir / "m.yaml").string());
    } catch (const Error& e) {
      return e.what();
    }
    return "no error";
  };
  EXPECT_THAT(err("type: sequence\nmaps: []\n"), HasSubstr("maps must be a non-empty list"));
  EXPECT_THAT(err("type: sequence\ncolour: red\nmaps: []\n"), HasSubstr("unknown key 'colour'"));
  EXPECT_THAT(err("type: sequence\nmaps:\n  - {start: 3, end: 2, file: x.csv}\n"),
              HasSubstr("start must be < end"));
  EXPECT_THAT(err("type: sequence\nmaps:\n  - {start: a, end: 2, file: x.csv}\n"),
              HasSubstr("maps[0].start = 'a'; must be a number"));
  EXPECT_THAT(err("type: sequence\nmaps:\n  - {start: 1, end: 2, file: nope.csv}\n"),
              HasSubstr("nope.csv"));
  EXPECT_THAT(err(std::string(200, '[') + std::string(200, ']')), HasSubstr("nested deeper"));
  EXPECT_THAT(err("type: [unclosed\n"), HasSubstr("malformed YAML"));
  fs::remove_all(dir);
}

TEST(FormatDetection, ContentBeatsAMisleadingExtension) {
  const auto dir = tmpDir();
  const auto locs = readCliffMatlabCsv(data("cliff_matlab_small.csv"));
  struct Case {
    std::string format, file;
  };
  for (const Case& c : {Case{"lhmp-discrete", "ours.yaml"}, Case{"lhmp-discrete", "ours.csv"},
                        Case{"lhmp-discrete", "ours.xml"}, Case{"cliff-python-csv", "py.xml"},
                        Case{"cliff-python-csv", "py.yaml"}, Case{"cliff-python-csv", "py"},
                        Case{"cliff-matlab-csv", "matlab.lhmp"}, Case{"cliff-xml", "x.csv"},
                        Case{"cliff-xml", "x.yml"}}) {
    SCOPED_TRACE(c.file);
    const auto path = (dir / c.file).string();
    writeDiscreteLocations(path, c.format, locs);
    EXPECT_EQ(detectMapFormat(path), c.format);
    const auto map = std::dynamic_pointer_cast<const DiscreteMap>(loadMap(path));
    ASSERT_TRUE(map);
    EXPECT_EQ(map->locations().size(), locs.size());
  }
  fs::remove_all(dir);
}

TEST(FormatDetection, WrittenManifestsCarryTheirMagicAndReadBackUnderAnyName) {
  const auto dir = tmpDir();
  fs::copy_file(data("cliff_python_small.csv"), dir / "a.csv");
  Manifest m;
  m.time_base = TimeBase::kAbsolute;
  m.maps = {{0, 10, "a.csv", ""}};
  for (const char* name : {"seq.lhmp", "seq.csv", "seq.xml", "seq.map", "seq"}) {
    SCOPED_TRACE(name);
    const auto path = (dir / name).string();
    writeManifest(path, m);
    EXPECT_EQ(readWholeFile(path).rfind("lhmp: manifest 1\n", 0), 0u) << readWholeFile(path);
    EXPECT_EQ(detectMapFormat(path), "manifest");
    const auto seq = std::dynamic_pointer_cast<const MapSequence>(loadMap(path));
    ASSERT_TRUE(seq);
    EXPECT_EQ(seq->entries().size(), 1u);
  }
  // The writer names the maps relative to the manifest's folder and the reader resolves them
  // there, also when the manifest itself is given by a relative path.
  EXPECT_THAT(readWholeFile((dir / "seq.lhmp").string()), HasSubstr("file: a.csv"));
  const fs::path elsewhere = fs::current_path();
  fs::current_path(dir.parent_path());
  EXPECT_NO_THROW(loadMap((dir.filename() / "seq.lhmp").string()));
  fs::current_path(elsewhere);
  fs::remove_all(dir);
}

TEST(FormatDetection, HandWrittenManifestsWithoutTheMagicStillRead) {
  const auto dir = tmpDir();
  fs::copy_file(data("cliff_python_small.csv"), dir / "a.csv");
  const std::string maps = "maps:\n  - {start: 9, end: 10, file: a.csv}\n";
  for (const std::string& text :
       {"type: sequence\n" + maps,
        "# hourly maps\n\ntime_base: hour_of_day\ntype: sequence\n" + maps,
        "type: 'sequence'   # quoted\n" + maps, "\xEF\xBB\xBFtype: \"sequence\"\r\n" + maps}) {
    SCOPED_TRACE(text);
    { std::ofstream(dir / "hand.txt") << text; }
    EXPECT_EQ(detectMapFormat((dir / "hand.txt").string()), "manifest");
    EXPECT_NO_THROW(loadMap((dir / "hand.txt").string()));
  }
  // The shipped hand-written manifest (no magic) is still known as one, and parses (its maps are
  // at the data location, which the CLI tests use when present).
  const std::string shipped =
      std::string(LHMP_SOURCE_DIR) + "/configs/atc/authors_online_cliff_hourly.yaml";
  EXPECT_EQ(detectMapFormat(shipped), "manifest");
  EXPECT_EQ(readManifest(shipped).maps.size(), 12u);
  fs::remove_all(dir);
}

TEST(FormatDetection, TheExtensionDecidesOnlyForUnrecognisedContent) {
  const auto dir = tmpDir();
  auto err = [&](const std::string& name, const std::string& text) -> std::string {
    { std::ofstream(dir / name) << text; }
    try {
      loadMap((dir / name).string());
    } catch (const Error& e) {
      return e.what();
    }
    return "no error";
  };
  // A header line is not the published layout; .csv and 10 fields pick the Python reader, whose
  // message names the line and field.
  { std::ofstream(dir / "h.csv") << "x,y,r,t,a,b,c,d,w,n\n1,2,3,4,5,6,7,8,9,10\n"; }
  EXPECT_EQ(detectMapFormat((dir / "h.csv").string()), "cliff-python-csv");
  EXPECT_THAT(err("h.csv", "x,y,r,t,a,b,c,d,w,n\n"), HasSubstr("h.csv:1: field 1 (x): 'x'"));
  // A broken manifest named .yaml still gets the manifest reader's message.
  EXPECT_THAT(err("m.yaml", "type: sequense\nmaps: []\n"), HasSubstr("must be 'sequence'"));
  EXPECT_THAT(err("m.yml", "colour: red\n"), HasSubstr("unknown key 'colour'"));
  // Unrecognised content without a known extension: refused with the known formats.
  EXPECT_THAT(err("notes.txt", "hello\n"), HasSubstr("notes.txt: cannot tell the map format"));
  EXPECT_THAT(err("notes.txt", "1,2,3\n"), HasSubstr("cannot tell the map format"));
  // 10 numbers with a non-number among them is not the published layout either.
  EXPECT_THAT(err("n.dat", "1,2,3,4,5,6,7,8,9,x\n"), HasSubstr("cannot tell the map format"));
  // An XML file without <map> is not a CLiFF-map (by content), but .xml still picks its reader.
  EXPECT_THAT(err("other.dat", "<?xml version=\"1.0\"?>\n<maps/>\n"),
              HasSubstr("cannot tell the map format"));
  EXPECT_THAT(err("other.xml", "<?xml version=\"1.0\"?>\n<maps/>\n"), HasSubstr("no <map> root"));
  EXPECT_THROW(detectMapFormat((dir / "missing").string()), IoError);
  fs::remove_all(dir);
}

TEST(FormatDetection, ManifestMagicVersionAndNesting) {
  const auto dir = tmpDir();
  fs::copy_file(data("cliff_python_small.csv"), dir / "a.csv");
  auto err = [&](const std::string& name, const std::string& text) -> std::string {
    { std::ofstream(dir / name) << text; }
    try {
      loadMap((dir / name).string());
    } catch (const Error& e) {
      return e.what();
    }
    return "no error";
  };
  const std::string maps = "type: sequence\nmaps:\n  - {start: 9, end: 10, file: a.csv}\n";
  EXPECT_EQ(err("v1.map", "lhmp: manifest 1\n" + maps), "no error");
  EXPECT_THAT(err("v2.map", "lhmp: manifest 2\n" + maps),
              HasSubstr("lhmp = 'manifest 2'; must be 'manifest 1' (this build reads manifest "
                        "version 1"));
  EXPECT_THAT(err("bad.yaml", "lhmp: banana\n" + maps), HasSubstr("lhmp = 'banana'"));
  // A manifest listing a manifest is refused by content, whatever the listed file's name (here
  // itself: no endless recursion).
  EXPECT_THAT(
      err("self.lhmp",
          "lhmp: manifest 1\ntype: sequence\nmaps:\n  - {start: 0, end: 1, file: self.lhmp}\n"),
      HasSubstr("manifests cannot nest"));
  // ... while a map file named .yaml is not taken for a manifest.
  fs::copy_file(data("cliff_python_small.csv"), dir / "map.yaml");
  EXPECT_EQ(
      err("ok.lhmp",
          "lhmp: manifest 1\ntype: sequence\nmaps:\n  - {start: 0, end: 1, file: map.yaml}\n"),
      "no error");
  fs::remove_all(dir);
}

TEST(AtomicWrite, ReplacesTheFileAndLeavesNoTemporary) {
  const auto dir = tmpDir();
  const auto f = (dir / "out.txt").string();
  writeFileAtomically(f, "one");
  writeFileAtomically(f, "two");
  EXPECT_EQ(readWholeFile(f), "two\n");
  std::size_t n = 0;
  for (const auto& e : fs::directory_iterator(dir)) n += e.is_regular_file();
  EXPECT_EQ(n, 1u);
  EXPECT_THROW(writeFileAtomically((dir / "no/such/dir/x").string(), "x"), IoError);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace lhmp::io
