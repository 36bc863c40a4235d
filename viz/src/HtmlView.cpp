// lhmp view: the self-contained HTML page (docs/viz.md, "Interactive view"). The C++ side samples
// the map on a cell grid at each frame, quantises the top 3 components per cell, reads the NLL,
// rollout and plan files, and writes one page with Leaflet, the page's script and the data inside.
// Its parts: ViewSampling.cpp (the map on the grid, the frames) and ViewLayers.cpp (the NLL,
// prediction and plan layers).

#include "lhmp/viz/HtmlView.hpp"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "ViewAssets.hpp"  // generated: kViewJs, kViewCss (viz/src/view/)
#include "ViewDetail.hpp"
#include "lhmp/io/TextFile.hpp"
#include "lhmp/mod/Error.hpp"

namespace lhmp::viz {
namespace detail {

std::string base64(const std::uint8_t* p, std::size_t n) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((n + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < n; i += 3) {
    const unsigned v = (p[i] << 16) | (p[i + 1] << 8) | p[i + 2];
    out += k[(v >> 18) & 63], out += k[(v >> 12) & 63], out += k[(v >> 6) & 63], out += k[v & 63];
  }
  if (i + 1 == n) {
    const unsigned v = p[i] << 16;
    out += k[(v >> 18) & 63], out += k[(v >> 12) & 63], out += "==";
  } else if (i + 2 == n) {
    const unsigned v = (p[i] << 16) | (p[i + 1] << 8);
    out += k[(v >> 18) & 63], out += k[(v >> 12) & 63], out += k[(v >> 6) & 63], out += '=';
  }
  return out;
}

}  // namespace detail

using namespace detail;

namespace {

std::string readFileOrThrow(const fs::path& p) {
  std::error_code ec;
  if (!fs::is_regular_file(p, ec))
    throw IoError(p.string() + ": does not exist (lhmp view inlines it into the page)");
  return io::readWholeFile(p.string());
}

// Leaflet's CSS with its images inlined as data URIs, so the page loads nothing.
std::string inlinedLeafletCss(const fs::path& dir) {
  std::string css = readFileOrThrow(dir / "leaflet.css");
  std::string out;
  std::size_t pos = 0;
  while (true) {
    const std::size_t a = css.find("url(images/", pos);
    if (a == std::string::npos) break;
    const std::size_t b = css.find(')', a);
    if (b == std::string::npos) break;
    const std::string name = css.substr(a + 11, b - a - 11);
    out += css.substr(pos, a - pos);
    std::error_code ec;
    const fs::path img = dir / "images" / name;
    if (fs::is_regular_file(img, ec)) {
      const std::string bytes = io::readFileBytes(img.string());  // binary: no line handling
      out += "url(data:image/png;base64," +
             base64(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()) + ")";
    } else {
      out += "none";  // an icon the page does not use
    }
    pos = b + 1;
  }
  out += css.substr(pos);
  return out;
}

// Replaces every "</" by "<\/" so that inlined text cannot close its <script> element (valid in
// JSON strings and JavaScript strings alike).
std::string scriptSafe(const std::string& s) {
  std::string out;
  out.reserve(s.size() + 16);
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '<' && i + 1 < s.size() && s[i + 1] == '/') {
      out += "<\\/";
      ++i;
    } else {
      out += s[i];
    }
  }
  return out;
}

std::string htmlEscape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else if (c == '&')
      out += "&amp;";
    else if (c == '"')
      out += "&quot;";
    else
      out += c;
  }
  return out;
}

}  // namespace

