// lhmp view: the self-contained HTML page (docs/viz.md, "Interactive view"). The C++ side samples
// the map on a cell grid at each frame, quantises the top 3 components per cell, reads the NLL,
// rollout and plan files, and writes one page with Leaflet, the page's script and the data inside.

#include "lhmp/viz/HtmlView.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iomanip>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <unordered_map>

#include "ViewAssets.hpp"  // generated: kViewJs, kViewCss (viz/src/view/)
#include "lhmp/io/TextFile.hpp"
#include "lhmp/mod/Angles.hpp"
#include "lhmp/mod/DiscreteMap.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/MapSequence.hpp"
#include "lhmp/nemo/NemoMap.hpp"
#include "lhmp/stef/StefMap.hpp"

namespace lhmp::viz {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr int kTopComponents = 3;
constexpr int kBytesPerComponent = 5;
constexpr int kCellBytes = kTopComponents * kBytesPerComponent;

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
std::string base64(const std::vector<std::uint8_t>& v) { return base64(v.data(), v.size()); }

std::uint8_t q8(double v) {
  if (!std::isfinite(v)) return 0;
  return static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
}

double round2(double v) { return std::round(v * 100.0) / 100.0; }

struct WorldBox {
  double x_min, x_max, y_min, y_max;
};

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
      const std::string bytes = io::readWholeFile(img.string());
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

// ---- CSV helpers ------------------------------------------------------------------------------

struct CsvColumns {
  std::map<std::string, std::size_t> index;
  std::size_t count = 0;
};

CsvColumns readHeader(io::LineReader& r, const std::string& path,
                      const std::vector<std::string>& required, const std::string& what) {
  std::string line;
  if (!r.next(line)) throw ParseError(path + ": empty file (" + what + " expected)");
  CsvColumns c;
  const auto f = io::splitFields(line, ",");
  c.count = f.size();
  for (std::size_t i = 0; i < f.size(); ++i) c.index[std::string(f[i])] = i;
  for (const auto& name : required)
    if (!c.index.count(name))
      throw ParseError(io::where(path, 1) + "no column '" + name + "' (" + what + ")");
  return c;
}

double field(const std::vector<std::string_view>& f, const CsvColumns& c, const std::string& name,
             const std::string& path, std::size_t line) {
  const std::size_t i = c.index.at(name);
  if (i >= f.size())
    throw ParseError(io::where(path, line) + "field " + std::to_string(i + 1) + " (" + name +
                     "): missing (" + std::to_string(f.size()) + " fields, the header has " +
                     std::to_string(c.count) + ")");
  return io::parseFiniteDouble(f[i], path, line, i + 1, name.c_str());
}

std::int64_t intField(const std::vector<std::string_view>& f, const CsvColumns& c,
                      const std::string& name, const std::string& path, std::size_t line) {
  const double v = field(f, c, name, path, line);
  if (v != std::floor(v) || std::abs(v) > 9e15)
    throw ParseError(io::where(path, line) + "field " + std::to_string(c.index.at(name) + 1) +
                     " (" + name + "): '" + std::string(f[c.index.at(name)]) +
                     "' is not an integer");
  return static_cast<std::int64_t>(v);
}

// ---- frames -----------------------------------------------------------------------------------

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

std::size_t nearestFrame(const std::vector<ViewFrame>& frames, double t_s, bool periodic,
                         double off_h) {
  std::size_t best = 0;
  double bd = INFINITY;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    double d;
    if (periodic) {
      d = std::abs(localSecondsOfDay(t_s, off_h) - localSecondsOfDay(frames[i].t_s, off_h));
      d = std::min(d, 86400.0 - d);
    } else {
      d = std::abs(t_s - frames[i].t_s);
    }
    if (d < bd) bd = d, best = i;
  }
  return best;
}

// ---- the map on the grid ----------------------------------------------------------------------

struct Grid {
  double x0 = 0, y0 = 0, step = 1;
  int nx = 0, ny = 0;
  double cx(int ix) const { return x0 + (ix + 0.5) * step; }
  double cy(int iy) const { return y0 + (iy + 0.5) * step; }
};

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

