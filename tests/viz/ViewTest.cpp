// lhmp view (lhmp/viz/HtmlView.hpp, docs/viz.md "Interactive view"): the quantised data, the
// frames, the input errors, the page's self-containment, and the page itself in headless
// chromium — two fragment times of a time-switching map must draw different map areas, the DOM
// must show the fragment's time, and no script error may be logged. The browser part skips with
// its reason where no chromium (or no Leaflet) is installed.

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <string>

#include "lhmp/io/TextFile.hpp"
#include "lhmp/mod/Angles.hpp"
#include "lhmp/mod/DiscreteMap.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/MapSequence.hpp"
#include "lhmp/viz/HtmlView.hpp"

namespace fs = std::filesystem;
using namespace lhmp;

namespace {

// A 20 m × 10 m grid of locations (1 m apart) whose single component points along `heading`.
std::shared_ptr<DiscreteMap> uniformFlow(double heading, double speed = 1.2) {
  std::vector<MapLocation> locs;
  for (int iy = 0; iy <= 10; ++iy)
    for (int ix = 0; ix <= 20; ++ix) {
      MapLocation l;
      l.x_m = ix, l.y_m = iy, l.motion_ratio = 0.5;
      RawComponent c;
      c.weight = 1.0, c.mean_speed_mps = speed, c.mean_heading_rad = heading;
      c.covariance << 0.04, 0, 0, 0.05;
      l.components.push_back(c);
      locs.push_back(l);
    }
  return std::make_shared<DiscreteMap>(std::move(locs), DiscreteMapOptions{1.0});
}

// East (heading 0) before noon, north (π/2) after, on the local clock of UTC+0.
std::shared_ptr<MapSequence> switchingMap() {
  return std::make_shared<MapSequence>(
      TimeBase::kHourOfDay, 0.0,
      std::vector<SequenceEntry>{{0, 12, uniformFlow(0.0)}, {12, 24, uniformFlow(kPi / 2)}});
}

fs::path tempDir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("lhmp_view_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void writeText(const fs::path& p, const std::string& s) { std::ofstream(p) << s; }

bool haveLeaflet() {
  try {
    viz::leafletDir("");
    return true;
  } catch (const IoError&) {
    return false;
  }
}

// The data block of a page.
nlohmann::json pageData(const std::string& html) {
  const std::string open = "<script id=\"lhmp-data\" type=\"application/json\">";
  const auto a = html.find(open);
  const auto b = html.find("</script>", a);
  EXPECT_NE(a, std::string::npos);
  std::string text = html.substr(a + open.size(), b - a - open.size());
  return nlohmann::json::parse(text);
}

std::vector<std::uint8_t> fromBase64(const std::string& text) {
  std::vector<std::uint8_t> out;
  unsigned acc = 0;
  int bits = 0;
  for (char ch : text) {
    const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    const char* at = std::strchr(k, ch);
    if (ch == '=' || !at) break;
    acc = (acc << 6) | static_cast<unsigned>(at - k);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<std::uint8_t>((acc >> bits) & 0xff));
    }
  }
  return out;
}

std::string run(const std::string& cmd, int* rc = nullptr) {
  std::string out;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return out;
  std::array<char, 4096> buf{};
  std::size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) out.append(buf.data(), n);
  const int status = ::pclose(p);
  if (rc) *rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return out;
}

std::string chromium() {
  if (const char* env = std::getenv("LHMP_CHROMIUM"); env && *env) return env;
  for (const char* name : {"chromium", "chromium-browser", "google-chrome"}) {
    int rc = 1;
    const std::string path = run(std::string("command -v ") + name + " 2>/dev/null", &rc);
    if (rc == 0 && !path.empty()) return path.substr(0, path.find('\n'));
  }
  return "";
}

}  // namespace

