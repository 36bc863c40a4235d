#pragma once
// Occupancy grids in the ROS map_server convention: a YAML file (image, resolution, origin, negate,
// occupied_thresh, free_thresh) next to a greyscale image. Row 0 of the image is the top of the
// map, so cell (row, col) has its centre at
//     x = origin_x + (col + 0.5)·res,   y = origin_y + (rows − row − 0.5)·res.
// Cell classification (map_server "trinary" mode): p = (255 − v)/255 (or v/255 with negate: 1);
// occupied if p > occupied_thresh, free if p < free_thresh, unknown otherwise. Unknown cells are
// treated as not free. Everything outside the image is not free.

#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <string>

namespace lhmp::io {
template <class S>
class Fields;
}

namespace lhmp::occupancy {

/// The contents of a map_server YAML file. `image` is resolved relative to the YAML's folder by
/// loadMapServerYaml(); a leading `${LHMP_DATA_DIR}/` names the data location (docs/data.md).
struct MapServerConfig {
  std::string image;           ///< path of the image (resolved after loading)
  double resolution_m = 0.05;  ///< metres per pixel, > 0
  double origin_x_m = 0.0;     ///< map frame coordinates of the lower-left image corner
  double origin_y_m = 0.0;
  double origin_yaw_rad = 0.0;    ///< must be 0 (rotated maps are not supported)
  bool negate = false;            ///< true: white = occupied
  double occupied_thresh = 0.65;  ///< in (0, 1]
  double free_thresh = 0.196;     ///< in [0, occupied_thresh)
  std::string mode = "trinary";   ///< the only map_server mode supported
  /// Throws InvalidArgument "key = value; rule".
  void validate() const;
  /// The map_server keys (image, resolution, origin required), docs and rules.
  static const io::Fields<MapServerConfig>& fields();
};

/// Reads a map_server YAML. Keys: image, resolution, origin [x, y, yaw], negate (0/1),
/// occupied_thresh, free_thresh, mode (only "trinary"). Unknown keys are errors. Throws IoError if
/// the file cannot be read, ParseError / InvalidArgument naming the file and key otherwise.
MapServerConfig loadMapServerYaml(const std::string& yaml_path);

/// Cell grid index (row 0 at the top of the image).
struct Cell {
  int row = 0;
  int col = 0;
};

enum class CellState : std::uint8_t { kFree = 0, kOccupied = 1, kUnknown = 2 };

/// An occupancy grid with an optional robot-radius inflation. Immutable after construction; all
/// methods are const and thread-safe.
/// The most pixels an occupancy image may have (50 million: the ATC mask has 3.4 million);
/// a PNG's size is checked from its header before decoding.
inline constexpr std::uint64_t kMaxOccupancyPixels = 50000000;

class OccupancyMap {
 public:
  /// Loads the YAML and its image. Throws IoError (file missing / not an image, naming the file)
  /// or the errors of loadMapServerYaml().
  static OccupancyMap load(const std::string& yaml_path);

  /// Builds a map from an 8-bit single-channel image classified with the config's thresholds
  /// (config.image is ignored). Throws InvalidArgument on an empty or non-CV_8UC1 image.
  static OccupancyMap fromImage(const cv::Mat& grey, const MapServerConfig& config);

  /// Builds a map from cell states directly: CV_8UC1 with values CellState (0 free, 1 occupied,
  /// 2 unknown), row 0 at the top. Throws InvalidArgument on bad input.
  OccupancyMap(cv::Mat states, double resolution_m, double origin_x_m, double origin_y_m);

  int rows() const { return states_.rows; }
  int cols() const { return states_.cols; }
  double resolution() const { return resolution_m_; }
  double originX() const { return origin_x_m_; }
  double originY() const { return origin_y_m_; }
  double maxX() const { return origin_x_m_ + cols() * resolution_m_; }
  double maxY() const { return origin_y_m_ + rows() * resolution_m_; }
  /// Robot radius [m] the free test uses (0 unless made with inflated()).
  double inflationRadius() const { return inflation_m_; }

  /// True if (x, y) [m] lies on the image (half-open: [origin, max)).
  bool isInside(double x_m, double y_m) const;
  /// The cell holding (x, y), or std::nullopt outside the image.
  std::optional<Cell> cellAt(double x_m, double y_m) const;
  /// Centre of a cell in metres (no bounds check).
  cv::Point2d cellCenter(int row, int col) const;
  /// State of a cell before inflation. Requires a valid cell.
  CellState state(int row, int col) const { return static_cast<CellState>(states_(row, col)); }

  /// True if (x, y) is inside, its cell is free and (after inflated()) the robot disc fits: the
  /// distance from the cell's centre to the nearest non-free cell centre or to the image border
  /// exceeds the inflation radius.
  bool isFree(double x_m, double y_m) const;
  /// isFree() for a cell index; false outside.
  bool isFreeCell(int row, int col) const;

  /// Distance [m] from the cell of (x, y) to the nearest non-free cell (centre to centre) or to the
  /// image border; 0 on a non-free cell; std::nullopt outside.
  std::optional<double> clearance(double x_m, double y_m) const;

  /// A copy whose free test also requires clearance > radius_m (distance transform, exact
  /// Euclidean). radius_m = 0 gives the plain map. Throws InvalidArgument if radius_m < 0 or not
  /// finite.
  OccupancyMap inflated(double radius_m) const;

  /// The raw cell states (CV_8UC1 of CellState values).
  const cv::Mat_<std::uint8_t>& states() const { return states_; }
  /// The free test per cell after inflation (CV_8UC1, 255 = free, 0 = not), row 0 at the top.
  const cv::Mat_<std::uint8_t>& freeMask() const { return free_; }
  /// Number of cells passing the free test.
  std::size_t freeCellCount() const;

  /// Where the map came from (the YAML path, or "" when built in memory); used in messages.
  const std::string& source() const { return source_; }

 private:
  void computeFree();
  cv::Mat_<std::uint8_t> states_;
  cv::Mat_<std::uint8_t> free_;
  cv::Mat_<float> clearance_px_;  // distance in pixels to the nearest non-free cell / the border
  double resolution_m_ = 0.05;
  double origin_x_m_ = 0.0;
  double origin_y_m_ = 0.0;
  double inflation_m_ = 0.0;
  std::string source_;
};

}  // namespace lhmp::occupancy
