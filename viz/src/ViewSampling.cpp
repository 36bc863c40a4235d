// The map on the `lhmp view` page's grid (HtmlView.hpp): where the map answers, the frames of the
// time slider and their clock labels, the cells sampled and quantised, and the walls.

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "ViewDetail.hpp"
#include "lhmp/io/TextFile.hpp"
#include "lhmp/mod/Angles.hpp"
#include "lhmp/mod/DiscreteMap.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/MapSequence.hpp"
#include "lhmp/nemo/NemoMap.hpp"
#include "lhmp/stef/StefMap.hpp"

namespace lhmp::viz {
namespace detail {

// Where the map can answer, or nothing (a map without an extent of its own).
std::optional<WorldBox> mapExtent(const MapOfDynamics& map) {
  WorldBox b{INFINITY, -INFINITY, INFINITY, -INFINITY};
  auto grow = [&](double x0, double x1, double y0, double y1) {
    b.x_min = std::min(b.x_min, x0), b.x_max = std::max(b.x_max, x1);
    b.y_min = std::min(b.y_min, y0), b.y_max = std::max(b.y_max, y1);
  };
  if (const auto* d = dynamic_cast<const DiscreteMap*>(&map)) {
    const double r = d->options().radius_m;
    for (std::size_t i = 0; i < d->locations().size(); ++i)
      if (d->mixtureAt(i)) {
        const auto& l = d->locations()[i];
        grow(l.x_m - r, l.x_m + r, l.y_m - r, l.y_m + r);
      }
  } else if (const auto* s = dynamic_cast<const MapSequence*>(&map)) {
    for (const auto& e : s->entries())
      if (const auto eb = mapExtent(*e.map)) grow(eb->x_min, eb->x_max, eb->y_min, eb->y_max);
  } else if (const auto* n = dynamic_cast<const nemo::NemoMap*>(&map)) {
    const auto& nz = n->model().normalization;
    grow(nz.x_min, nz.x_max, nz.y_min, nz.y_max);
  } else if (const auto* st = dynamic_cast<const stef::StefMap*>(&map)) {
    for (const auto& c : st->cells()) grow(c.x_m - 1, c.x_m + 1, c.y_m - 1, c.y_m + 1);
  }
  if (!(b.x_min < b.x_max && b.y_min < b.y_max)) return std::nullopt;
  return b;
}

bool dayPeriodic(const MapOfDynamics& map) {
  if (const auto* n = dynamic_cast<const nemo::NemoMap*>(&map))
    return n->model().normalization.time_mode == nemo::TimeMode::kDay;
  if (const auto* s = dynamic_cast<const MapSequence*>(&map))
    return s->timeBase() == TimeBase::kHourOfDay;
  return false;
}

double localSecondsOfDay(double t_s, double off_h) {
  double l = std::fmod(t_s + 3600.0 * off_h, 86400.0);
  if (l < 0) l += 86400.0;
  return l;
}

// Candidate cells: inside the occupancy's free space (any of 3 × 3 points of the cell free) or
// everywhere without one.
std::vector<std::uint32_t> candidateCells(const Grid& g, const occupancy::OccupancyMap* occ) {
  std::vector<std::uint32_t> out;
  for (int iy = 0; iy < g.ny; ++iy)
    for (int ix = 0; ix < g.nx; ++ix) {
      bool keep = occ == nullptr;
      for (int k = 0; k < 9 && !keep; ++k)
        keep = occ->isFree(g.x0 + (ix + (k % 3 + 0.5) / 3.0) * g.step,
                           g.y0 + (iy + (k / 3 + 0.5) / 3.0) * g.step);
      if (keep) out.push_back(static_cast<std::uint32_t>(iy * g.nx + ix));
    }
  return out;
}

// Heading-only maps: 8 heading bins as pseudo-components (weight = probability of the bin,
// speed 0), as `lhmp render` draws them.
std::optional<Mixture> headingBins(const MapOfDynamics& map, double x, double y, double t) {
  std::vector<MixtureComponent> bins;
  for (int k = 0; k < 8; ++k) {
    const auto ll = map.logLikelihood(x, y, t, Velocity{1.0, k * kPi / 4});
    if (!ll) return std::nullopt;
    MixtureComponent c;
    c.weight = std::max(1e-9, std::exp(*ll) * kTwoPi / 8);
    c.mean << 0.0, k * kPi / 4;
    c.covariance << 1e-4, 0, 0, (kPi / 8) * (kPi / 8);
    bins.push_back(c);
  }
  return Mixture(std::move(bins));
}

std::vector<std::optional<Mixture>> mixturesAt(const MapOfDynamics& map, const Grid& g,
                                               const std::vector<std::uint32_t>& cells, double t) {
  if (!map.hasMixtures()) {
    std::vector<std::optional<Mixture>> out;
    out.reserve(cells.size());
    for (auto c : cells)
      out.push_back(
          headingBins(map, g.cx(static_cast<int>(c % g.nx)), g.cy(static_cast<int>(c / g.nx)), t));
    return out;
  }
  std::vector<QueryPoint> pts;
  pts.reserve(cells.size());
  for (auto c : cells)
    pts.push_back({g.cx(static_cast<int>(c % g.nx)), g.cy(static_cast<int>(c / g.nx)), t});
  return map.queryBatch(pts);
}

// The dominant (heaviest) component's mean heading, or nothing.
std::optional<double> dominantHeading(const std::optional<Mixture>& m) {
  if (!m) return std::nullopt;
  const MixtureComponent* best = nullptr;
  for (const auto& c : m->components())
    if (!best || c.weight > best->weight) best = &c;
  return best->mean(1);
}

std::string wallsPng(const occupancy::OccupancyMap& occ, const WorldBox& w, int& width,
                     int& height) {
  const double res =
      std::max(occ.resolution(), std::max(w.x_max - w.x_min, w.y_max - w.y_min) / 2400.0);
  width = std::max(1, static_cast<int>(std::ceil((w.x_max - w.x_min) / res)));
  height = std::max(1, static_cast<int>(std::ceil((w.y_max - w.y_min) / res)));
  cv::Mat img(height, width, CV_8UC4, cv::Scalar(0, 0, 0, 0));
  for (int r = 0; r < height; ++r)
    for (int c = 0; c < width; ++c) {
      const double x = w.x_min + (c + 0.5) * res, y = w.y_max - (r + 0.5) * res;
      const auto cell = occ.cellAt(x, y);
      auto& px = img.at<cv::Vec4b>(r, c);
      if (!cell) {
        px = cv::Vec4b(200, 200, 200, 150);
        continue;
      }
      const auto s = occ.state(cell->row, cell->col);
      if (s == occupancy::CellState::kOccupied)
        px = cv::Vec4b(125, 125, 125, 255);
      else if (s == occupancy::CellState::kUnknown)
        px = cv::Vec4b(200, 200, 200, 150);
    }
  std::vector<std::uint8_t> bytes;
  if (!cv::imencode(".png", img, bytes))
    throw IoError("lhmp view: PNG encoding of the walls failed");
  return "data:image/png;base64," + base64(bytes);
}

}  // namespace detail

using namespace detail;

std::string clockLabel(double t_s, double utc_offset_h) {
  const double l = localSecondsOfDay(t_s, utc_offset_h);
  const long minutes = static_cast<long>(std::floor(l / 60.0 + 1e-6)) % 1440;
  std::ostringstream s;
  s << std::setw(2) << std::setfill('0') << minutes / 60 << ":" << std::setw(2) << minutes % 60;
  return s.str();
}

double viewUtcOffsetHours(const MapOfDynamics& map, std::optional<double> utc_offset_h) {
  if (utc_offset_h) {
    if (!std::isfinite(*utc_offset_h) || std::abs(*utc_offset_h) > 24)
      throw InvalidArgument("--utc-offset-h = " + io::formatDouble(*utc_offset_h) +
                            "; must be in [-24, 24]");
    return *utc_offset_h;
  }
  if (const auto* n = dynamic_cast<const nemo::NemoMap*>(&map))
    if (n->model().normalization.time_mode == nemo::TimeMode::kDay)
      return n->model().normalization.utc_offset_s / 3600.0;
  if (const auto* s = dynamic_cast<const MapSequence*>(&map))
    if (s->timeBase() == TimeBase::kHourOfDay) return s->utcOffsetHours();
  return 0.0;
}

std::vector<ViewFrame> viewFrames(const MapOfDynamics& map, std::optional<double> utc_offset_h) {
  const double off = viewUtcOffsetHours(map, utc_offset_h);
  std::vector<ViewFrame> out;
  auto hourly = [&] {
    for (int h = 0; h < 24; ++h) {
      double t = std::fmod(3600.0 * (h - off), 86400.0);
      if (t < 0) t += 86400.0;
      out.push_back({t, clockLabel(t, off), map.coversTime(t)});
    }
  };
  if (const auto* n = dynamic_cast<const nemo::NemoMap*>(&map)) {
    const auto& nz = n->model().normalization;
    if (nz.time_mode == nemo::TimeMode::kDay) {
      hourly();
    } else if (nz.time_mode == nemo::TimeMode::kLinear && nz.t_max > nz.t_min) {
      const bool days = nz.t_max - nz.t_min > 86400.0;
      for (int i = 0; i < 24; ++i) {
        const double t = nz.t_min + (i + 0.5) / 24.0 * (nz.t_max - nz.t_min);
        std::string label = clockLabel(t, off);
        if (days)
          label = "day " + std::to_string(static_cast<long>((t - nz.t_min) / 86400.0) + 1) + " " +
                  label;
        out.push_back({t, label, true});
      }
    }
  } else if (const auto* s = dynamic_cast<const MapSequence*>(&map)) {
    if (s->timeBase() == TimeBase::kHourOfDay) {
      hourly();
    } else {
      for (const auto& e : s->entries()) {
        const double t = 0.5 * (e.start + e.end);
        out.push_back({t, clockLabel(e.start, off), true});
      }
    }
  }
  if (out.empty()) out.push_back({0.0, "static", true});
  return out;
}

std::vector<std::uint8_t> quantiseMixture(const Mixture& m) {
  std::vector<const MixtureComponent*> c;
  for (const auto& k : m.components()) c.push_back(&k);
  std::stable_sort(c.begin(), c.end(), [](const MixtureComponent* a, const MixtureComponent* b) {
    return a->weight > b->weight;
  });
  std::vector<std::uint8_t> out(kCellBytes, 0);
  for (std::size_t k = 0; k < c.size() && k < static_cast<std::size_t>(kTopComponents); ++k) {
    std::uint8_t* p = out.data() + k * kBytesPerComponent;
    p[0] = std::max<std::uint8_t>(1, q8(c[k]->weight * 255.0));  // 0 means "no component"
    p[1] = q8(c[k]->mean(0) / 0.02);
    double h = std::fmod(c[k]->mean(1), kTwoPi);
    if (h < 0) h += kTwoPi;
    p[2] = static_cast<std::uint8_t>(std::lround(h / kTwoPi * 256.0) % 256);
    p[3] = q8(std::sqrt(std::max(0.0, c[k]->covariance(0, 0))) / 0.01);
    p[4] = q8(std::sqrt(std::max(0.0, c[k]->covariance(1, 1))) / kPi * 255.0);
  }
  return out;
}

}  // namespace lhmp::viz
