#include "lhmp/occupancy/OccupancyMap.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "lhmp/io/ConfigBinding.hpp"
#include "lhmp/io/DataDir.hpp"
#include "lhmp/io/YamlUtil.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/Format.hpp"
#include "lhmp/mod/Validate.hpp"

namespace lhmp::occupancy {
namespace {

std::string num(double v) { return formatNumber(v); }

void require(bool ok, const std::string& key, double value, const std::string& rule) {
  if (!ok) throw InvalidArgument("occupancy map: " + key + " = " + num(value) + "; " + rule);
}

}  // namespace

const io::Fields<MapServerConfig>& MapServerConfig::fields() {
  using O = MapServerConfig;
  static const auto f =
      io::Fields<O>("")
          .field("image", &O::image, "the image: relative to this file or ${LHMP_DATA_DIR}/...")
          .required()
          .field("resolution", &O::resolution_m, "metres per pixel", Rule::positive())
          .required()
          .tuple("origin", {&O::origin_x_m, &O::origin_y_m, &O::origin_yaw_rad},
                 "map frame pose of the lower-left image corner [m, m, rad]", {"x", "y", "yaw"},
                 {Rule::finite(), Rule::finite(),
                  Rule::equalTo(0).because("rotated map_server maps are not supported")})
          .required()
          .choice("negate", &O::negate, "1: white = occupied",
                  io::Choices<bool>{{"0", false}, {"1", true}})
          .field("occupied_thresh", &O::occupied_thresh, "occupied if p > this",
                 Rule::openClosed(0, 1))
          .field("free_thresh", &O::free_thresh, "free if p < this; in [0, occupied_thresh)")
          .choice("mode", &O::mode, "map_server mode",
                  io::Choices<std::string>{{"trinary", "trinary"}});
  return f;
}

void MapServerConfig::validate() const {
  fields().check(*this);
  validate::require(
      std::isfinite(free_thresh) && free_thresh >= 0.0 && free_thresh < occupied_thresh,
      "free_thresh", free_thresh, "must be in [0, occupied_thresh)");
}

MapServerConfig loadMapServerYaml(const std::string& yaml_path) {
  {
    std::ifstream probe(yaml_path);
    if (!probe) throw IoError("cannot open occupancy map YAML '" + yaml_path + "'");
  }
  // Malformed or too deeply nested YAML becomes a ParseError with the line there.
  const YAML::Node root = io::loadYamlFile(yaml_path);
  if (!root.IsMap()) throw ParseError(yaml_path + ": expected a map_server YAML mapping");
  MapServerConfig c;
  io::ConfigMarks marks;
  MapServerConfig::fields().read(root, yaml_path, c, &marks);
  io::checkWithMarks([&] { c.validate(); }, yaml_path, marks);
  c.image = io::resolveConfigPath(c.image, std::filesystem::path(yaml_path).parent_path().string());
  return c;
}

namespace {

// A PNG's size from its header, before decoding: a 150 KB file claiming 30000 × 30000 pixels
// took 3.6 GB (other formats are left to OpenCV's own limit).
void checkImageSize(const std::string& yaml_path, const std::string& image) {
  std::ifstream in(image, std::ios::binary);
  unsigned char h[24] = {};
  in.read(reinterpret_cast<char*>(h), sizeof h);
  static const unsigned char kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  if (in.gcount() < 24 || std::memcmp(h, kPng, 8) != 0 || std::memcmp(h + 12, "IHDR", 4) != 0)
    return;
  const auto be32 = [](const unsigned char* p) {
    return (std::uint64_t{p[0]} << 24) | (std::uint64_t{p[1]} << 16) | (std::uint64_t{p[2]} << 8) |
           std::uint64_t{p[3]};
  };
  const std::uint64_t w = be32(h + 16), hh = be32(h + 20);
  if (w * hh > kMaxOccupancyPixels)
    throw IoError(yaml_path + ": image '" + image + "' is " + std::to_string(w) + " × " +
                  std::to_string(hh) + " pixels; at most " +
                  std::to_string(kMaxOccupancyPixels / 1000000) +
                  " million (coarsen the map: resolution in metres per pixel)");
}

}  // namespace

OccupancyMap OccupancyMap::load(const std::string& yaml_path) {
  const MapServerConfig c = loadMapServerYaml(yaml_path);
  std::error_code ec;
  if (!std::filesystem::exists(c.image, ec))
    throw IoError(yaml_path + ": image '" + c.image + "' does not exist");
  if (!std::filesystem::is_regular_file(c.image, ec))
    throw IoError(yaml_path + ": image '" + c.image + "' is not a regular file");
  checkImageSize(yaml_path, c.image);
  // map_server averages the colour channels; IMREAD_GRAYSCALE uses luminance weights, which
  // agree on grey and binary images (the ATC masks).
  cv::Mat grey;
  try {
    grey = cv::imread(c.image, cv::IMREAD_GRAYSCALE);
  } catch (const cv::Exception& e) {  // OpenCV's own limits and allocation failures
    throw IoError(yaml_path + ": image '" + c.image + "' cannot be read: " + e.err);
  }
  if (grey.empty())
    throw IoError(yaml_path + ": image '" + c.image + "' cannot be read as an image");
  OccupancyMap m = fromImage(grey, c);
  m.source_ = yaml_path;
  return m;
}

OccupancyMap OccupancyMap::fromImage(const cv::Mat& grey, const MapServerConfig& config) {
  config.validate();
  if (grey.empty() || grey.type() != CV_8UC1)
    throw InvalidArgument("occupancy map: image must be a non-empty 8-bit single-channel image");
  cv::Mat states(grey.rows, grey.cols, CV_8UC1);
  for (int r = 0; r < grey.rows; ++r) {
    const auto* in = grey.ptr<std::uint8_t>(r);
    auto* out = states.ptr<std::uint8_t>(r);
    for (int c = 0; c < grey.cols; ++c) {
      const double p = config.negate ? in[c] / 255.0 : (255.0 - in[c]) / 255.0;
      CellState s = CellState::kUnknown;
      if (p > config.occupied_thresh)
        s = CellState::kOccupied;
      else if (p < config.free_thresh)
        s = CellState::kFree;
      out[c] = static_cast<std::uint8_t>(s);
    }
  }
  return OccupancyMap(states, config.resolution_m, config.origin_x_m, config.origin_y_m);
}

OccupancyMap::OccupancyMap(cv::Mat states, double resolution_m, double origin_x_m,
                           double origin_y_m)
    : resolution_m_(resolution_m), origin_x_m_(origin_x_m), origin_y_m_(origin_y_m) {
  require(std::isfinite(resolution_m) && resolution_m > 0.0, "resolution", resolution_m,
          "must be > 0");
  require(std::isfinite(origin_x_m), "origin_x", origin_x_m, "must be finite");
  require(std::isfinite(origin_y_m), "origin_y", origin_y_m, "must be finite");
  if (states.empty() || states.type() != CV_8UC1)
    throw InvalidArgument("occupancy map: states must be a non-empty CV_8UC1 matrix");
  double mx = 0.0;
  cv::minMaxLoc(states, nullptr, &mx);
  if (mx > 2.0)
    throw InvalidArgument("occupancy map: cell state " + num(mx) +
                          " is not a CellState (0 free, 1 occupied, 2 unknown)");
  states_ = states.clone();
  computeFree();
}

void OccupancyMap::computeFree() {
  // Pad with one non-free cell all round so that the border counts as an obstacle.
  cv::Mat_<std::uint8_t> padded(rows() + 2, cols() + 2, std::uint8_t{0});
  for (int r = 0; r < rows(); ++r)
    for (int c = 0; c < cols(); ++c)
      padded(r + 1, c + 1) = states_(r, c) == static_cast<std::uint8_t>(CellState::kFree) ? 1 : 0;
  cv::Mat dist;
  cv::distanceTransform(padded, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  clearance_px_ = dist(cv::Rect(1, 1, cols(), rows())).clone();
  const float limit = static_cast<float>(inflation_m_ / resolution_m_);
  free_.create(rows(), cols());
  for (int r = 0; r < rows(); ++r)
    for (int c = 0; c < cols(); ++c) {
      const float d = clearance_px_(r, c);
      free_(r, c) = (d > 0.0f && d > limit) ? 255 : 0;
    }
}

bool OccupancyMap::isInside(double x_m, double y_m) const {
  return std::isfinite(x_m) && std::isfinite(y_m) && x_m >= origin_x_m_ && x_m < maxX() &&
         y_m >= origin_y_m_ && y_m < maxY();
}

std::optional<Cell> OccupancyMap::cellAt(double x_m, double y_m) const {
  if (!isInside(x_m, y_m)) return std::nullopt;
  int col = static_cast<int>(std::floor((x_m - origin_x_m_) / resolution_m_));
  int row_from_bottom = static_cast<int>(std::floor((y_m - origin_y_m_) / resolution_m_));
  col = std::min(std::max(col, 0), cols() - 1);
  row_from_bottom = std::min(std::max(row_from_bottom, 0), rows() - 1);
  return Cell{rows() - 1 - row_from_bottom, col};
}

cv::Point2d OccupancyMap::cellCenter(int row, int col) const {
  return {origin_x_m_ + (col + 0.5) * resolution_m_,
          origin_y_m_ + (rows() - row - 0.5) * resolution_m_};
}

bool OccupancyMap::isFreeCell(int row, int col) const {
  if (row < 0 || col < 0 || row >= rows() || col >= cols()) return false;
  return free_(row, col) != 0;
}

bool OccupancyMap::isFree(double x_m, double y_m) const {
  const auto cell = cellAt(x_m, y_m);
  return cell && free_(cell->row, cell->col) != 0;
}

std::optional<double> OccupancyMap::clearance(double x_m, double y_m) const {
  const auto cell = cellAt(x_m, y_m);
  if (!cell) return std::nullopt;
  return static_cast<double>(clearance_px_(cell->row, cell->col)) * resolution_m_;
}

OccupancyMap OccupancyMap::inflated(double radius_m) const {
  require(std::isfinite(radius_m) && radius_m >= 0.0, "robot_radius", radius_m, "must be >= 0");
  OccupancyMap m = *this;
  m.inflation_m_ = radius_m;
  m.free_ = cv::Mat_<std::uint8_t>();
  m.computeFree();
  return m;
}

std::size_t OccupancyMap::freeCellCount() const {
  return static_cast<std::size_t>(cv::countNonZero(free_));
}

}  // namespace lhmp::occupancy
