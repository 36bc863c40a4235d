// lhmp render: pictures of a map of dynamics — the flow field (per cell the heaviest mixture
// component in full colour, the others paler and only from --others-min-weight; length ∝ mean
// speed, colour = heading) at one or several times, and the NLL heat map of test data.

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "Commands.hpp"
#include "CommonOptions.hpp"
#include "lhmp/eval/Nll.hpp"
#include "lhmp/io/TextFile.hpp"
#include "lhmp/mod/Angles.hpp"
#include "lhmp/mod/DiscreteMap.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/MapSequence.hpp"
#include "lhmp/nemo/NemoMap.hpp"
#include "lhmp/occupancy/OccupancyMap.hpp"
#include "lhmp/viz/Canvas.hpp"
#include "lhmp/viz/FlowField.hpp"

namespace lhmp::app {
namespace {

struct RenderArgs {
  MapArgs map;
  DataArgs data;
  RunArgs run;
  std::string occupancy;
  double time_s = NAN;
  std::vector<double> times;
  std::string png;
  bool nll = false;
  bool intensity = false;
  double step_m = 0.0;  // 0 = map locations for discrete maps, 1 m otherwise
  double min_weight = 0.05;
  double others_min_weight = viz::kDefaultOthersMinWeight;
  double px_per_m = 10.0;
  double arrow_m_per_mps = 1.0;
  double utc_offset_h = NAN;
  std::string title;
};

const DiscreteMap* discreteAt(const MapOfDynamics& map, double t) {
  if (const auto* d = dynamic_cast<const DiscreteMap*>(&map)) return d;
  if (const auto* s = dynamic_cast<const MapSequence*>(&map))
    return dynamic_cast<const DiscreteMap*>(s->entries()[s->resolve(t).index].map.get());
  return nullptr;
}

std::string timeLabel(double t, double utc_offset_h) {
  std::ostringstream s;
  s << "t = " << std::fixed << std::setprecision(0) << t;
  if (!std::isnan(utc_offset_h)) {
    double local = std::fmod(t + 3600.0 * utc_offset_h, 86400.0);
    if (local < 0) local += 86400.0;
    const int h = static_cast<int>(local / 3600), m = static_cast<int>(std::fmod(local, 3600) / 60);
    s << " (" << std::setw(2) << std::setfill('0') << h << ":" << std::setw(2) << m << " UTC"
      << (utc_offset_h >= 0 ? "+" : "") << std::setprecision(0) << utc_offset_h << ")";
  }
  return s.str();
}

viz::Color blend(viz::Color c, viz::Color bg, double alpha) {
  auto mix = [&](std::uint8_t a, std::uint8_t b) {
    return static_cast<std::uint8_t>(std::lround(alpha * a + (1 - alpha) * b));
  };
  return {mix(c.r, bg.r), mix(c.g, bg.g), mix(c.b, bg.b)};
}

viz::WorldRect worldOf(const RenderArgs& a, const occupancy::OccupancyMap* occ,
                       const DiscreteMap* d, const MapOfDynamics& map) {
  if (!a.data.bounds.empty()) {
    if (a.data.bounds.size() != 4) throw InvalidArgument("--bounds takes XMIN XMAX YMIN YMAX");
    viz::WorldRect w{a.data.bounds[0], a.data.bounds[1], a.data.bounds[2], a.data.bounds[3]};
    w.validate();
    return w;
  }
  if (occ) return {occ->originX(), occ->maxX(), occ->originY(), occ->maxY()};
  if (d && d->validLocationCount() > 0) {
    viz::WorldRect w{INFINITY, -INFINITY, INFINITY, -INFINITY};
    for (std::size_t i = 0; i < d->locations().size(); ++i) {
      if (!d->mixtureAt(i)) continue;
      w.x_min = std::min(w.x_min, d->locations()[i].x_m - 1);
      w.x_max = std::max(w.x_max, d->locations()[i].x_m + 1);
      w.y_min = std::min(w.y_min, d->locations()[i].y_m - 1);
      w.y_max = std::max(w.y_max, d->locations()[i].y_m + 1);
    }
    return w;
  }
  // A NeMo model knows the area it was trained on: its normalisation bounds.
  if (const auto* n = dynamic_cast<const nemo::NemoMap*>(&map)) {
    const auto& nz = n->model().normalization;
    viz::WorldRect w{nz.x_min, nz.x_max, nz.y_min, nz.y_max};
    w.validate();
    return w;
  }
  throw InvalidArgument("render: give --bounds XMIN XMAX YMIN YMAX (or --occupancy) for this map");
}

// A canvas over w with the occupancy drawn in; heat maps ask for room on the right for their key.
viz::Canvas makeCanvas(const viz::WorldRect& w, const occupancy::OccupancyMap* occ, double px,
                       int margin_right_px = viz::CanvasOptions{}.margin_right_px) {
  viz::CanvasOptions o;
  o.px_per_m = px;
  o.margin_right_px = margin_right_px;
  o.margin_top_px = 46;
  viz::Canvas c(w, o);
  if (occ) c.drawOccupancy(*occ, viz::Color::white(), viz::Color::grey(150), viz::Color::grey(225));
  return c;
}

// The cell's arrows (viz::cellArrows): the heaviest component in its heading's full colour (2 px
// where cells lie at least 14 px apart, else 1 px so that dense maps stay readable), the others
// 1 px and paler, drawn first so the heaviest lies on top. A lone arrow is centred on the point;
// several start from it, so opposite directions do not hide each other.
std::size_t drawComponents(viz::Canvas& c, const std::vector<MixtureComponent>& comps, double x,
                           double y, const RenderArgs& a, int bold_px, bool by_speed = true) {
  const auto arrows = viz::cellArrows(comps, a.min_weight, a.others_min_weight);
  const bool centred = by_speed && arrows.size() == 1;
  for (auto it = arrows.rbegin(); it != arrows.rend(); ++it) {
    const double len =
        by_speed ? std::max(0.05, it->speed_mps * a.arrow_m_per_mps) : 0.5 * a.arrow_m_per_mps;
    const double th = it->heading_rad;
    const auto col = it->dominant ? viz::headingColor(th)
                                  : blend(viz::headingColor(th), viz::Color::white(), 0.6);
    const double x0 = centred ? x - 0.5 * len * std::cos(th) : x;
    const double y0 = centred ? y - 0.5 * len * std::sin(th) : y;
    c.arrow(x0, y0, th, len, col, it->dominant ? bold_px : 1, 0.35);
  }
  return arrows.size();
}

// Typical distance [m] between a discrete map's neighbouring locations: the median, over up to 256
// locations spread over the list, of the distance to the nearest other one within 3 radii.
double locationSpacing(const DiscreteMap& d) {
  std::vector<double> nearest;
  const auto& locs = d.locations();
  const std::size_t stride = std::max<std::size_t>(1, locs.size() / 256);
  for (std::size_t i = 0; i < locs.size(); i += stride) {
    double best = INFINITY;
    for (const std::size_t j :
         d.locationsWithin(locs[i].x_m, locs[i].y_m, 3.0 * d.options().radius_m))
      if (j != i) {
        const double r = std::hypot(locs[j].x_m - locs[i].x_m, locs[j].y_m - locs[i].y_m);
        if (r > 0.0) best = std::min(best, r);
      }
    if (std::isfinite(best)) nearest.push_back(best);
  }
  if (nearest.empty()) return d.options().radius_m;
  std::nth_element(nearest.begin(), nearest.begin() + nearest.size() / 2, nearest.end());
  return nearest[nearest.size() / 2];
}

std::size_t drawFlow(viz::Canvas& c, const MapOfDynamics& map, double t, const RenderArgs& a,
                     const occupancy::OccupancyMap* occ) {
  std::size_t arrows = 0;
  const auto* d = discreteAt(map, t);
  const auto& w = c.world();
  const bool own_locations = d && a.step_m <= 0.0;
  const double spacing_m = own_locations ? locationSpacing(*d) : (a.step_m > 0.0 ? a.step_m : 1.0);
  const int bold_px = spacing_m * c.options().px_per_m >= 14.0 ? 2 : 1;
  auto at = [&](double x, double y) {
    if (map.hasMixtures()) {
      const auto m = map.query(x, y, t);
      if (m) arrows += drawComponents(c, m->components(), x, y, a, bold_px);
      return;
    }
    // Heading-only map (STeF): each of 8 heading bins a component weighing its probability.
    std::vector<MixtureComponent> bins;
    for (int k = 0; k < 8; ++k) {
      const auto ll = map.logLikelihood(x, y, t, Velocity{1.0, k * kPi / 4});
      if (!ll) return;
      MixtureComponent mc;
      mc.weight = std::exp(*ll) * kTwoPi / 8;
      mc.mean << 1.0, k * kPi / 4;
      bins.push_back(mc);
    }
    arrows += drawComponents(c, bins, x, y, a, bold_px, /*by_speed=*/false);
  };
  if (own_locations) {
    for (std::size_t i = 0; i < d->locations().size(); ++i) {
      const auto& l = d->locations()[i];
      if (!d->mixtureAt(i) || l.x_m < w.x_min || l.x_m > w.x_max || l.y_m < w.y_min ||
          l.y_m > w.y_max)
        continue;
      arrows += drawComponents(c, d->mixtureAt(i)->components(), l.x_m, l.y_m, a, bold_px);
    }
    return arrows;
  }
  const double step = a.step_m > 0.0 ? a.step_m : 1.0;
  for (double y = w.y_min + 0.5 * step; y < w.y_max; y += step)
    for (double x = w.x_min + 0.5 * step; x < w.x_max; x += step) {
      if (occ && !occ->isFree(x, y)) continue;
      at(x, y);
    }
  return arrows;
}

// Colour bar on the right edge of the plot for [lo, hi].
void colourBar(cv::Mat& img, int x0, int y0, int h, double lo, double hi,
               const std::string& label) {
  cv::Mat ramp(h, 1, CV_8UC1);
  for (int r = 0; r < h; ++r)
    ramp.at<std::uint8_t>(r, 0) = static_cast<std::uint8_t>(255 - 255 * r / std::max(1, h - 1));
  cv::Mat coloured;
  cv::applyColorMap(ramp, coloured, cv::COLORMAP_VIRIDIS);
  cv::resize(coloured, coloured, cv::Size(16, h), 0, 0, cv::INTER_NEAREST);
  coloured.copyTo(img(cv::Rect(x0, y0, 16, h)));
  cv::rectangle(img, cv::Rect(x0, y0, 16, h), cv::Scalar(0, 0, 0));
  for (int k = 0; k <= 4; ++k) {
    const double v = hi - (hi - lo) * k / 4.0;
    std::ostringstream s;
    s << std::fixed << std::setprecision(1) << v;
    cv::putText(img, s.str(), cv::Point(x0 + 20, y0 + 4 + (h - 1) * k / 4),
                cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  cv::putText(img, label, cv::Point(x0 - 10, y0 - 8), cv::FONT_HERSHEY_SIMPLEX, 0.45,
              cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
}

// Fills grid cell (ix, iy) of `step` metres from w's lower-left corner with the viridis colour of
// v ∈ [0, 1] (clamped).
void fillCell(viz::Canvas& c, const viz::WorldRect& w, double step, int ix, int iy, double v) {
  cv::Mat px(1, 1, CV_8UC1,
             cv::Scalar(static_cast<int>(std::lround(255 * std::clamp(v, 0.0, 1.0)))));
  cv::Mat col;
  cv::applyColorMap(px, col, cv::COLORMAP_VIRIDIS);
  const auto bgr = col.at<cv::Vec3b>(0, 0);
  const auto p0 = c.toPixel(w.x_min + ix * step, w.y_min + (iy + 1) * step);
  const auto p1 = c.toPixel(w.x_min + (ix + 1) * step, w.y_min + iy * step);
  cv::rectangle(c.image(), cv::Point(static_cast<int>(p0.x), static_cast<int>(p0.y)),
                cv::Point(static_cast<int>(p1.x) - 1, static_cast<int>(p1.y) - 1),
                cv::Scalar(bgr[0], bgr[1], bgr[2]), cv::FILLED);
}

// The cells of a heat map over w: counted in double (a far-away location or a tiny step must not
// overflow an int), at most 5e7 cells. Throws InvalidArgument naming --step and the real size.
std::pair<int, int> heatMapGrid(const char* what, const viz::WorldRect& w, double step) {
  const double nx = std::ceil((w.x_max - w.x_min) / step);
  const double ny = std::ceil((w.y_max - w.y_min) / step);
  if (!(nx >= 1 && ny >= 1 && nx * ny <= 5e7))
    throw InvalidArgument("render " + std::string(what) + ": --step = " + io::formatDouble(step) +
                          " over x " + io::formatDouble(w.x_min) + " .. " +
                          io::formatDouble(w.x_max) + ", y " + io::formatDouble(w.y_min) + " .. " +
                          io::formatDouble(w.y_max) + " m gives a grid of " + io::formatDouble(nx) +
                          " x " + io::formatDouble(ny) +
                          " cells; at most 5e7: choose a larger --step or smaller --bounds");
  return {static_cast<int>(nx), static_cast<int>(ny)};
}

void renderNll(const RenderArgs& a, const MapOfDynamics& map, const occupancy::OccupancyMap* occ) {
  Dataset data = a.data.load();
  if (data.samples.empty()) throw InvalidArgument("render --nll: no samples left to score");
  const auto scores = eval::scoreSamples(map, data.samples, a.run.threads);
  const auto summary = eval::summarise(scores);
  const viz::WorldRect w = worldOf(a, occ, discreteAt(map, data.samples.front().t_s), map);
  const double step = a.step_m > 0.0 ? a.step_m : 1.0;
  const auto [nx, ny] = heatMapGrid("--nll", w, step);
  std::vector<double> sum(static_cast<std::size_t>(nx) * ny, 0.0);
  std::vector<int> cnt(sum.size(), 0);
  for (std::size_t i = 0; i < scores.size(); ++i) {
    const auto& s = data.samples[i];
    const int ix = static_cast<int>(std::floor((s.x_m - w.x_min) / step));
    const int iy = static_cast<int>(std::floor((s.y_m - w.y_min) / step));
    if (ix < 0 || iy < 0 || ix >= nx || iy >= ny) continue;
    sum[iy * nx + ix] += scores[i].nll;
    ++cnt[iy * nx + ix];
  }
  std::vector<double> means;
  for (std::size_t k = 0; k < sum.size(); ++k)
    if (cnt[k]) means.push_back(sum[k] / cnt[k]);
  std::sort(means.begin(), means.end());
  const double lo = means[means.size() * 5 / 100],
               hi = means[std::min(means.size() - 1, means.size() * 95 / 100)];
  viz::Canvas c = makeCanvas(w, occ, a.px_per_m, 90);
  for (int iy = 0; iy < ny; ++iy)
    for (int ix = 0; ix < nx; ++ix) {
      const int k = iy * nx + ix;
      if (!cnt[k]) continue;
      fillCell(c, w, step, ix, iy, (sum[k] / cnt[k] - lo) / std::max(1e-9, hi - lo));
    }
  std::ostringstream t;
  t << (a.title.empty() ? "NLL per " + io::formatDouble(step) + " m cell" : a.title)
    << " - n = " << summary.n << ", mean " << std::fixed << std::setprecision(3)
    << summary.nll_mean;
  c.title(t.str());
  c.axes();
  const auto tl = c.toPixel(w.x_max, w.y_max);
  colourBar(c.image(), static_cast<int>(tl.x) + 18, static_cast<int>(tl.y) + 20,
            std::max(40, static_cast<int>(c.toPixel(w.x_max, w.y_min).y - tl.y) - 40), lo, hi,
            "NLL");
  c.savePng(a.png);
  std::cout << "NLL heat map of " << summary.n << " samples (mean " << summary.nll_mean << ") -> "
            << a.png << "\n";
}

// Heat map of the map's intensity() at one time (a CLiFF-map's motion ratio p, a NeMo map's
// coverage) on cells of --step; cells where the map has none stay blank.
void renderIntensity(const RenderArgs& a, const MapOfDynamics& map,
                     const occupancy::OccupancyMap* occ, double t) {
  const viz::WorldRect w = worldOf(a, occ, discreteAt(map, t), map);
  const double step = a.step_m > 0.0 ? a.step_m : 1.0;
  const auto [nx, ny] = heatMapGrid("--intensity", w, step);
  viz::Canvas c = makeCanvas(w, occ, a.px_per_m, 90);
  std::size_t answered = 0;
  for (int iy = 0; iy < ny; ++iy)
    for (int ix = 0; ix < nx; ++ix) {
      const double x = w.x_min + (ix + 0.5) * step, y = w.y_min + (iy + 0.5) * step;
      const auto v = map.intensity(x, y, t);
      if (!v || !std::isfinite(*v)) continue;
      ++answered;
      fillCell(c, w, step, ix, iy, *v);
    }
  if (answered == 0)
    throw InvalidArgument("render --intensity: the " + map.typeName() +
                          " map has no intensity here (a NeMo model needs its coverage: train it "
                          "with this version of lhmp train)");
  c.title((a.title.empty() ? "Intensity (motion ratio / coverage)" : a.title) + ", " +
          timeLabel(t, a.utc_offset_h));
  c.axes();
  const auto tl = c.toPixel(w.x_max, w.y_max);
  colourBar(c.image(), static_cast<int>(tl.x) + 18, static_cast<int>(tl.y) + 20,
            std::max(40, static_cast<int>(c.toPixel(w.x_max, w.y_min).y - tl.y) - 40), 0.0, 1.0,
            "intensity");
  c.savePng(a.png);
  std::cout << "intensity heat map: " << answered << " cells -> " << a.png << "\n";
}

void run(const RenderArgs& a) {
  if (a.png.empty()) throw InvalidArgument("--png is required");
  if (!(a.min_weight >= 0.0 && a.min_weight <= 1.0))
    throw InvalidArgument("--min-weight = " + io::formatDouble(a.min_weight) +
                          "; must be in [0, 1]");
  if (!(a.px_per_m > 0.0 && a.px_per_m <= 200.0))
    throw InvalidArgument("--px-per-m = " + io::formatDouble(a.px_per_m) + "; must be in (0, 200]");
  if (!(a.step_m >= 0.0)) throw InvalidArgument("--step must be >= 0");
  const auto map = a.map.load();
  std::optional<occupancy::OccupancyMap> occ;
  if (!a.occupancy.empty()) occ = occupancy::OccupancyMap::load(a.occupancy);
  const occupancy::OccupancyMap* occp = occ ? &*occ : nullptr;
  if (a.nll && a.intensity)
    throw InvalidArgument("--intensity and --nll draw different pictures; give one");
  if (a.nll) {
    if (a.data.files.empty()) throw InvalidArgument("--nll needs --data");
    renderNll(a, *map, occp);
    return;
  }
  if (a.intensity) {
    // One picture at one time (--times drew t = 0 without a word).
    if (!a.times.empty())
      throw InvalidArgument("--intensity draws the map at one time: give --time, not --times");
    renderIntensity(a, *map, occp, std::isnan(a.time_s) ? 0.0 : a.time_s);
    return;
  }
  std::vector<double> times = a.times;
  if (!std::isnan(a.time_s)) times.insert(times.begin(), a.time_s);
  const bool static_only = times.empty();
  if (times.empty()) times.push_back(0.0);
  for (double t : times)
    if (!std::isfinite(t)) throw InvalidArgument("--time/--times must be finite");
  // At most 48 panels side by side, and 1e6 arrow cells each (a --step of 1e-9 ran for ever;
  // 300 times made a 300000 px wide picture).
  if (times.size() > 48)
    throw InvalidArgument("--times: " + std::to_string(times.size()) +
                          " panels; at most 48 in one picture");
  const viz::WorldRect w = worldOf(a, occp, discreteAt(*map, times.front()), *map);
  if (a.step_m > 0.0) {
    const double nx = std::ceil((w.x_max - w.x_min) / a.step_m);
    const double ny = std::ceil((w.y_max - w.y_min) / a.step_m);
    if (!(nx * ny <= 1e6))
      throw InvalidArgument("render: --step = " + io::formatDouble(a.step_m) + " over x " +
                            io::formatDouble(w.x_min) + " .. " + io::formatDouble(w.x_max) +
                            ", y " + io::formatDouble(w.y_min) + " .. " +
                            io::formatDouble(w.y_max) + " m gives " + io::formatDouble(nx * ny) +
                            " arrow cells; at most 1e6 for the flow field: choose a larger --step "
                            "or smaller --bounds");
  }
  std::vector<cv::Mat> panels;
  std::size_t arrows = 0;
  for (double t : times) {
    auto c = makeCanvas(w, occp, a.px_per_m);
    arrows += drawFlow(c, *map, t, a, occp);
    c.title((a.title.empty() ? "Flow field" : a.title) +
            (static_only ? std::string() : ", " + timeLabel(t, a.utc_offset_h)));
    c.axes();
    c.legend(viz::flowLegend(a.min_weight, a.others_min_weight, map->hasMixtures()));
    c.headingWheel();
    panels.push_back(c.image());
  }
  cv::Mat all;
  cv::hconcat(panels, all);
  std::vector<std::uint8_t> bytes;
  if (!cv::imencode(".png", all, bytes)) throw IoError(a.png + ": PNG encoding failed");
  viz::writeBytesAtomically(a.png, bytes);
  std::cout << "flow field: " << arrows << " arrows in " << times.size() << " panel(s) -> " << a.png
            << "\n";
}

}  // namespace

void addRenderCommand(CLI::App& app) {
  auto a = std::make_shared<RenderArgs>();
  auto* cmd = app.add_subcommand("render", "Pictures of a map: flow field(s) or an NLL heat map");
  cmd->footer(
      "Examples:\n"
      "  lhmp render --map $LHMP_DATA_DIR/atc/mods/cliff_map_20121024_full_day.csv \\\n"
      "    --occupancy configs/atc/map.yaml --bounds -45 50 -30 25 --png flow.png\n"
      "  lhmp render --map nemo.nemo --times 1351040400,1351065600 --utc-offset-h 9 \\\n"
      "    --step 1.5 --bounds -45 50 -30 25 --png flow_day.png\n"
      "  lhmp render --map nemo.nemo --data test.csv.gz --nll --step 2 --png nll.png");
  a->map.add(*cmd);
  a->data.add(*cmd, false);
  a->run.add(*cmd);
  cmd->add_option("--occupancy", a->occupancy, "Occupancy map (ROS map_server YAML) drawn below");
  addChecked(*cmd, "--time", a->time_s, "Time of the flow field [s, the data's time base]",
             Rule::finite());
  addChecked(*cmd, "--times", a->times, "Several times: one panel each", Rule::finite())
      ->delimiter(',');
  outputFile(cmd->add_option("--png", a->png, "Output PNG"))->required();
  cmd->add_flag("--nll", a->nll, "Draw the NLL heat map of --data instead of the flow field");
  cmd->add_flag("--intensity", a->intensity,
                "Draw the map's intensity at --time (motion ratio p; a NeMo map's coverage) "
                "on cells of --step instead of the flow field");
  addChecked(
      *cmd, "--step", a->step_m,
      "Grid step [m] (default 0; flow: 0 = the map's own locations for discrete maps, "
      "else 1; --nll, --intensity: cell size, 0 = 1)",
      Rule::nonNegative().because("0: flow at a discrete map's own locations, else 1 m cells"));
  addChecked(*cmd, "--min-weight", a->min_weight,
             "Components lighter than this are not drawn (0.05)", Rule::closed(0, 1));
  addChecked(*cmd, "--others-min-weight", a->others_min_weight,
             "Flow: each cell's heaviest component is drawn in full colour, the others paler "
             "and only from this weight on (default " +
                 io::formatDouble(viz::kDefaultOthersMinWeight) +
                 "; 0: every component from --min-weight on; 1: the heaviest alone)",
             Rule::closed(0, 1));
  addChecked(*cmd, "--px-per-m", a->px_per_m, "Scale of the picture (10 px per metre)",
             Rule::positive());
  addChecked(*cmd, "--arrow-m-per-mps", a->arrow_m_per_mps,
             "Arrow length per m/s of mean speed (1)", Rule::positive());
  addChecked(*cmd, "--utc-offset-h", a->utc_offset_h, "Show local clock times in panel titles",
             Rule::closed(-24, 24));
  cmd->add_option("--title", a->title, "Title text");
  cmd->callback([a] { run(*a); });
}

}  // namespace lhmp::app
