// Integration: every file `lhmp build`, `train`, `convert` and `export` writes reads back without
// --map-format under a misleading name (the format is known by its content, docs/formats.md).
// Runs on the data shipped with the repository.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "support/LhmpCli.hpp"

namespace {

namespace fs = std::filesystem;
using lhmp::test::kSrc;
using lhmp::test::readJson;
using lhmp::test::run;
using ::testing::HasSubstr;

const std::string kTrain = kSrc + "/data/atc/atc-1024-20_train.csv.gz";
const std::string kTest = kSrc + "/data/atc/atc-1024-20_test.csv.gz";

fs::path tmpDir() { return lhmp::test::tmpDir("lhmp_formats_cli_"); }

std::string firstLine(const fs::path& p) {
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);
  return line;
}

// eval-nll on the map without --map-format; returns its JSON summary (fails the test on error).
nlohmann::json evalNll(const fs::path& map, const fs::path& dir, const std::string& name) {
  const fs::path json = dir / (name + ".nll.json");
  const auto r = run("eval-nll --quiet --map " + map.string() + " --data " + kTest + " --json " +
                     json.string());
  EXPECT_EQ(r.status, 0) << map << ":\n" << r.output;
  if (r.status != 0) return {};
  return readJson(json);
}

TEST(FormatsByContent, BuildOutputsUnderMisleadingNamesReadBack) {
  const auto d = tmpDir();
  struct Case {
    std::string type, config, out, map_type, first_line;
  };
  const Case cases[] = {
      // An hour-by-hour Online CLiFF sequence: a manifest named like our discrete format.
      {"online-cliff", "configs/atc/online_cliff.yaml", "online.lhmp", "sequence",
       "lhmp: manifest 1"},
      // Hourly CLiFF-maps: a manifest with an unknown extension.
      {"cliff", "configs/atc/cliff_hourly.yaml", "hourly.map", "sequence", "lhmp: manifest 1"},
      // A STeF file named like a manifest.
      {"stef", "configs/atc/stef.yaml", "stef.yaml", "stef", "lhmp-stef 1"},
      // One static CLiFF-map (lhmp-discrete) named like the published CSV and XML formats.
      {"cliff", "configs/ethucy/cliff.yaml", "static.csv", "discrete", "# lhmp-discrete-map 2"},
      {"cliff", "configs/ethucy/cliff.yaml", "static.xml", "discrete", "# lhmp-discrete-map 2"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.out);
    const fs::path out = d / c.out;
    const auto b = run("build --quiet --type " + c.type + " --config " + kSrc + "/" + c.config +
                       " --data " + kTrain + " --out " + out.string());
    ASSERT_EQ(b.status, 0) << b.output;
    EXPECT_EQ(firstLine(out), c.first_line);
    const auto j = evalNll(out, d, c.out);
    EXPECT_EQ(j.value("map_type", ""), c.map_type);
    EXPECT_GT(j.value("n", 0), 0);
  }
  // A sequence's maps sit next to the manifest, named relative to it: moving the folder keeps the
  // manifest readable from anywhere.
  const fs::path moved = d / "moved";
  fs::create_directories(moved);
  for (const auto& e : fs::directory_iterator(d))
    if (e.path().filename().string().rfind("online.", 0) == 0)
      fs::rename(e.path(), moved / e.path().filename());
  const auto j = evalNll(moved / "online.lhmp", d, "moved");
  EXPECT_EQ(j.value("map_type", ""), "sequence");
}

TEST(FormatsByContent, TrainedModelNamedCsvReadsBack) {
  const auto d = tmpDir();
  const fs::path model = d / "nemo.csv";
  const auto t = run("train --quiet --config " + kSrc + "/configs/demo/nemo.yaml --data " + kTrain +
                     " --epochs 1 --out " + model.string());
  ASSERT_EQ(t.status, 0) << t.output;
  EXPECT_EQ(evalNll(model, d, "nemo").value("map_type", ""), "nemo");
  // export samples it into each discrete format, each under another format's extension.
  struct Case {
    std::string format, out;
  };
  for (const Case& c :
       {Case{"cliff-xml", "e_xml.csv"}, Case{"cliff-python-csv", "e_py.yaml"},
        Case{"cliff-matlab-csv", "e_matlab.xml"}, Case{"lhmp-discrete", "e_ours.nemo"}}) {
    SCOPED_TRACE(c.out);
    const auto e =
        run("export --map " + model.string() + " --format " + c.format +
            " --bounds -20 20 -10 10 --step 2 --time 1351076400 --out " + (d / c.out).string());
    ASSERT_EQ(e.status, 0) << e.output;
    const auto j = evalNll(d / c.out, d, c.out);
    EXPECT_EQ(j.value("map_type", ""), "discrete");
  }
}