TEST(View, QuantisedMixtureMatchesHandComputedBytes) {
  MixtureComponent a, b;
  a.weight = 0.3, b.weight = 0.7;
  a.mean << 0.5, kPi;
  b.mean << 1.2, kPi / 2;
  a.covariance << 0.0025, 0, 0, 0.01;
  b.covariance << 0.01, 0, 0, 0.04;
  const auto q = viz::quantiseMixture(Mixture({a, b}));
  ASSERT_EQ(q.size(), 15u);
  // Heaviest first: 0.7·255 = 178.5 → 179, 1.2 / 0.02 = 60, (π/2)·256/2π = 64, 0.1 / 0.01 = 10,
  // 0.2·255/π = 16.2 → 16.
  EXPECT_EQ(std::vector<int>(q.begin(), q.begin() + 5), (std::vector<int>{179, 60, 64, 10, 16}));
  // 0.3·255 = 76.5 → 77, 0.5 / 0.02 = 25, π·256/2π = 128, 0.05 / 0.01 = 5, 0.1·255/π = 8.1 → 8.
  EXPECT_EQ(std::vector<int>(q.begin() + 5, q.begin() + 10), (std::vector<int>{77, 25, 128, 5, 8}));
  EXPECT_EQ(std::vector<int>(q.begin() + 10, q.end()), std::vector<int>(5, 0));  // no third
}

TEST(View, FramesOfAnHourOfDaySequenceAndOfAStaticMap) {
  const auto seq = std::make_shared<MapSequence>(
      TimeBase::kHourOfDay, 9.0, std::vector<SequenceEntry>{{8, 18, uniformFlow(0.0)}});
  const auto f = viz::viewFrames(*seq, std::nullopt);  // the sequence's own offset, UTC+9
  ASSERT_EQ(f.size(), 24u);
  EXPECT_EQ(f[17].label, "17:00");
  EXPECT_DOUBLE_EQ(f[17].t_s, (17 - 9) * 3600.0);  // 08:00 UTC
  EXPECT_TRUE(f[17].exact);
  EXPECT_FALSE(f[20].exact);                  // 20:00 lies in no interval: the nearest answers
  const auto g = viz::viewFrames(*seq, 0.0);  // shown in UTC instead
  EXPECT_EQ(g[8].label, "08:00");
  EXPECT_DOUBLE_EQ(g[8].t_s, 8 * 3600.0);
  EXPECT_TRUE(g[8].exact);  // 08:00 UTC is 17:00 on the sequence's clock: covered
  const auto s = viz::viewFrames(*uniformFlow(0.0), std::nullopt);
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0].label, "static");
  EXPECT_EQ(viz::clockLabel(1351077300, 9), "20:15");  // ATC: 2012-10-24 11:15 UTC
}

TEST(View, PageIsSelfContainedAndCarriesTheMapPerFrame) {
  if (!haveLeaflet()) GTEST_SKIP() << "no Leaflet (Debian libjs-leaflet) at the default place";
  viz::ViewOptions o;
  viz::ViewSummary s;
  const std::string html = viz::viewHtml(*switchingMap(), o, &s);
  EXPECT_EQ(html.find("<script src"), std::string::npos);
  EXPECT_EQ(html.find("<link"), std::string::npos);
  EXPECT_EQ(html.find("url(images/"), std::string::npos);  // Leaflet's icons are inlined
  // ... byte for byte: every inlined PNG starts with the PNG signature 89 50 4E 47 0D 0A 1A 0A
  // (base64 "iVBORw0KGgo"). Until 2026-12-25 the icons were read as text lines, their "\r\n"
  // turned into "\n", and the browser could not decode them ("iVBORwoaCg").
  const std::string uri = "data:image/png;base64,";
  std::size_t icons = 0;
  for (std::size_t at = html.find(uri); at != std::string::npos; at = html.find(uri, at + 1)) {
    EXPECT_EQ(html.compare(at + uri.size(), 11, "iVBORw0KGgo"), 0) << html.substr(at, 40);
    ++icons;
  }
  EXPECT_GT(icons, 0u);
  EXPECT_NE(html.find("L.CRS.Simple"), std::string::npos);
  EXPECT_EQ(s.frames, 24u);
  EXPECT_EQ(s.cell_m, 0.5);  // the smallest cell size: 24 frames of this small map fit
  const auto d = pageData(html);
  EXPECT_EQ(d["frames"].size(), 24u);
  EXPECT_EQ(d["frames"][6]["label"], "06:00");
  EXPECT_EQ(d["ncells"], s.cells);
  EXPECT_TRUE(d["walls"].is_null());
  // The extent is the locations ± the radius: 22 m × 12 m of 0.5 m cells.
  EXPECT_EQ(d["grid"]["nx"], 44);
  EXPECT_EQ(d["grid"]["ny"], 24);
  const std::string mix = d["mix"];
  EXPECT_EQ(mix.size(), (24 * s.cells * 15 + 2) / 3 * 4);
  // Decoded: every exported cell's one component — weight 255, speed 60 (1.2 m/s), heading byte 0
  // at 06:00 (east) and 64 (π/2) at 18:00; no second component.
  const auto bytes = fromBase64(mix);
  ASSERT_EQ(bytes.size(), 24 * s.cells * 15);
  for (std::size_t frame : {6u, 18u})
    for (std::size_t c = 0; c < s.cells; ++c) {
      const std::uint8_t* p = bytes.data() + (frame * s.cells + c) * 15;
      ASSERT_EQ(p[0], 255) << "frame " << frame << " cell " << c;
      EXPECT_EQ(p[1], 60);
      EXPECT_EQ(p[2], frame == 6 ? 0 : 64);
      EXPECT_EQ(p[5], 0);
    }
}

