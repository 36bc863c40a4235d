// OccupancyMap: map_server conventions, thresholds, errors and inflation against a brute-force
// oracle.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <random>

#include "lhmp/io/DataDir.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/occupancy/OccupancyMap.hpp"

namespace fs = std::filesystem;
using lhmp::occupancy::CellState;
using lhmp::occupancy::MapServerConfig;
using lhmp::occupancy::OccupancyMap;

namespace {

constexpr double kTol = 1e-12;

fs::path tempDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() /
                     ("lhmp_occ_" + name + "_" +
                      std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
  fs::create_directories(d);
  return d;
}

void writeText(const fs::path& p, const std::string& s) {
  std::ofstream f(p);
  f << s;
}

std::string messageOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const lhmp::Error& e) {
    return e.what();
  }
  return "<no error>";
}

}  // namespace

TEST(OccupancyMap, CellCentresFollowMapServerConventionWithRowZeroAtTop) {
  cv::Mat states(3, 4, CV_8UC1, cv::Scalar(0));
  const OccupancyMap m(states, 0.5, -1.0, 2.0);
  EXPECT_EQ(m.rows(), 3);
  EXPECT_EQ(m.cols(), 4);
  // y = origin_y + (rows − row − 0.5)·res; row 0 is the top.
  EXPECT_NEAR(m.cellCenter(0, 0).x, -0.75, kTol);
  EXPECT_NEAR(m.cellCenter(0, 0).y, 2.0 + 2.5 * 0.5, kTol);
  EXPECT_NEAR(m.cellCenter(2, 3).x, -1.0 + 3.5 * 0.5, kTol);
  EXPECT_NEAR(m.cellCenter(2, 3).y, 2.25, kTol);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) {
      const auto p = m.cellCenter(r, c);
      const auto cell = m.cellAt(p.x, p.y);
      ASSERT_TRUE(cell);
      EXPECT_EQ(cell->row, r);
      EXPECT_EQ(cell->col, c);
    }
  EXPECT_TRUE(m.isInside(-1.0, 2.0));
  EXPECT_FALSE(m.isInside(1.0, 2.0));  // x max is exclusive
  EXPECT_FALSE(m.isInside(0.0, 3.5));
  EXPECT_FALSE(m.isInside(0.0, 1.999));
  EXPECT_FALSE(m.isInside(std::nan(""), 2.5));
  EXPECT_FALSE(m.cellAt(5.0, 2.5));
}

TEST(OccupancyMap, ThresholdsClassifyPixelsAsMapServerTrinaryDoes) {
  // p = (255 − v)/255: 255 → 0 free; 0 → 1 occupied; 128 → 0.498 unknown; 200 → 0.216 unknown;
  // 210 → 0.176 free; 80 → 0.686 occupied.
  cv::Mat grey = (cv::Mat_<std::uint8_t>(1, 6) << 255, 0, 128, 200, 210, 80);
  MapServerConfig c;
  c.resolution_m = 1.0;
  const OccupancyMap m = OccupancyMap::fromImage(grey, c);
  const CellState want[6] = {CellState::kFree,    CellState::kOccupied, CellState::kUnknown,
                             CellState::kUnknown, CellState::kFree,     CellState::kOccupied};
  for (int i = 0; i < 6; ++i) EXPECT_EQ(m.state(0, i), want[i]) << "pixel " << i;
  EXPECT_TRUE(m.isFree(0.5, 0.5));
  EXPECT_FALSE(m.isFree(1.5, 0.5));
  EXPECT_FALSE(m.isFree(2.5, 0.5));  // unknown is not free
  c.negate = true;                   // p = v/255
  const OccupancyMap n = OccupancyMap::fromImage(grey, c);
  EXPECT_EQ(n.state(0, 0), CellState::kOccupied);
  EXPECT_EQ(n.state(0, 1), CellState::kFree);
}