TEST(FormatsByContent, ConvertOutputsUnderMisleadingNamesScoreLikeTheSource) {
  const auto d = tmpDir();
  const std::string src = kSrc + "/data/atc/cliff_map_20121024_full_day.csv";  // Matlab, 11 cols
  const double reference = evalNll(src, d, "src").value("nll_mean", -1.0);
  ASSERT_GT(reference, -1.0);
  struct Case {
    std::string to, out, first;
  };
  for (const Case& c :
       {Case{"cliff-python-csv", "py.xml", ""}, Case{"cliff-xml", "x.csv", "<?xml"},
        Case{"cliff-matlab-csv", "m.yaml", ""}, Case{"lhmp-discrete", "ours.csv", "# lhmp"},
        Case{"cliff-python-csv", "py_no_extension", ""}}) {
    SCOPED_TRACE(c.out);
    const auto r = run("convert --map " + src + " --to " + c.to + " --out " + (d / c.out).string());
    ASSERT_EQ(r.status, 0) << r.output;
    // The published layouts stay as published: no magic line is added to them.
    const std::string first = firstLine(d / c.out);
    if (c.first.empty())
      EXPECT_EQ(std::count(first.begin(), first.end(), ','), c.to == "cliff-matlab-csv" ? 10 : 9)
          << first;
    else
      EXPECT_EQ(first.rfind(c.first, 0), 0u) << first;
    // And convert itself reads it back without --map-format.
    const auto back = run("convert --map " + (d / c.out).string() + " --to lhmp-discrete --out " +
                          (d / (c.out + ".lhmp")).string());
    ASSERT_EQ(back.status, 0) << back.output;
    const auto j = evalNll(d / c.out, d, c.out);
    EXPECT_EQ(j.value("map_type", ""), "discrete");
    EXPECT_DOUBLE_EQ(j.value("nll_mean", 0.0), reference);
  }
}

TEST(FormatsByContent, ExtensionDecidesOnlyForUnrecognisedContent) {
  const auto d = tmpDir();
  // A 10-column CSV with a header line is not recognised by content; the .csv extension picks the
  // Python reader, which names the file, line and field.
  std::ofstream(d / "header.csv")
      << "x,y,rho,theta,c11,c12,c21,c22,w,count\n1,2,3,4,5,6,7,8,9,10\n";
  auto r = run("eval-nll --map " + (d / "header.csv").string() + " --data " + kTest + " --json " +
               (d / "o.json").string());
  EXPECT_NE(r.status, 0);
  EXPECT_THAT(r.output, HasSubstr("header.csv:1: field 1 (x): 'x' is not a number"));
  // Without a known extension, unrecognised content is refused with the list of formats.
  std::ofstream(d / "notes.txt") << "hello\n";
  r = run("eval-nll --map " + (d / "notes.txt").string() + " --data " + kTest + " --json " +
          (d / "o.json").string());
  EXPECT_NE(r.status, 0);
  EXPECT_THAT(r.output, HasSubstr("notes.txt: cannot tell the map format; pass --map-format"));
  // --map-format still overrides detection.
  r = run("eval-nll --map " + kSrc + "/data/atc/cliff_map_20121024_full_day.csv --map-format " +
          "cliff-python-csv --data " + kTest + " --json " + (d / "o.json").string());
  EXPECT_NE(r.status, 0);
  EXPECT_THAT(r.output, HasSubstr("expected 10 comma-separated fields"));
  EXPECT_FALSE(fs::exists(d / "o.json"));
}