// ---- NLL layer --------------------------------------------------------------------------------

json nllLayer(const std::string& path, const Grid& g, ViewSummary& s) {
  io::LineReader r(path);
  const auto cols = readHeader(r, path, {"x", "y", "nll"}, "lhmp eval-nll --per-sample columns");
  std::vector<double> sum(static_cast<std::size_t>(g.nx) * g.ny, 0.0);
  std::vector<std::uint32_t> cnt(sum.size(), 0);
  std::string_view line;
  std::size_t rows = 0, outside = 0;
  while (r.next(line)) {
    if (line.empty()) continue;
    const auto f = io::splitFields(line, ",");
    const double x = field(f, cols, "x", path, r.lineNumber());
    const double y = field(f, cols, "y", path, r.lineNumber());
    const double nll = field(f, cols, "nll", path, r.lineNumber());
    ++rows;
    const int ix = static_cast<int>(std::floor((x - g.x0) / g.step));
    const int iy = static_cast<int>(std::floor((y - g.y0) / g.step));
    if (ix < 0 || iy < 0 || ix >= g.nx || iy >= g.ny) {
      ++outside;
      continue;
    }
    sum[iy * g.nx + ix] += nll;
    ++cnt[iy * g.nx + ix];
  }
  if (rows == 0) throw ParseError(path + ": no samples (lhmp eval-nll --per-sample rows expected)");
  json cells = json::array(), mean = json::array(), n = json::array();
  std::vector<double> means;
  for (std::size_t k = 0; k < sum.size(); ++k) {
    if (!cnt[k]) continue;
    const double m = sum[k] / cnt[k];
    cells.push_back(k);
    mean.push_back(std::round(m * 1000.0) / 1000.0);
    n.push_back(cnt[k]);
    means.push_back(m);
  }
  if (means.empty())
    throw InvalidArgument(path + ": none of its " + std::to_string(rows) +
                          " samples lies inside the view");
  std::sort(means.begin(), means.end());
  const double lo = means[means.size() * 5 / 100];
  const double hi = means[std::min(means.size() - 1, means.size() * 95 / 100)];
  s.nll_cells = means.size();
  s.nll_samples = rows - outside;
  double total = 0;
  for (std::size_t k = 0; k < sum.size(); ++k) total += sum[k];
  return {{"cells", cells},
          {"mean", mean},
          {"n", n},
          {"lo", std::round(lo * 1000) / 1000},
          {"hi", std::round(std::max(hi, lo + 1e-3) * 1000) / 1000},
          {"samples", rows - outside},
          {"outside", outside},
          {"nll_mean", std::round(total / std::max<std::size_t>(1, rows - outside) * 1e4) / 1e4},
          {"source", fs::path(path).filename().string()}};
}

// ---- predictions ------------------------------------------------------------------------------

struct RolloutPoint {
  std::int64_t step;
  double t, x, y;
};
struct PredictedTrajectory {
  std::int64_t person = 0, index = 0;
  std::size_t first_line = 0;
  std::map<std::int64_t, std::vector<RolloutPoint>> rollouts;
  std::int64_t most_likely = -1;
};