TEST(View, PlansAreColouredAgainstTheFlowOfEachFrame) {
  if (!haveLeaflet()) GTEST_SKIP() << "no Leaflet (Debian libjs-leaflet) at the default place";
  const auto dir = tempDir("plans");
  writeText(dir / "west.csv", "x_m,y_m,yaw_rad\n15,5,3.14\n10,5,3.14\n5,5,3.14\n");
  writeText(dir / "west.json", R"({"solved": true, "length_m": 10.0, "mod_cost": 1.5,
    "against_flow_fraction": 1.0, "cost_curve": [[1, 2]]})");
  writeText(dir / "north.csv", "x_m,y_m,yaw_rad\n5,1,1.57\n5,6,1.57\n");
  viz::ViewOptions o;
  o.plan_csvs = {(dir / "west.csv").string(), (dir / "north.csv").string()};
  const auto d = pageData(viz::viewHtml(*switchingMap(), o));
  ASSERT_EQ(d["plans"].size(), 2u);
  const auto& west = d["plans"][0];
  EXPECT_EQ(west["name"], "west");
  EXPECT_EQ(west["against"][6], "11");   // 06:00: flow east, path west
  EXPECT_EQ(west["against"][18], "00");  // 18:00: flow north, path west: 90° is not against
  EXPECT_EQ(west["summary"]["mod_cost"], 1.5);
  EXPECT_FALSE(west["summary"].contains("cost_curve"));
  const auto& north = d["plans"][1];
  EXPECT_TRUE(north["summary"].is_null());  // no JSON beside it
  EXPECT_EQ(north["against"][18], "0");
  fs::remove_all(dir);
}

TEST(View, PredictionsCarryTheirTruthAndRollouts) {
  if (!haveLeaflet()) GTEST_SKIP() << "no Leaflet (Debian libjs-leaflet) at the default place";
  const auto dir = tempDir("pred");
  std::string csv =
      "person_id,trajectory_index,rollout,step,t_s,x_m,y_m,log_density,executed_log_density,"
      "most_likely\n";
  for (int r = 0; r < 2; ++r)
    for (int k = 1; k <= 3; ++k)
      csv += "7,0," + std::to_string(r) + "," + std::to_string(k) + "," + std::to_string(100 + k) +
             "," + std::to_string(2 + k) + "," + std::to_string(5 + r * 0.5 * k) + ",-1,-1," +
             (r == 1 ? "1" : "0") + "\n";
  writeText(dir / "rollouts.csv", csv);
  Trajectory t;
  t.person_id = 7;
  for (int k = -4; k <= 5; ++k) t.points.push_back({100.0 + k, 2.0 + k, 5.0, 1.0, 0.0});
  std::vector<Trajectory> truth{t};
  viz::ViewOptions o;
  o.predictions_csv = (dir / "rollouts.csv").string();
  o.truth = &truth;
  viz::ViewSummary s;
  const auto d = pageData(viz::viewHtml(*switchingMap(), o, &s));
  ASSERT_EQ(d["trajectories"].size(), 1u);
  const auto& p = d["trajectories"][0];
  EXPECT_EQ(p["id"], "7.0");
  EXPECT_DOUBLE_EQ(p["t0"].get<double>(), 100.0);  // one step (1 s) before the first point
  EXPECT_EQ(p["o"], nlohmann::json::parse("[2.0, 5.0]"));
  EXPECT_EQ(p["obs"].size(), 5u);    // t = 96 … 100
  EXPECT_EQ(p["truth"].size(), 4u);  // t = 100 … 103
  EXPECT_EQ(p["len"], nlohmann::json::parse("[3, 3]"));
  EXPECT_EQ(p["ml"], 1);
  EXPECT_EQ(p["clock"], "00:01");
  // Rollout 1, step 2: (4, 6) relative to (2, 5) in 2 cm units: (100, 50), little-endian int16.
  const std::string xy = p["xy"];
  EXPECT_EQ(xy.size(), 32u);  // 2 rollouts × 3 points × 2 int16
  // No truth: a clear error naming the flag.
  viz::ViewOptions bad = o;
  bad.truth = nullptr;
  try {
    viz::viewHtml(*switchingMap(), bad);
    FAIL() << "no error without the truth";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("needs --data"), std::string::npos) << e.what();
  }
  // A person the recordings do not hold: the file, the line and the person.
  truth[0].person_id = 8;
  try {
    viz::viewHtml(*switchingMap(), o);
    FAIL() << "no error for a person not in the recordings";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("rollouts.csv:2: person 7"), std::string::npos)
        << e.what();
  }
  fs::remove_all(dir);
}