TEST(OccupancyMap, LoadsYamlAndImageRelativeToTheYamlFolder) {
  const fs::path d = tempDir("load");
  fs::create_directories(d / "img");
  cv::Mat grey(4, 6, CV_8UC1, cv::Scalar(255));
  grey.at<std::uint8_t>(0, 5) = 0;  // top-right pixel occupied
  ASSERT_TRUE(cv::imwrite((d / "img" / "m.png").string(), grey));
  writeText(d / "m.yaml",
            "image: img/m.png\nresolution: 0.25\norigin: [10.0, -3.0, 0.0]\nnegate: 0\n"
            "occupied_thresh: 0.65\nfree_thresh: 0.196\n");
  const OccupancyMap m = OccupancyMap::load((d / "m.yaml").string());
  EXPECT_EQ(m.rows(), 4);
  EXPECT_EQ(m.cols(), 6);
  EXPECT_DOUBLE_EQ(m.resolution(), 0.25);
  EXPECT_DOUBLE_EQ(m.originX(), 10.0);
  EXPECT_DOUBLE_EQ(m.maxY(), -2.0);
  EXPECT_FALSE(m.isFree(10.0 + 5.5 * 0.25, -3.0 + 3.5 * 0.25));  // top right
  EXPECT_TRUE(m.isFree(10.0 + 5.5 * 0.25, -3.0 + 0.5 * 0.25));   // bottom right
  EXPECT_EQ(m.freeCellCount(), 23u);
  fs::remove_all(d);
}

TEST(OccupancyMap, BadYamlGivesErrorsNamingFileAndKey) {
  const fs::path d = tempDir("errors");
  cv::Mat grey(2, 2, CV_8UC1, cv::Scalar(255));
  ASSERT_TRUE(cv::imwrite((d / "m.png").string(), grey));
  const std::string ok = "image: m.png\nresolution: 0.05\norigin: [0, 0, 0]\n";
  const auto load = [&](const std::string& text) {
    writeText(d / "bad.yaml", text);
    return messageOf([&] { OccupancyMap::load((d / "bad.yaml").string()); });
  };
  EXPECT_NE(load(ok + "colour: red\n").find("unknown key 'colour'"), std::string::npos);
  EXPECT_NE(load(ok + "negate: 2\n").find("negate"), std::string::npos);
  EXPECT_NE(load("image: m.png\norigin: [0, 0, 0]\n").find("missing key 'resolution'"),
            std::string::npos);
  EXPECT_NE(load("image: m.png\nresolution: -1\norigin: [0, 0, 0]\n").find("resolution = -1"),
            std::string::npos);
  EXPECT_NE(load("image: m.png\nresolution: abc\norigin: [0, 0, 0]\n")
                .find(":2: resolution = 'abc'; must be a number"),
            std::string::npos);
  // Every message: file:line: key = value; rule.
  const std::string bad = (d / "bad.yaml").string();
  EXPECT_EQ(load(ok + "negate: 2\n"), bad + ":4: negate = '2'; must be one of 0, 1");
  EXPECT_EQ(load(ok + "mode: scale\n"), bad + ":4: mode = 'scale'; must be one of trinary");
  EXPECT_EQ(load("image: m.png\nresolution: 0.1\norigin: [0, 0, 0.5]\n"),
            bad + ":3: origin[2] = 0.5; must be 0 (rotated map_server maps are not supported)");
  EXPECT_EQ(load(ok + "occupied_thresh: 0\n"), bad + ":4: occupied_thresh = 0; must be in (0, 1]");
  EXPECT_EQ(load(ok + "free_thresh: 0.9\n"),
            bad + ":4: free_thresh = 0.9; must be in [0, occupied_thresh)");
  EXPECT_EQ(load(ok + "colour: red\n"),
            bad +
                ":4: unknown key 'colour'; known keys: image, resolution, origin, negate, "
                "occupied_thresh, free_thresh, mode");
  EXPECT_NE(load("image: m.png\nresolution: 0.1\norigin: [0, 0]\n").find("origin"),
            std::string::npos);
  EXPECT_NE(load(ok + "free_thresh: 0.9\n").find("free_thresh"), std::string::npos);
  const std::string missing = load("image: nothere.png\nresolution: 0.1\norigin: [0, 0, 0]\n");
  EXPECT_NE(missing.find("nothere.png"), std::string::npos) << missing;
  EXPECT_NE(
      messageOf([&] { OccupancyMap::load((d / "absent.yaml").string()); }).find("absent.yaml"),
      std::string::npos);
  EXPECT_THROW(OccupancyMap::load((d / "absent.yaml").string()), lhmp::IoError);
  writeText(d / "notimg.png", "not a png");
  EXPECT_NE(load("image: notimg.png\nresolution: 0.1\norigin: [0, 0, 0]\n").find("notimg.png"),
            std::string::npos);
  // A PNG whose header claims 30000 × 30000 pixels: refused from the header, before decoding
  // (a 150 KB file took 3.6 GB and ended in OpenCV's raw message).
  {
    std::ofstream o(d / "huge.png", std::ios::binary);
    const unsigned char head[] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n', 0, 0, 0,    13,
                                  'I',  'H', 'D', 'R', 0,    0,    0x75, 0x30, 0, 0, 0x75, 0x30};
    o.write(reinterpret_cast<const char*>(head), sizeof head);
  }
  EXPECT_EQ(load("image: huge.png\nresolution: 0.05\norigin: [0, 0, 0]\n"),
            bad + ": image '" + (d / "huge.png").string() +
                "' is 30000 × 30000 pixels; at most 50 million (coarsen the map: resolution in "
                "metres per pixel)");
  // A folder as the image: not "does not exist".
  fs::create_directories(d / "adir");
  EXPECT_EQ(load("image: adir\nresolution: 0.05\norigin: [0, 0, 0]\n"),
            bad + ": image '" + (d / "adir").string() + "' is not a regular file");
  fs::remove_all(d);
}

