#pragma once
// Internals of the `lhmp view` page writer (HtmlView.hpp) shared by its files: the page's byte
// encodings, the cell grid, the map sampled on it (ViewSampling.cpp) and the layers read from the
// other commands' files (ViewLayers.cpp).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "lhmp/viz/HtmlView.hpp"

namespace lhmp::viz::detail {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr int kTopComponents = 3;
constexpr int kBytesPerComponent = 5;
constexpr int kCellBytes = kTopComponents * kBytesPerComponent;

// ---- encodings (HtmlView.cpp) -----------------------------------------------------------------

std::string base64(const std::uint8_t* p, std::size_t n);
inline std::string base64(const std::vector<std::uint8_t>& v) { return base64(v.data(), v.size()); }

inline std::uint8_t q8(double v) {
  if (!std::isfinite(v)) return 0;
  return static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
}

inline double round2(double v) { return std::round(v * 100.0) / 100.0; }

// ---- the map on the grid (ViewSampling.cpp) ---------------------------------------------------

struct WorldBox {
  double x_min, x_max, y_min, y_max;
};

struct Grid {
  double x0 = 0, y0 = 0, step = 1;
  int nx = 0, ny = 0;
  double cx(int ix) const { return x0 + (ix + 0.5) * step; }
  double cy(int iy) const { return y0 + (iy + 0.5) * step; }
};

// Where the map can answer, or nothing (a map without an extent of its own).
std::optional<WorldBox> mapExtent(const MapOfDynamics& map);
bool dayPeriodic(const MapOfDynamics& map);
double localSecondsOfDay(double t_s, double off_h);
// Candidate cells: inside the occupancy's free space (any of 3 × 3 points of the cell free) or
// everywhere without one.
std::vector<std::uint32_t> candidateCells(const Grid& g, const occupancy::OccupancyMap* occ);
// Heading-only maps: 8 heading bins as pseudo-components (weight = probability of the bin,
// speed 0), as `lhmp render` draws them.
std::optional<Mixture> headingBins(const MapOfDynamics& map, double x, double y, double t);
std::vector<std::optional<Mixture>> mixturesAt(const MapOfDynamics& map, const Grid& g,
                                               const std::vector<std::uint32_t>& cells, double t);
// The dominant (heaviest) component's mean heading, or nothing.
std::optional<double> dominantHeading(const std::optional<Mixture>& m);
// The walls of the occupancy map over the world box as a PNG data URI (width × height pixels).
std::string wallsPng(const occupancy::OccupancyMap& occ, const WorldBox& w, int& width,
                     int& height);

// ---- layers (ViewLayers.cpp) ------------------------------------------------------------------

// The NLL heat layer of an lhmp eval-nll --per-sample CSV on the grid.
json nllLayer(const std::string& path, const Grid& g, ViewSummary& s);
// The prediction fans of an lhmp predict --csv file, with the truth from the recordings.
json predictionsLayer(const std::string& path, const std::vector<Trajectory>* truth,
                      const std::vector<ViewFrame>& frames, bool periodic, double off_h,
                      std::size_t max_points, ViewSummary& s);
// The paths of lhmp plan --csv files (and their JSON summaries beside them), with the segments
// against the dominant flow per frame.
json plansLayer(const std::vector<std::string>& paths, const MapOfDynamics& map,
                const std::vector<ViewFrame>& frames);

}  // namespace lhmp::viz::detail