// convert says what the target format cannot hold, and how many locations it wrote of how many.
TEST(ConvertCli, NamesWhatTheTargetCannotHoldAndCountsTheLocationsWritten) {
  const auto d = tmpDir();
  const std::string data = kSrc + "/tests/data/";
  // 5 of the XML's 25 locations have no distribution: no CSV row can hold them.
  auto r = run("convert --map " + data + "cliff_small.xml --to cliff-python-csv --out " +
               (d / "x.csv").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("wrote 20 of 25 locations to "));
  EXPECT_THAT(r.output, HasSubstr("convert: note: cliff-python-csv has no row for a location "
                                  "without components: 5 of 25 locations not written"));
  // Matlab -> Python: p becomes the count (not a constant 1), q has no column; --quiet keeps it.
  r = run("convert --quiet --map " + data + "cliff_matlab_small.csv --to cliff-python-csv --out " +
          (d / "p.csv").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("wrote 38 locations"));
  EXPECT_THAT(r.output, HasSubstr("has no q column: the observation ratio q of 38 locations"));
  EXPECT_THAT(r.output, HasSubstr("reads back divided by 0.11207, the largest p of the map"));
  EXPECT_THAT(firstLine(d / "p.csv"), ::testing::EndsWith(",1,0.0038478"));
  // Python -> Matlab: column 10 (q) is unknown, not the count 185; column 11 is p = 185 / 1197.
  r = run("convert --map " + data + "cliff_python_small.csv --to cliff-matlab-csv --out " +
          (d / "m.csv").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(firstLine(d / "m.csv"), ::testing::EndsWith(",1,NaN,0.1545530492898914"));
  EXPECT_THAT(r.output, ::testing::Not(HasSubstr("note")));
  // And the file reads back (by content) with those ratios.
  r = run("convert --map " + (d / "m.csv").string() + " --to lhmp-discrete --out " +
          (d / "m.lhmp").string());
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream in(d / "m.lhmp");
  std::string line;
  for (int i = 0; i < 5; ++i) std::getline(in, line);  // the version and the three comment lines
  EXPECT_EQ(line, "L,-41,-3,0.1545530492898914,nan,1");
}

const std::string kNemo = kSrc + "/tests/data/nemo_v1_tiny.nemo";

TEST(ExportCli, GridsBeyondTheLimitAreRefusedWithTheirRealSize) {
  const auto d = tmpDir();
  // Before: nx * ny overflowed a long ("vector::reserve"), or the double -> long conversion gave
  // "-9223372036854775807 x -9223372036854775807 grid" and an empty file with exit 0.
  auto r = run("export --map " + kNemo + " --time 0 --bounds -1e10 1e10 -1e10 1e10 --out " +
               (d / "a.csv").string());
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("lhmp: error: --step = 1 over --bounds -1e+10 1e+10 -1e+10 "
                                  "1e+10 gives a grid of 20000000001 x 20000000001"));
  EXPECT_THAT(r.output, HasSubstr("at most 5e7"));
  r = run("export --map " + kNemo + " --time 0 --bounds -1e30 1e30 -1e30 1e30 --out " +
          (d / "b.csv").string());
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("gives a grid of 2e+30 x 2e+30"));
  EXPECT_FALSE(fs::exists(d / "a.csv"));
  EXPECT_FALSE(fs::exists(d / "b.csv"));
}

TEST(ExportCli, NoLocationWithAnAnswerIsRefusedAndTheCountMatchesTheFile) {
  const auto d = tmpDir();
  // Before: "121 locations ... written" and a 0-byte file that no reader takes.
  for (const char* format : {"cliff-python-csv", "cliff-matlab-csv"}) {
    SCOPED_TRACE(format);
    const auto r = run("export --map " + kNemo + " --format " + format +
                       " --time 0 --bounds 1000 1010 1000 1010 --out " + (d / "o.csv").string());
    EXPECT_EQ(r.status, 1) << r.output;
    EXPECT_THAT(r.output, HasSubstr("export: none of the 121 locations (11 × 11 grid, step 1 m) "
                                    "lies inside the model's bounds"));
    EXPECT_FALSE(fs::exists(d / "o.csv"));
  }
  // Partly outside: the CSV file holds only the locations with an answer, and says so.
  const auto r = run("export --map " + kNemo + " --time 0 --bounds 30 50 0 4 --step 2 --out " +
                     (d / "p.csv").string());
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream in(d / "p.csv");
  std::set<std::pair<std::string, std::string>> where;
  for (std::string line; std::getline(in, line);)
    where.insert(
        {line.substr(0, line.find(',')),
         line.substr(line.find(',') + 1, line.find(',', line.find(',') + 1) - line.find(',') - 1)});
  EXPECT_THAT(r.output, HasSubstr("export: " + std::to_string(where.size()) + " locations"));
  EXPECT_THAT(r.output, HasSubstr("outside the model's bounds have no components (no information "
                                  "there), not written"));
}