TEST(OccupancyMap, InflationMatchesBruteForceDistanceToNonFreeCells) {
  // Random obstacles; the oracle takes the minimum centre-to-centre distance to any non-free cell,
  // the image being surrounded by non-free cells.
  const std::uint64_t seed = 7;
  std::mt19937_64 rng(seed);
  std::bernoulli_distribution occ(0.04);
  const int rows = 23, cols = 31;
  cv::Mat states(rows, cols, CV_8UC1, cv::Scalar(0));
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c)
      if (occ(rng)) states.at<std::uint8_t>(r, c) = occ(rng) ? 2 : 1;
  const double res = 0.1;
  const OccupancyMap base(states, res, 0.0, 0.0);
  for (double radius : {0.0, 0.05, 0.1, 0.15, 0.25, 0.37}) {
    const OccupancyMap m = base.inflated(radius);
    EXPECT_DOUBLE_EQ(m.inflationRadius(), radius);
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < cols; ++c) {
        double best = 1e9;
        for (int rr = -1; rr <= rows; ++rr)
          for (int cc = -1; cc <= cols; ++cc) {
            const bool inside = rr >= 0 && cc >= 0 && rr < rows && cc < cols;
            if (inside && states.at<std::uint8_t>(rr, cc) == 0) continue;
            best = std::min(best, std::hypot(rr - r, cc - c) * res);
          }
        const bool want = best > 0.0 && best > radius + 1e-6;
        ASSERT_EQ(m.isFreeCell(r, c), want) << "seed " << seed << " radius " << radius << " cell "
                                            << r << "," << c << " oracle distance " << best;
        const auto p = m.cellCenter(r, c);
        EXPECT_NEAR(*m.clearance(p.x, p.y), best, 1e-4);
      }
  }
  EXPECT_THROW(base.inflated(-0.1), lhmp::InvalidArgument);
}

TEST(OccupancyMap, ShippedAtcYamlLoadsTheWalkableMask) {
  const fs::path yaml = fs::path(LHMP_SOURCE_DIR) / "configs/atc/map.yaml";
  if (!fs::exists(fs::path(lhmp::io::dataDir()) / "atc/maps/atc-occu-black.png"))
    GTEST_SKIP() << "ATC mask not at the data location " << lhmp::io::dataDir();
  const OccupancyMap m = OccupancyMap::load(yaml.string());
  EXPECT_EQ(m.rows(), 1200);
  EXPECT_EQ(m.cols(), 2800);
  EXPECT_DOUBLE_EQ(m.originX(), -60.0);
  EXPECT_DOUBLE_EQ(m.originY(), -40.0);
  EXPECT_NEAR(m.maxX(), 80.0, 1e-9);
  EXPECT_NEAR(m.maxY(), 20.0, 1e-9);
  // The busiest 1 m cells of the 15:00 trajectories (x, y) lie in walkable space.
  for (auto [x, y] : {std::pair{12.0, -8.0}, {10.0, 0.0}, {-4.0, -11.0}, {-23.0, 1.0}})
    EXPECT_TRUE(m.isFree(x, y)) << x << ", " << y;
  EXPECT_FALSE(m.isFree(-59.0, -39.0));
  EXPECT_FALSE(m.isFree(79.0, 19.0));
  const OccupancyMap inf = m.inflated(0.3);
  EXPECT_LT(inf.freeCellCount(), m.freeCellCount());
  EXPECT_TRUE(inf.isFree(12.0, -8.0));
}