std::string leafletDir(const std::string& given) {
  std::string dir = given;
  if (dir.empty()) {
    const char* env = std::getenv("LHMP_LEAFLET_DIR");
    dir = env && *env ? env : "/usr/share/javascript/leaflet";
  }
  std::error_code ec;
  const fs::path d(dir);
  if (!fs::is_regular_file(d / "leaflet.css", ec) ||
      !(fs::is_regular_file(d / "leaflet.min.js", ec) || fs::is_regular_file(d / "leaflet.js", ec)))
    throw IoError(dir +
                  ": no Leaflet here (leaflet.css and leaflet.min.js); lhmp view inlines it into "
                  "the page: install Debian's libjs-leaflet (scripts/setup-deps) or set "
                  "LHMP_LEAFLET_DIR to a folder holding Leaflet 1.x");
  return dir;
}

std::string viewHtml(const MapOfDynamics& map, const ViewOptions& o, ViewSummary* summary_out) {
  ViewSummary s;
  const std::string ldir = leafletDir(o.leaflet_dir);
  const double off = viewUtcOffsetHours(map, o.utc_offset_h);
  const auto frames = viewFrames(map, o.utc_offset_h);
  const bool periodic = dayPeriodic(map);
  s.frames = frames.size();
  s.time_varying = frames.size() > 1;

  std::optional<WorldBox> world;
  if (o.occupancy)
    world = WorldBox{o.occupancy->originX(), o.occupancy->maxX(), o.occupancy->originY(),
                     o.occupancy->maxY()};
  else
    world = mapExtent(map);
  if (!world)
    throw InvalidArgument("lhmp view: the " + map.typeName() +
                          " map has no extent of its own; give --occupancy");

  // The cell size: the smallest candidate whose cells × frames fit the budget.
  Grid g;
  std::vector<std::uint32_t> cells;
  for (double step : {0.5, 0.75, 1.0, 1.25, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 7.5, 10.0, 15.0, 20.0,
                      30.0, 50.0, 100.0}) {
    g.step = step;
    g.x0 = world->x_min, g.y0 = world->y_min;
    const double nxd = std::ceil((world->x_max - world->x_min) / step);
    const double nyd = std::ceil((world->y_max - world->y_min) / step);
    if (nxd * nyd > 4e6) continue;
    g.nx = static_cast<int>(nxd), g.ny = static_cast<int>(nyd);
    cells = candidateCells(g, o.occupancy);
    if (cells.size() * frames.size() * (kCellBytes + 1) <= o.map_budget_bytes) break;
  }
  s.cell_m = g.step;

  // Sample every frame; keep the cells that answer at some frame.
  std::vector<std::vector<std::optional<Mixture>>> mix(frames.size());
  std::vector<std::vector<std::optional<double>>> inten(frames.size());
  for (std::size_t f = 0; f < frames.size(); ++f) {
    mix[f] = mixturesAt(map, g, cells, frames[f].t_s);
    inten[f].resize(cells.size());
    for (std::size_t i = 0; i < cells.size(); ++i)
      inten[f][i] = map.intensity(g.cx(static_cast<int>(cells[i] % g.nx)),
                                  g.cy(static_cast<int>(cells[i] / g.nx)), frames[f].t_s);
  }
  std::vector<std::size_t> kept;
  bool any_intensity = false;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    bool any = false;
    for (std::size_t f = 0; f < frames.size(); ++f) {
      any = any || mix[f][i].has_value();
      any_intensity = any_intensity || (inten[f][i] && std::isfinite(*inten[f][i]));
    }
    if (any) kept.push_back(i);
  }
  if (kept.empty())
    throw InvalidArgument(
        "lhmp view: the " + map.typeName() + " map answers nowhere in the view (" +
        io::formatDouble(world->x_min) + ".." + io::formatDouble(world->x_max) + " x " +
        io::formatDouble(world->y_min) + ".." + io::formatDouble(world->y_max) + " m)");
  s.cells = kept.size();
  std::vector<std::uint8_t> cell_bytes, mix_bytes, cov_bytes;
  for (std::size_t i : kept)
    for (int b = 0; b < 4; ++b)
      cell_bytes.push_back(static_cast<std::uint8_t>(cells[i] >> (8 * b)));
  mix_bytes.reserve(frames.size() * kept.size() * kCellBytes);
  for (std::size_t f = 0; f < frames.size(); ++f)
    for (std::size_t i : kept) {
      if (mix[f][i]) {
        const auto q = quantiseMixture(*mix[f][i]);
        mix_bytes.insert(mix_bytes.end(), q.begin(), q.end());
      } else {
        mix_bytes.insert(mix_bytes.end(), kCellBytes, 0);
      }
      if (any_intensity) {
        const auto& v = inten[f][i];
        cov_bytes.push_back(v && std::isfinite(*v) ? q8(std::clamp(*v, 0.0, 1.0) * 250.0) : 255);
      }
    }

  json d;
  d["version"] = 1;
  d["title"] = o.title;
  d["map_type"] = map.typeName();
  d["heading_only"] = !map.hasMixtures();
  d["utc_offset_h"] = off;
  d["periodic"] = periodic;
  json jf = json::array();
  for (const auto& f : frames) jf.push_back({{"t", f.t_s}, {"label", f.label}, {"exact", f.exact}});
  d["frames"] = jf;
  d["grid"] = {{"x0", g.x0}, {"y0", g.y0}, {"step", g.step}, {"nx", g.nx}, {"ny", g.ny}};
  d["world"] = {world->x_min, world->x_max, world->y_min, world->y_max};
  d["ncells"] = kept.size();
  d["cells"] = base64(cell_bytes);
  d["mix"] = base64(mix_bytes);
  d["cov"] = any_intensity ? json(base64(cov_bytes)) : json(nullptr);
  if (o.occupancy) {
    int w = 0, h = 0;
    d["walls"] = {{"png", wallsPng(*o.occupancy, *world, w, h)}, {"width", w}, {"height", h}};
  } else {
    d["walls"] = nullptr;
  }
  d["nll"] = o.per_sample_csv.empty() ? json(nullptr) : nllLayer(o.per_sample_csv, g, s);
  if (!o.predictions_csv.empty()) {
    d["trajectories"] = predictionsLayer(o.predictions_csv, o.truth, frames, periodic, off,
                                         o.max_rollout_points, s);
    d["trajectory_note"] =
        s.trajectories < s.trajectories_in
            ? "showing " + std::to_string(s.trajectories) + " of the " +
                  std::to_string(s.trajectories_in) +
                  " predicted trajectories (every k-th in the file, to keep the page small)"
            : "";
  } else {
    d["trajectories"] = json::array();
    d["trajectory_note"] = "";
  }
  d["plans"] = plansLayer(o.plan_csvs, map, frames);
  s.plans = o.plan_csvs.size();

  const fs::path ld(ldir);
  const std::string leaflet_js = readFileOrThrow(
      fs::exists(ld / "leaflet.min.js") ? ld / "leaflet.min.js" : ld / "leaflet.js");
  std::string html;
  html.reserve(mix_bytes.size() * 4 / 3 + 400'000);
  html += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  html += "<meta name=\"generator\" content=\"lhmp view\">\n<title>" + htmlEscape(o.title) +
          "</title>\n<style>\n";
  html += inlinedLeafletCss(ld);
  html += "\n";
  html += kViewCss;
  html += "\n</style>\n</head>\n<body>\n";
  html += kViewBody;
  html += "\n<script>\n" + scriptSafe(leaflet_js) + "\n</script>\n";
  html += "<script id=\"lhmp-data\" type=\"application/json\">" +
          scriptSafe(d.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace)) +
          "</script>\n";
  html += "<script>\n" + scriptSafe(kViewJs) + "\n</script>\n</body>\n</html>\n";
  s.bytes = html.size();
  if (summary_out) *summary_out = s;
  return html;
}

ViewSummary writeView(const MapOfDynamics& map, const ViewOptions& options,
                      const std::string& html_path) {
  ViewSummary s;
  const std::string html = viewHtml(map, options, &s);
  io::writeFileAtomically(html_path, html);
  return s;
}

}  // namespace lhmp::viz