json predictionsLayer(const std::string& path, const std::vector<Trajectory>* truth,
                      const std::vector<ViewFrame>& frames, bool periodic, double off_h,
                      std::size_t max_points, ViewSummary& s) {
  if (!truth)
    throw InvalidArgument("--predictions " + path +
                          ": needs --data (the recordings predicted on) for the truth");
  // Two passes, so that a large file is never held whole: the first counts the rows (points) to
  // choose every k-th trajectory, the second keeps only those.
  std::size_t points = 0;
  {
    io::LineReader count(path);
    std::string_view line;
    while (count.next(line))
      if (!line.empty()) ++points;
    if (points > 0) --points;  // the header
  }
  const std::size_t every = std::max<std::size_t>(1, (points + max_points - 1) / max_points);
  io::LineReader r(path);
  const auto cols =
      readHeader(r, path, {"person_id", "trajectory_index", "rollout", "step", "t_s", "x_m", "y_m"},
                 "lhmp predict --csv columns");
  const bool has_ml = cols.index.count("most_likely") > 0;
  std::vector<PredictedTrajectory> trajs;
  // (person, index) → its position in trajs, or kSkipped for one left out.
  constexpr std::size_t kSkipped = static_cast<std::size_t>(-1);
  std::map<std::pair<std::int64_t, std::int64_t>, std::size_t> where;
  std::string_view line;
  while (r.next(line)) {
    if (line.empty()) continue;
    const auto f = io::splitFields(line, ",");
    const std::size_t ln = r.lineNumber();
    const auto person = intField(f, cols, "person_id", path, ln);
    const auto index = intField(f, cols, "trajectory_index", path, ln);
    const auto rollout = intField(f, cols, "rollout", path, ln);
    const auto step = intField(f, cols, "step", path, ln);
    const RolloutPoint p{step, field(f, cols, "t_s", path, ln), field(f, cols, "x_m", path, ln),
                         field(f, cols, "y_m", path, ln)};
    const bool ml = has_ml && intField(f, cols, "most_likely", path, ln) == 1;
    auto [it, fresh] = where.try_emplace({person, index}, kSkipped);
    if (fresh && (where.size() - 1) % every == 0) {
      it->second = trajs.size();
      trajs.emplace_back();
      trajs.back().person = person, trajs.back().index = index, trajs.back().first_line = ln;
    }
    if (it->second == kSkipped) continue;
    auto& tr = trajs[it->second];
    tr.rollouts[rollout].push_back(p);
    if (ml) tr.most_likely = rollout;
  }
  s.trajectories_in = where.size();
  std::unordered_multimap<std::int64_t, const Trajectory*> by_person;
  for (const auto& t : *truth) by_person.emplace(t.person_id, &t);
  json out = json::array();
  for (auto& tr : trajs) {
    for (auto& [k, pts] : tr.rollouts)
      std::sort(pts.begin(), pts.end(),
                [](const RolloutPoint& a, const RolloutPoint& b) { return a.step < b.step; });
    // The prediction start t0: one step before the first predicted point.
    double t1 = INFINITY, t_end = -INFINITY, dt = NAN;
    for (const auto& [k, pts] : tr.rollouts) {
      t1 = std::min(t1, pts.front().t);
      t_end = std::max(t_end, pts.back().t);
      if (pts.size() >= 2 && std::isnan(dt))
        dt = (pts[1].t - pts[0].t) /
             static_cast<double>(std::max<std::int64_t>(1, pts[1].step - pts[0].step));
    }
    const Trajectory* match = nullptr;
    const double tol = std::isnan(dt) ? 1e-6 : 0.5 * dt;
    auto range = by_person.equal_range(tr.person);
    for (auto it = range.first; it != range.second && !match; ++it) {
      const auto& p = it->second->points;
      if (!p.empty() && p.front().t_s <= t1 + 1e-6 &&
          p.back().t_s >= t1 - (std::isnan(dt) ? 0 : dt) - tol)
        match = it->second;
    }
    if (!match)
      throw InvalidArgument(io::where(path, tr.first_line) + "person " + std::to_string(tr.person) +
                            " at t = " + io::formatDouble(t1) +
                            ": not in --data; give the recordings the predictions were made on");
    double t0 = std::isnan(dt) ? NAN : t1 - dt;
    if (std::isnan(t0)) {  // one step only: the recorded point before the first predicted one
      for (const auto& p : match->points)
        if (p.t_s < t1 - 1e-9) t0 = p.t_s;
      if (std::isnan(t0)) t0 = t1;
    }
    json obs = json::array(), gt = json::array();
    double ox = NAN, oy = NAN, best = INFINITY;
    for (const auto& p : match->points) {
      if (p.t_s >= t0 - 10.0 - 1e-6 && p.t_s <= t0 + 1e-6)
        obs.push_back({round2(p.x_m), round2(p.y_m)});
      if (p.t_s >= t0 - 1e-6 && p.t_s <= t_end + 1e-6) gt.push_back({round2(p.x_m), round2(p.y_m)});
      if (std::abs(p.t_s - t0) < best) best = std::abs(p.t_s - t0), ox = p.x_m, oy = p.y_m;
    }
    ox = round2(ox), oy = round2(oy);
    std::vector<std::uint8_t> xy;
    json len = json::array();
    std::int64_t ml = -1, pos = 0;
    for (const auto& [k, pts] : tr.rollouts) {
      if (k == tr.most_likely) ml = pos;
      ++pos;
      len.push_back(pts.size());
      for (const auto& p : pts)
        for (double v : {p.x - ox, p.y - oy}) {
          const auto q =
              static_cast<std::int16_t>(std::clamp(std::lround(v / 0.02), -32767L, 32767L));
          xy.push_back(static_cast<std::uint8_t>(q & 0xff));
          xy.push_back(static_cast<std::uint8_t>((q >> 8) & 0xff));
        }
    }
    const std::size_t frame = nearestFrame(frames, t0, periodic, off_h);
    out.push_back({{"id", std::to_string(tr.person) + "." + std::to_string(tr.index)},
                   {"person", tr.person},
                   {"index", tr.index},
                   {"t0", t0},
                   {"clock", clockLabel(t0, off_h)},
                   {"horizon_s", std::round((t_end - t0) * 100) / 100},
                   {"frame", frame},
                   {"o", {ox, oy}},
                   {"obs", obs},
                   {"truth", gt},
                   {"len", len},
                   {"ml", ml},
                   {"xy", base64(xy)}});
  }
  s.trajectories = out.size();
  return out;
}

