#include "lhmp/viz/PlanFigure.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <sstream>

#include "lhmp/mod/Error.hpp"
#include "lhmp/viz/FlowField.hpp"

namespace lhmp::viz {

PlanFigurePath awarePathStyle(std::string label, std::vector<PathPiece> pieces) {
  PlanFigurePath p;
  p.label = std::move(label);
  p.pieces = std::move(pieces);
  p.thickness_px = 4;
  p.along = Color::blue();
  p.against = Color::red();
  return p;
}

PlanFigurePath shortestPathStyle(std::string label, std::vector<PathPiece> pieces) {
  PlanFigurePath p;
  p.label = std::move(label);
  p.pieces = std::move(pieces);
  p.thickness_px = 2;
  p.along = {120, 200, 240};
  p.against = Color::orange();
  return p;
}

namespace {

void drawPaths(const PlanFigure& f, Canvas& canvas, std::vector<LegendEntry>& legend);

}  // namespace

WorldRect planFigureWorld(const occupancy::OccupancyMap& occ) {
  // Crop to the free area (plus a margin) so the picture shows the walkable part.
  std::vector<cv::Point> free_px;
  cv::findNonZero(occ.freeMask(), free_px);
  WorldRect w{occ.originX(), occ.maxX(), occ.originY(), occ.maxY()};
  if (!free_px.empty()) {
    int c0 = free_px[0].x, c1 = c0, r0 = free_px[0].y, r1 = r0;
    for (const auto& q : free_px)
      c0 = std::min(c0, q.x), c1 = std::max(c1, q.x), r0 = std::min(r0, q.y),
      r1 = std::max(r1, q.y);
    const double res = occ.resolution(), m = 2.0;
    w.x_min = std::max(occ.originX(), occ.originX() + c0 * res - m);
    w.x_max = std::min(occ.maxX(), occ.originX() + (c1 + 1) * res + m);
    w.y_min = std::max(occ.originY(), occ.originY() + (occ.rows() - r1 - 1) * res - m);
    w.y_max = std::min(occ.maxY(), occ.originY() + (occ.rows() - r0) * res + m);
  }
  return w;
}

void checkPlanFigureScale(const occupancy::OccupancyMap& occ, double px_per_m) {
  CanvasOptions co;
  co.px_per_m = px_per_m;
  Canvas::checkSize(planFigureWorld(occ), co);
}

void drawPlanFigure(const PlanFigure& f, const std::string& png_path) {
  drawPeoplePlanFigure(f, {}, {}, png_path);
}

void drawPeoplePlanFigure(const PlanFigure& f, const std::vector<PersonFan>& people,
                          const std::vector<TimeTick>& ticks, const std::string& png_path) {
  if (!f.occupancy) throw InvalidArgument("plan figure: no occupancy map");
  const occupancy::OccupancyMap& occ = *f.occupancy;
  const WorldRect w = planFigureWorld(occ);
  CanvasOptions co;
  co.px_per_m = f.px_per_m;
  Canvas canvas = Canvas::overOccupancy(occ, co, &w);
  if (f.map) {
    FlowFieldStyle style;
    style.spacing_m = f.arrow_spacing_m;
    drawFlowField(canvas, *f.map, f.time_s, style, &occ);
  }
  std::vector<LegendEntry> legend;
  for (std::size_t i = 0; i < people.size(); ++i) {
    const Color c = paletteColor(i);
    for (const auto& r : people[i].rollouts) canvas.polyline(r, c, 1);
  }
  for (std::size_t i = 0; i < people.size(); ++i) {
    const Color c = paletteColor(i);
    const auto& a = people[i].actual;
    for (std::size_t k = 0; k + 1 < a.size(); k += 2) {  // dashed: every other segment
      canvas.polyline({a[k], a[k + 1]}, Color::black(), 4);
      canvas.polyline({a[k], a[k + 1]}, c, 2);
    }
    canvas.polyline(people[i].observed, c, 4);
    if (!people[i].observed.empty())
      canvas.marker(people[i].observed.back().x, people[i].observed.back().y, c, 4);
  }
  if (!people.empty()) {
    legend.push_back({"people: predicted fans (thin)", Color::grey(120)});
    legend.push_back({"people: observed to T (thick)", Color::grey(120)});
    legend.push_back({"people: actual after T (dashed)", Color::grey(120)});
  }
  drawPaths(f, canvas, legend);
  for (const auto& t : ticks) {
    canvas.marker(t.x_m, t.y_m, Color::black(), 3);
    std::ostringstream os;
    os << static_cast<int>(std::lround(t.seconds_after_t)) << "s";
    canvas.text(t.x_m, t.y_m, os.str(), Color::black());
  }
  canvas.marker(f.start_x_m, f.start_y_m, Color::green(), 6);
  canvas.marker(f.goal_x_m, f.goal_y_m, Color::purple(), 6);
  legend.push_back({"start", Color::green()});
  legend.push_back({"goal", Color::purple()});
  if (!ticks.empty()) legend.push_back({"robot time after T (ticks)", Color::black()});
  canvas.axes();
  canvas.title(f.title);
  canvas.legend(legend);
  canvas.headingWheel();
  canvas.savePng(png_path);
}

namespace {

void drawPaths(const PlanFigure& f, Canvas& canvas, std::vector<LegendEntry>& legend) {
  for (const auto& p : f.paths) {
    if (p.pieces.empty()) {
      canvas.polyline(p.line, Color::black(), p.thickness_px + 2);
      canvas.polyline(p.line, p.along, p.thickness_px);
      legend.push_back({p.label, p.along});
      continue;
    }
    for (const auto& q : p.pieces)
      canvas.polyline({{q.x0_m, q.y0_m}, {q.x1_m, q.y1_m}}, Color::black(), p.thickness_px + 2);
    for (const auto& q : p.pieces)
      canvas.polyline({{q.x0_m, q.y0_m}, {q.x1_m, q.y1_m}},
                      q.against == 1 ? p.against : (q.against == 0 ? p.along : p.unknown),
                      p.thickness_px);
    legend.push_back({p.label + ": along the flow", p.along});
    legend.push_back({p.label + ": against the flow", p.against});
  }
}

}  // namespace

}  // namespace lhmp::viz