TEST(View, ManyRolloutsKeepEveryKthTrajectory) {
  if (!haveLeaflet()) GTEST_SKIP() << "no Leaflet (Debian libjs-leaflet) at the default place";
  const auto dir = tempDir("many");
  std::string csv = "person_id,trajectory_index,rollout,step,t_s,x_m,y_m\n";
  for (int person : {7, 8, 9})
    for (int k = 1; k <= 2; ++k)
      csv += std::to_string(person) + ",0,0," + std::to_string(k) + "," + std::to_string(100 + k) +
             ",3,5\n";
  writeText(dir / "rollouts.csv", csv);
  Trajectory t;
  t.person_id = 7;  // only the kept trajectory needs its truth
  for (int k = 0; k <= 3; ++k) t.points.push_back({100.0 + k, 2.0, 5.0, 1.0, 0.0});
  std::vector<Trajectory> truth{t};
  viz::ViewOptions o;
  o.predictions_csv = (dir / "rollouts.csv").string();
  o.truth = &truth;
  o.max_rollout_points = 2;  // 6 points: every 3rd trajectory
  viz::ViewSummary s;
  const auto d = pageData(viz::viewHtml(*switchingMap(), o, &s));
  EXPECT_EQ(s.trajectories_in, 3u);
  EXPECT_EQ(s.trajectories, 1u);
  ASSERT_EQ(d["trajectories"].size(), 1u);
  EXPECT_EQ(d["trajectories"][0]["person"], 7);
  EXPECT_NE(d["trajectory_note"].get<std::string>().find("showing 1 of the 3"), std::string::npos);
  fs::remove_all(dir);
}