// ---- plans ------------------------------------------------------------------------------------

json plansLayer(const std::vector<std::string>& paths, const MapOfDynamics& map,
                const std::vector<ViewFrame>& frames) {
  json out = json::array();
  for (const auto& path : paths) {
    io::LineReader r(path);
    const auto cols = readHeader(r, path, {"x_m", "y_m"}, "lhmp plan --csv columns");
    std::vector<std::pair<double, double>> pts;
    std::string_view line;
    while (r.next(line)) {
      if (line.empty()) continue;
      const auto f = io::splitFields(line, ",");
      pts.emplace_back(field(f, cols, "x_m", path, r.lineNumber()),
                       field(f, cols, "y_m", path, r.lineNumber()));
    }
    if (pts.empty()) throw ParseError(path + ": no path states (lhmp plan --csv rows expected)");
    json summary = nullptr;
    fs::path jp(path);
    jp.replace_extension(".json");
    std::error_code ec;
    if (jp.string() != path && fs::is_regular_file(jp, ec)) {
      try {
        summary = json::parse(io::readWholeFile(jp.string()));
      } catch (const json::parse_error& e) {
        throw ParseError(jp.string() + ": not JSON (the plan's summary beside " + path +
                         "): " + e.what());
      }
      if (!summary.is_object())
        throw ParseError(jp.string() + ": a JSON object expected (lhmp plan --json)");
      summary.erase("cost_curve");
    }
    json path_xy = json::array();
    for (const auto& [x, y] : pts) path_xy.push_back({round2(x), round2(y)});
    json against = json::array();
    for (const auto& fr : frames) {
      std::string flags;
      for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
        const double dx = pts[i + 1].first - pts[i].first, dy = pts[i + 1].second - pts[i].second;
        std::optional<double> h;
        if (map.hasMixtures())
          h = dominantHeading(map.query(pts[i + 1].first, pts[i + 1].second, fr.t_s));
        else
          h = dominantHeading(headingBins(map, pts[i + 1].first, pts[i + 1].second, fr.t_s));
        if (!h || (dx == 0 && dy == 0)) {
          flags += '-';
          continue;
        }
        double d = std::fmod(std::abs(std::atan2(dy, dx) - *h), kTwoPi);
        if (d > kPi) d = kTwoPi - d;
        flags += d > kPi / 2 ? '1' : '0';
      }
      against.push_back(flags);
    }
    out.push_back({{"name", fs::path(path).stem().string()},
                   {"path", path_xy},
                   {"against", against},
                   {"summary", summary}});
  }
  return out;
}

}  // namespace

// ---- public -----------------------------------------------------------------------------------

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
  html +=
      "<script id=\"lhmp-data\" type=\"application/json\">" + scriptSafe(d.dump()) + "</script>\n";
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
