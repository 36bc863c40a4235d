// The `lhmp view` page's layers read from the other commands' files (HtmlView.hpp): the NLL heat
// layer (eval-nll --per-sample), the prediction fans (predict --csv) and the plans (plan --csv).

#include <algorithm>
#include <cmath>
#include <map>

#include "ViewDetail.hpp"
#include "lhmp/io/TextFile.hpp"
#include "lhmp/mod/Angles.hpp"
#include "lhmp/mod/Error.hpp"

namespace lhmp::viz::detail {
namespace {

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

}  // namespace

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
    // eval-nll's NLLs are floored far inside this; -1e308 would swamp every cell's mean.
    if (!(std::abs(nll) <= 1e6))
      throw ParseError(path + ":" + std::to_string(r.lineNumber()) + ": field 'nll' = " +
                       std::to_string(nll) + "; must be within ±1e6 (an NLL of lhmp eval-nll)");
    ++rows;
    // The cell in double first: a coordinate like 1e300 has no int cell (the cast is undefined).
    const double cx = std::floor((x - g.x0) / g.step), cy = std::floor((y - g.y0) / g.step);
    if (!(cx >= 0 && cy >= 0 && cx < g.nx && cy < g.ny)) {
      ++outside;
      continue;
    }
    const int ix = static_cast<int>(cx), iy = static_cast<int>(cy);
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
  if (where.empty())
    throw ParseError(path + ": no predicted points (lhmp predict --csv rows expected)");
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
    // A predict CSV has x_m, y_m too: drawn as one path, it zigzagged through every rollout.
    if (cols.index.count("rollout") || cols.index.count("trajectory_index"))
      throw ParseError(io::where(path, 1) +
                       "columns of lhmp predict --csv (rollout, trajectory_index), not of lhmp "
                       "plan --csv (x_m,y_m,yaw_rad); give it as --predictions");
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
      } catch (const json::exception& e) {  // parse errors, and numbers like 1e999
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

}  // namespace lhmp::viz::detail