TEST(ExportCli, LocationsFormatWithoutLocationsFromIsRefused) {
  const auto d = tmpDir();
  const auto r = run("export --map " + kNemo + " --time 0 --locations-format cliff-xml --out " +
                     (d / "o.csv").string());
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("--locations-format = 'cliff-xml'; names the format of "
                                  "--locations-from, which is not given"));
}

// A per-sample NLL table in eval-nll's layout with the given NLLs.
void writeNllTable(const fs::path& p, const std::vector<std::string>& nll) {
  std::ofstream o(p);
  o << "t,person_id,x,y,speed,heading,nll\n";
  for (std::size_t i = 0; i < nll.size(); ++i) o << i << ",1," << i << ",0,1,0," << nll[i] << "\n";
}

TEST(CompareNllCli, NllsWhoseStatisticsWouldOverflowAreRefusedWithFileLineAndField) {
  const auto d = tmpDir();
  writeNllTable(d / "a.csv", {"1", "2", "-1e308"});
  writeNllTable(d / "b.csv", {"1.5", "2.5", "3"});
  // Before: "2.5e+306 [95% CI -inf, inf]" and null statistics in the JSON, exit 0.
  auto r = run("compare-nll " + (d / "a.csv").string() + " " + (d / "b.csv").string() + " --json " +
               (d / "c.json").string());
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("a.csv:4: field 7 (nll): -1e308 is beyond +-1e100"));
  EXPECT_FALSE(fs::exists(d / "c.json"));
  // Large but bounded NLLs give finite statistics, never null.
  writeNllTable(d / "a.csv", {"1e100", "-1e100", "1e100"});
  r = run("compare-nll " + (d / "a.csv").string() + " " + (d / "b.csv").string() + " --json " +
          (d / "c.json").string());
  ASSERT_EQ(r.status, 0) << r.output;
  const auto j = readJson(d / "c.json");
  for (const char* k : {"diff_mean", "diff_std", "ci95_low", "ci95_high", "p_value"})
    EXPECT_TRUE(j.at(k).is_number()) << k << ": " << j.dump();
}

TEST(RenderCli, HeatMapGridSizeIsReportedInFullAndStepZeroMeansTheDefault) {
  const auto d = tmpDir();
  {
    std::ofstream o(d / "far.lhmp");
    o << "# lhmp-discrete-map 1\nL,0,0,0.5,1,1\nC,1,1,0,0.1,0,0,0.1,nan,nan\n"
         "L,1e12,0,0.5,1,1\nC,1,1,0,0.1,0,0,0.1,nan,nan\n";
  }
  // Before: "--step gives a grid of -2147483648 x -2147483648 cells" (int overflow).
  auto r = run("render --map " + (d / "far.lhmp").string() + " --intensity --png " +
               (d / "i.png").string());
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("render --intensity: --step = 1 over x -1 .. 1000000000001, y "
                                  "-1 .. 1 m gives a grid of 1000000000002 x 2 cells; at most "
                                  "5e7"));
  // --step 0 is what --help says: the map's own locations (before: "must be finite and > 0").
  r = run("render --map " + (d / "far.lhmp").string() + " --step 0 --bounds -3 3 -3 3 --png " +
          (d / "f.png").string());
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("flow field: 1 arrows"));
  r = run("render --map " + (d / "far.lhmp").string() + " --step -1 --png " +
          (d / "g.png").string());
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("--step = -1; must be finite and >= 0"));
}

}  // namespace