TEST(View, BadInputNamesFileLineAndField) {
  if (!haveLeaflet()) GTEST_SKIP() << "no Leaflet (Debian libjs-leaflet) at the default place";
  const auto dir = tempDir("bad");
  writeText(dir / "nll.csv", "t,person_id,x,y,speed,heading,nll\n1,2,3,4,1,0,2.5\n1,2,3,4,1,0,x\n");
  viz::ViewOptions o;
  o.per_sample_csv = (dir / "nll.csv").string();
  try {
    viz::viewHtml(*switchingMap(), o);
    FAIL() << "no error";
  } catch (const ParseError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("nll.csv:3:"), std::string::npos) << m;
    EXPECT_NE(m.find("nll"), std::string::npos) << m;
  }
  writeText(dir / "nll.csv", "t,person,x,y\n1,2,3,4\n");
  try {
    viz::viewHtml(*switchingMap(), o);
    FAIL() << "no error";
  } catch (const ParseError& e) {
    EXPECT_NE(std::string(e.what()).find("no column 'nll'"), std::string::npos) << e.what();
  }
  // An NLL no eval-nll writes (it swamped its cell's mean) is refused naming the line.
  writeText(dir / "nll.csv", "t,person_id,x,y,speed,heading,nll\n1,2,3,4,1,0,-1e308\n");
  try {
    viz::viewHtml(*switchingMap(), o);
    FAIL() << "no error";
  } catch (const ParseError& e) {
    EXPECT_NE(std::string(e.what()).find("nll.csv:2: field 'nll' = "), std::string::npos)
        << e.what();
  }
  // A good file: the cell mean of the samples in it; a sample at 1e300 m is outside (its cell
  // index has no int: before, an undefined conversion).
  writeText(dir / "nll.csv",
            "t,person_id,x,y,speed,heading,nll\n1,2,3.1,4.1,1,0,2\n1,2,3.2,4.2,1,0,3\n"
            "1,2,99,99,1,0,7\n1,2,1e300,4,1,0,1\n");
  viz::ViewSummary s;
  const auto d = pageData(viz::viewHtml(*switchingMap(), o, &s));
  EXPECT_EQ(s.nll_samples, 2u);
  EXPECT_EQ(d["nll"]["outside"], 2);
  ASSERT_EQ(d["nll"]["mean"].size(), 1u);
  EXPECT_DOUBLE_EQ(d["nll"]["mean"][0].get<double>(), 2.5);
  // Cell of (3.1, 4.1) on the grid from (−1, −1) of 0.5 m: ix 8, iy 10, nx 44.
  EXPECT_EQ(d["nll"]["cells"][0], 10 * 44 + 8);
  // A predict CSV given as a plan (it has x_m and y_m: drawn before as one zigzag path), and a
  // predictions file with its header alone (an empty layer before).
  const std::string predict_header =
      "person_id,trajectory_index,rollout,step,t_s,x_m,y_m,log_density,executed_log_density,"
      "most_likely\n";
  writeText(dir / "rollouts.csv", predict_header + "7,0,0,1,101,3,5,-1,-1,1\n");
  viz::ViewOptions as_plan;
  as_plan.plan_csvs = {(dir / "rollouts.csv").string()};
  try {
    viz::viewHtml(*switchingMap(), as_plan);
    FAIL() << "a predict CSV taken as a plan";
  } catch (const ParseError& e) {
    EXPECT_NE(std::string(e.what()).find("rollouts.csv:1: columns of lhmp predict --csv"),
              std::string::npos)
        << e.what();
  }
  writeText(dir / "rollouts.csv", predict_header);
  std::vector<Trajectory> no_truth;
  viz::ViewOptions empty;
  empty.predictions_csv = (dir / "rollouts.csv").string();
  empty.truth = &no_truth;
  try {
    viz::viewHtml(*switchingMap(), empty);
    FAIL() << "a header-only predictions file taken";
  } catch (const ParseError& e) {
    EXPECT_NE(std::string(e.what()).find("rollouts.csv: no predicted points"), std::string::npos)
        << e.what();
  }
  viz::ViewOptions nol;
  nol.leaflet_dir = (dir / "nothing").string();
  try {
    viz::viewHtml(*switchingMap(), nol);
    FAIL() << "no error without Leaflet";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("libjs-leaflet"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

// The command with every flag of the issue, on the shipped ATC hour: constant-velocity rollouts of
// the test people (lhmp predict --csv) with their truth, a per-sample NLL file, a plan with its
// JSON.
TEST(View, CommandTakesEveryFlagOnTheShippedData) {
  if (!haveLeaflet()) GTEST_SKIP() << "no Leaflet (Debian libjs-leaflet) at the default place";
  const std::string lhmp = std::string(LHMP_BINARY_DIR) + "/apps/lhmp";
  if (!fs::exists(lhmp)) GTEST_SKIP() << "no lhmp binary at " << lhmp;
  const std::string src = LHMP_SOURCE_DIR;
  const std::string test = src + "/data/atc/atc-1024-20_test.csv.gz";
  const auto dir = tempDir("cli");
  int rc = -1;
  std::string out = run(lhmp + " predict --predictor cvm --data " + test + " --config " + src +
                            "/configs/atc/lhmp.yaml --json " + (dir / "p.json").string() +
                            " --csv " + (dir / "rollouts.csv").string() + " --quiet 2>&1",
                        &rc);
  ASSERT_EQ(rc, 0) << out;
  writeText(dir / "nll.csv", "t,person_id,x,y,speed,heading,nll\n1351077300,1,0.2,0.3,1,0,1.5\n");
  writeText(dir / "plan.csv", "x_m,y_m,yaw_rad\n-23,1,0\n0,-5,0\n41,-17,0\n");
  writeText(dir / "plan.json", R"({"solved": true, "length_m": 70.0})");
  const std::string page = (dir / "view.html").string();
  out = run(lhmp + " view --map " + src + "/data/atc/cliff_map_20121024_full_day.csv --occupancy " +
                src + "/data/atc/map.yaml --utc-offset-h 9 --per-sample " +
                (dir / "nll.csv").string() + " --predictions " + (dir / "rollouts.csv").string() +
                " --data " + test + " --plan " + (dir / "plan.csv").string() + " --out " + page +
                " 2>&1",
            &rc);
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find(page), std::string::npos) << out;  // the page's path is printed
  const auto d = pageData(io::readWholeFile(page));
  EXPECT_EQ(d["frames"].size(), 1u);  // one static CLiFF-map
  EXPECT_EQ(d["utc_offset_h"], 9.0);
  EXPECT_FALSE(d["walls"].is_null());
  EXPECT_EQ(d["nll"]["samples"], 1);
  EXPECT_GT(d["trajectories"].size(), 10u);
  for (const auto& t : d["trajectories"]) EXPECT_FALSE(t["truth"].empty()) << t["id"];
  EXPECT_EQ(d["trajectories"][0]["clock"].get<std::string>().substr(0, 2), "20");  // 20:xx JST
  ASSERT_EQ(d["plans"].size(), 1u);
  EXPECT_EQ(d["plans"][0]["summary"]["length_m"], 70.0);
  // --predictions without --data: refused, naming both.
  out =
      run(lhmp + " view --map " + src + "/data/atc/cliff_map_20121024_full_day.csv --predictions " +
              (dir / "rollouts.csv").string() + " --out " + page + " 2>&1",
          &rc);
  EXPECT_EQ(rc, 1);
  EXPECT_NE(out.find("needs --data"), std::string::npos) << out;
  fs::remove_all(dir);
}

// The page in a real browser: headless chromium at two fragment times.
TEST(ViewBrowser, TwoFragmentTimesDrawDifferentFlowWithoutScriptErrors) {
  const std::string browser = chromium();
  if (browser.empty())
    GTEST_SKIP() << "no chromium in PATH (Debian package chromium; scripts/setup-deps installs it, "
                    "or set LHMP_CHROMIUM)";
  if (!haveLeaflet()) GTEST_SKIP() << "no Leaflet (Debian libjs-leaflet) at the default place";
  const auto dir = tempDir("browser");
  const fs::path page = dir / "view.html";
  viz::ViewOptions o;
  o.title = "time-switching test map";
  // A plan westwards and one predicted person (drawn only with their layers; the screenshots show
  // the flow alone).
  writeText(dir / "west.csv", "x_m,y_m,yaw_rad\n15,5,3.14\n10,5,3.14\n5,5,3.14\n");
  writeText(
      dir / "rollouts.csv",
      "person_id,trajectory_index,rollout,step,t_s,x_m,y_m\n7,0,0,1,101,3,5\n7,0,0,2,102,4,5\n");
  Trajectory person;
  person.person_id = 7;
  for (int k = -2; k <= 3; ++k) person.points.push_back({100.0 + k, 2.0 + k, 5.0, 1.0, 0.0});
  const std::vector<Trajectory> truth{person};
  o.plan_csvs = {(dir / "west.csv").string()};
  o.predictions_csv = (dir / "rollouts.csv").string();
  o.truth = &truth;
  viz::writeView(*switchingMap(), o, page.string());
  const std::string common = "timeout 60 '" + browser +
                             "' --headless --no-sandbox --disable-gpu --hide-scrollbars "
                             "--no-first-run --user-data-dir='" +
                             (dir / "profile").string() +
                             "' --window-size=1000,700 --virtual-time-budget=4000 "
                             "--enable-logging=stderr --v=0 ";
  auto url = [&](const std::string& frag) { return "'file://" + page.string() + "#" + frag + "'"; };
  auto shot = [&](const std::string& frag, const std::string& name) {
    const fs::path png = dir / name;
    int rc = -1;
    const std::string log =
        run(common + "--screenshot='" + png.string() + "' " + url(frag) + " 2>&1", &rc);
    EXPECT_EQ(rc, 0) << log;
    EXPECT_EQ(log.find("Uncaught"), std::string::npos) << log;
    cv::Mat img = cv::imread(png.string(), cv::IMREAD_COLOR);
    EXPECT_FALSE(img.empty()) << "no screenshot " << png << "\n" << log;
    return img;
  };
  const cv::Mat morning = shot("t=06:00&layer=flow", "t06.png");
  const cv::Mat evening = shot("t=18:00&layer=flow", "t18.png");
  const cv::Mat again = shot("t=06:00&layer=flow", "t06b.png");
  ASSERT_FALSE(morning.empty());
  ASSERT_FALSE(evening.empty());
  ASSERT_FALSE(again.empty());
  ASSERT_EQ(morning.size(), evening.size());
  // The map area: left of the 320 px panel, clear of the zoom (top left) and scale (bottom left)
  // controls.
  const cv::Rect area(60, 90, morning.cols - 320 - 70, morning.rows - 90 - 60);
  auto changed = [&](const cv::Mat& a, const cv::Mat& b) {
    cv::Mat diff, grey;
    cv::absdiff(a(area), b(area), diff);
    cv::cvtColor(diff, grey, cv::COLOR_BGR2GRAY);
    return cv::countNonZero(grey > 30) / static_cast<double>(area.area());
  };
  const double between = changed(morning, evening);
  EXPECT_GT(between, 0.01) << "06:00 and 18:00 draw the same map area";
  EXPECT_LT(changed(morning, again), 1e-4) << "the same fragment drew two different pictures";
  // The arrows are drawn in the heading's colour: red (east) at 06:00, yellow-green (north) later.
  const cv::Scalar m = cv::mean(morning(area)), e = cv::mean(evening(area));
  EXPECT_GT(e[1] - m[1], 0.5) << "evening not greener: " << m << " vs " << e;

  // The DOM: the scripts ran, show the fragment's time and logged no error.
  int rc = -1;
  const std::string dom = run(
      common + "--dump-dom " +
          url("t=18:00&layer=flow,walls,plans,predictions&traj=7.0&probe=5.1,4.9&zoom=4&c=10,5") +
          " 2>" + (dir / "dom.log").string(),
      &rc);
  ASSERT_EQ(rc, 0) << dom;
  EXPECT_NE(dom.find("data-ready=\"1\""), std::string::npos) << dom.substr(0, 2000);
  EXPECT_NE(dom.find("data-time=\"18:00\""), std::string::npos);
  EXPECT_NE(dom.find("<span id=\"time-label\">18:00</span>"), std::string::npos);
  EXPECT_NE(dom.find("data-errors=\"0\""), std::string::npos);
  EXPECT_NE(dom.find("<pre id=\"lhmp-errors\" hidden=\"\"></pre>"), std::string::npos)
      << "script errors in the page";
  EXPECT_NE(dom.find("data-layers=\"flow,walls,plans,predictions\""), std::string::npos);
  // The chosen trajectory's fan and truth, and the plan coloured along the flow at 18:00 (north;
  // the path runs west: 90° off, not against).
  EXPECT_NE(dom.find("data-traj=\"7.0\""), std::string::npos);
  EXPECT_NE(dom.find("person 7, start 00:01, 1 rollout over 2 s"), std::string::npos);
  EXPECT_NE(dom.find("stroke=\"#2ca02c\""), std::string::npos) << "no truth drawn";
  EXPECT_NE(dom.find("stroke=\"#7b3294\""), std::string::npos) << "no rollout drawn";
  EXPECT_NE(dom.find("stroke=\"#1f77b4\""), std::string::npos) << "no along-flow plan piece";
  EXPECT_EQ(dom.find("stroke=\"#d62728\""), std::string::npos) << "an against-flow piece at 18:00";
  EXPECT_NE(dom.find("<b>west</b>: 10.0 m drawn, 0 % against the flow shown"), std::string::npos);
  EXPECT_NE(dom.find("data-zoom=\"4\""), std::string::npos);  // the fragment's zoom, reproduced
  // The readout pinned at (5.1, 4.9): the nearest cell's one component at 18:00, quantised —
  // weight 255/255, speed 60 · 0.02 m/s ± 20 · 0.01, heading byte 64 = 90° ± 18·180/255 = 12.7°.
  EXPECT_NE(dom.find("<td>1.00</td><td>1.20 ±0.20</td><td>90° ±13°</td>"), std::string::npos)
      << dom.substr(dom.find("id=\"readout\""), 1500);
  const auto arrows = dom.find("data-arrows=\"");
  ASSERT_NE(arrows, std::string::npos);
  EXPECT_GT(std::stoi(dom.substr(arrows + 13)), 100);
  const std::string log = io::readWholeFile((dir / "dom.log").string());
  EXPECT_EQ(log.find("Uncaught"), std::string::npos) << log;
  fs::remove_all(dir);
}
