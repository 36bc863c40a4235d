// Integration: every file `lhmp build`, `train`, `convert` and `export` writes reads back without
// --map-format under a misleading name (the format is known by its content, docs/formats.md).
// Runs on the data shipped with the repository.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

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
      {"cliff", "configs/ethucy/cliff.yaml", "static.csv", "discrete", "# lhmp-discrete-map 1"},
      {"cliff", "configs/ethucy/cliff.yaml", "static.xml", "discrete", "# lhmp-discrete-map 1"},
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

}  // namespace
