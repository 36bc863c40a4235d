#include "lhmp/stef/StefMap.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>

#include "lhmp/io/ConfigBinding.hpp"
#include "lhmp/io/MapIO.hpp"
#include "lhmp/io/TextFile.hpp"
#include "lhmp/mod/Angles.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/Parallel.hpp"

namespace lhmp::stef {
namespace {

constexpr double kBinWidth = kTwoPi / kBins;
constexpr const char* kMagic = "lhmp-stef";

}  // namespace

const io::Fields<StefOptions>& StefOptions::fields() {
  using O = StefOptions;
  static const auto f =
      io::Fields<O>("stef")
          .field("cell_size_m", &O::cell_size_m, "cell size; centres at its integer multiples [m]",
                 Rule::positive())
          .field("interval_s", &O::interval_s, "histogram interval [s]", Rule::positive())
          .field("origin_s", &O::origin_s, "intervals start at origin + k·interval [s]",
                 Rule::finite())
          .field("order", &O::order, "FreMEn order: periodic components used", Rule::atLeast(0))
          .field("num_periods", &O::num_periods, "candidate periods longest_period_s / i",
                 Rule::atLeast(1))
          .field("longest_period_s", &O::longest_period_s, "longest candidate period [s]",
                 Rule::positive())
          .field("min_duration_factor", &O::min_duration_factor,
                 "a period T is usable if factor · T <= the observed duration", Rule::nonNegative())
          .field("radius_m", &O::radius_m, "query: nearest cell centre within this distance [m]",
                 Rule::positive())
          .choice("missing_intervals", &O::missing_intervals,
                  "unknown: a cell's intervals without data are left out; zero: fed as state 0",
                  io::Choices<O::MissingIntervals>{{"unknown", O::MissingIntervals::kUnknown},
                                                   {"zero", O::MissingIntervals::kZero}})
          .choice("duration", &O::duration,
                  "per_cell: the period rule uses the cell's own span; global: the data's span",
                  io::Choices<O::Duration>{{"per_cell", O::Duration::kPerCell},
                                           {"global", O::Duration::kGlobal}})
          .field("truncate_percent", &O::truncate_percent,
                 "predictions truncated to whole percent before the bins are normalised");
  return f;
}

void StefOptions::validate() const { fields().check(*this); }

double FremenModel::predict(double t_s) const {
  double p = mean;
  for (const auto& c : components)
    p += 2.0 * c.amplitude * std::cos(kTwoPi * t_s / c.period_s - c.phase_rad);
  return std::clamp(p, 0.0, 1.0);
}

namespace {

// The fit on precomputed cos/sin tables: cosT[k * P + i] = cos(2π t_k / T_i).
FremenModel fitWithTables(const double* states, const int* time_index, std::size_t m,
                          double duration, const std::vector<double>& periods,
                          const std::vector<double>& cos_t, const std::vector<double>& sin_t,
                          const StefOptions& o) {
  FremenModel model;
  if (m == 0) return model;
  double mean = 0.0;
  for (std::size_t k = 0; k < m; ++k) mean += states[k];
  mean /= static_cast<double>(m);
  model.mean = mean;
  if (o.order == 0) return model;
  const std::size_t P = periods.size();
  std::vector<FremenComponent> cands;
  for (std::size_t i = 0; i < P; ++i) {
    if (o.min_duration_factor * periods[i] > duration) continue;
    double re = 0.0, im = 0.0;
    for (std::size_t k = 0; k < m; ++k) {
      const double d = states[k] - mean;
      re += d * cos_t[static_cast<std::size_t>(time_index[k]) * P + i];
      im += d * sin_t[static_cast<std::size_t>(time_index[k]) * P + i];
    }
    re /= static_cast<double>(m);
    im /= static_cast<double>(m);
    cands.push_back({periods[i], std::sqrt(re * re + im * im), std::atan2(im, re)});
  }
  // Periods come longest first; stable sort keeps that order among equal amplitudes.
  std::stable_sort(cands.begin(), cands.end(),
                   [](const auto& a, const auto& b) { return a.amplitude > b.amplitude; });
  if (static_cast<int>(cands.size()) > o.order) cands.resize(o.order);
  model.components = std::move(cands);
  return model;
}

// Limits of a build's FreMEn work, checked before the tables are allocated: the cos/sin tables
// (intervals x candidate periods, 2 doubles each: 2e7 entries = 320 MB) and the fits (for every
// cell, bin and candidate period one pass over the cell's intervals: 2e10 steps).
constexpr double kMaxTableEntries = 2e7;
constexpr double kMaxFitSteps = 2e10;

void requireTablesFit(const StefOptions& o, double intervals, double cell_intervals) {
  const double periods = static_cast<double>(o.num_periods);
  if (!(intervals * periods <= kMaxTableEntries))
    throw InvalidArgument(validate::message(
        "stef.num_periods", validate::show(o.num_periods),
        "with the data's " + formatNumber(intervals) +
            " interval(s) of stef.interval_s = " + formatNumber(o.interval_s) +
            " the period tables hold " + formatNumber(intervals * periods) +
            " entries; at most 2e7: lower stef.num_periods or raise stef.interval_s"));
  const double steps = cell_intervals * kBins * periods;
  if (!(steps <= kMaxFitSteps))
    throw InvalidArgument(validate::message(
        "stef.num_periods", validate::show(o.num_periods),
        "the fits over the data's " + formatNumber(cell_intervals) +
            " (cell, interval) pairs take " + formatNumber(steps) +
            " steps; at most 2e10: lower stef.num_periods or raise stef.interval_s or "
            "stef.cell_size_m"));
}

std::vector<double> candidatePeriods(const StefOptions& o) {
  std::vector<double> p;
  for (int i = 1; i <= o.num_periods; ++i) p.push_back(o.longest_period_s / i);
  return p;
}

}  // namespace

FremenModel fitFremen(const std::vector<double>& times, const std::vector<double>& states,
                      const StefOptions& o) {
  o.validate();
  if (times.size() != states.size())
    throw InvalidArgument("fitFremen: times and states differ in length");
  requireTablesFit(o, static_cast<double>(times.size()), static_cast<double>(times.size()));
  const auto periods = candidatePeriods(o);
  const std::size_t P = periods.size();
  std::vector<double> cos_t(times.size() * P), sin_t(times.size() * P);
  std::vector<int> idx(times.size());
  double t0 = 0.0, t1 = 0.0;
  for (std::size_t k = 0; k < times.size(); ++k) {
    idx[k] = static_cast<int>(k);
    for (std::size_t i = 0; i < P; ++i) {
      cos_t[k * P + i] = std::cos(kTwoPi * times[k] / periods[i]);
      sin_t[k * P + i] = std::sin(kTwoPi * times[k] / periods[i]);
    }
    t0 = k == 0 ? times[k] : std::min(t0, times[k]);
    t1 = k == 0 ? times[k] : std::max(t1, times[k]);
  }
  return fitWithTables(states.data(), idx.data(), states.size(), t1 - t0, periods, cos_t, sin_t, o);
}

int headingBin(double heading_rad) {
  const double h = wrapTo2Pi(heading_rad + 0.5 * kBinWidth);
  return std::min(kBins - 1, static_cast<int>(std::floor(h / kBinWidth)));
}

StefMap::StefMap(std::vector<StefCell> cells, double cell_size_m, int order, double radius_m,
                 bool truncate_percent)
    : cells_(std::move(cells)),
      cell_size_m_(cell_size_m),
      order_(order),
      radius_m_(radius_m),
      truncate_percent_(truncate_percent) {
  validate::check("stef.cell_size_m", cell_size_m_, Rule::positive());
  validate::check("stef.radius_m", radius_m_, Rule::positive());
  for (std::size_t i = 0; i < cells_.size(); ++i) {
    const auto& c = cells_[i];
    if (!std::isfinite(c.x_m) || !std::isfinite(c.y_m))
      throw InvalidArgument("StefMap: cell " + std::to_string(i) + " has a non-finite position");
    const auto ix = cellIndex(c.x_m);
    const auto iy = cellIndex(c.y_m);
    index_.emplace(key(ix, iy), i);  // a duplicate centre keeps the first cell
  }
}

std::optional<std::size_t> StefMap::nearestCell(double x_m, double y_m) const {
  const auto span = static_cast<long long>(std::min(1000.0, std::ceil(radius_m_ / cell_size_m_)));
  const auto cx = cellIndex(x_m);
  const auto cy = cellIndex(y_m);
  const double r2 = radius_m_ * radius_m_;
  std::optional<std::size_t> best;
  double best_d2 = 0.0;
  for (long long ix = cx - span; ix <= cx + span; ++ix)
    for (long long iy = cy - span; iy <= cy + span; ++iy) {
      const auto it = index_.find(key(ix, iy));
      if (it == index_.end()) continue;
      const auto& c = cells_[it->second];
      const double d2 = (c.x_m - x_m) * (c.x_m - x_m) + (c.y_m - y_m) * (c.y_m - y_m);
      if (d2 > r2) continue;
      if (!best || d2 < best_d2 || (d2 == best_d2 && it->second < *best)) {
        best = it->second;
        best_d2 = d2;
      }
    }
  return best;
}

std::array<double, kBins> StefMap::binProbabilities(std::size_t i, double t_s) const {
  std::array<double, kBins> p{};
  double total = 0.0;
  for (int b = 0; b < kBins; ++b) {
    p[b] = cells_.at(i).bins[b].predict(t_s);
    if (truncate_percent_) p[b] = std::floor(100.0 * p[b]) / 100.0;
    total += p[b];
  }
  for (auto& v : p) v = total > 0.0 ? v / total : 1.0 / kBins;
  return p;
}

std::optional<double> StefMap::doLogLikelihood(double x_m, double y_m, double t_s,
                                               const Velocity& v) const {
  const auto i = nearestCell(x_m, y_m);
  if (!i) return std::nullopt;
  const auto p = binProbabilities(*i, t_s);
  const double density = p[headingBin(v.heading_rad)] / kBinWidth;
  return std::log(std::max(density, DensityFloors::kMinDensity));
}

std::optional<Velocity> StefMap::doSample(double x_m, double y_m, double t_s, Rng& rng) const {
  const auto i = nearestCell(x_m, y_m);
  if (!i) return std::nullopt;
  const auto p = binProbabilities(*i, t_s);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const double u = uni(rng);
  double acc = 0.0;
  int bin = kBins - 1;
  for (int b = 0; b < kBins; ++b) {
    acc += p[b];
    if (u < acc) {
      bin = b;
      break;
    }
  }
  // Uniform within the bin, matching the piecewise-constant density P_bin / (2π/8).
  const double offset = (uni(rng) - 0.5) * kBinWidth;
  Velocity v;
  v.speed_mps = std::numeric_limits<double>::quiet_NaN();
  v.heading_rad = wrapTo2Pi(bin * kBinWidth + offset);
  return v;
}

StefMap buildStefMap(const std::vector<VelocitySample>& samples, const StefOptions& o, int threads,
                     const ProgressFn& progress) {
  o.validate();
  // Count per (cell, interval, bin).
  using CellKey = std::pair<long long, long long>;
  std::map<CellKey, std::map<long long, std::array<int, kBins>>> counts;
  std::map<long long, int> interval_ids;
  for (const auto& s : samples) {
    if (!std::isfinite(s.x_m) || !std::isfinite(s.y_m) || !std::isfinite(s.t_s)) continue;
    // Clamped before the integer conversion (a huge double would overflow it: undefined).
    auto toIndex = [](double v) { return static_cast<long long>(std::clamp(v, -1e15, 1e15)); };
    const CellKey ck{toIndex(std::round(s.x_m / o.cell_size_m)),
                     toIndex(std::round(s.y_m / o.cell_size_m))};
    const auto k = toIndex(std::floor((s.t_s - o.origin_s) / o.interval_s));
    auto& hist = counts[ck][k];
    ++hist[headingBin(s.heading_rad)];
    interval_ids.emplace(k, 0);
  }
  // MissingIntervals::kZero: every interval between the first and the last with data is a
  // measurement time of every cell.
  const bool zero_fill = o.missing_intervals == StefOptions::MissingIntervals::kZero;
  {
    double intervals = static_cast<double>(interval_ids.size());
    if (zero_fill && !interval_ids.empty())
      intervals = static_cast<double>(interval_ids.rbegin()->first) -
                  static_cast<double>(interval_ids.begin()->first) + 1;
    double cell_intervals = 0;
    for (const auto& [ck, per_interval] : counts)
      cell_intervals += static_cast<double>(per_interval.size());
    if (zero_fill) cell_intervals = intervals * static_cast<double>(counts.size());
    requireTablesFit(o, intervals, cell_intervals);
  }
  if (zero_fill && !interval_ids.empty()) {
    const long long k0 = interval_ids.begin()->first, k1 = interval_ids.rbegin()->first;
    for (long long k = k0; k <= k1; ++k) interval_ids.emplace(k, 0);
  }
  // Interval midpoints and their cos/sin tables, shared by every series.
  const auto periods = candidatePeriods(o);
  const std::size_t P = periods.size();
  std::vector<double> mid;
  {
    int id = 0;
    for (auto& [k, v] : interval_ids) {
      v = id++;
      mid.push_back(o.origin_s + (static_cast<double>(k) + 0.5) * o.interval_s);
    }
  }
  std::vector<double> cos_t(mid.size() * P), sin_t(mid.size() * P);
  for (std::size_t k = 0; k < mid.size(); ++k)
    for (std::size_t i = 0; i < P; ++i) {
      cos_t[k * P + i] = std::cos(kTwoPi * mid[k] / periods[i]);
      sin_t[k * P + i] = std::sin(kTwoPi * mid[k] / periods[i]);
    }
  std::vector<const std::pair<const CellKey, std::map<long long, std::array<int, kBins>>>*> work;
  for (const auto& e : counts) work.push_back(&e);
  std::vector<StefCell> cells(work.size());
  std::atomic<std::size_t> next{0}, done{0};
  const int t = std::max(1, std::min<int>(resolveThreads(threads), static_cast<int>(work.size())));
  parallelChunks(static_cast<std::size_t>(t), t, [&](std::size_t, std::size_t, int worker) {
    std::vector<double> states;
    std::vector<int> tidx;
    for (;;) {
      const std::size_t w = next.fetch_add(1);
      if (w >= work.size()) break;
      const auto& [ck, per_interval] = *work[w];
      StefCell& cell = cells[w];
      cell.x_m = static_cast<double>(ck.first) * o.cell_size_m;
      cell.y_m = static_cast<double>(ck.second) * o.cell_size_m;
      tidx.clear();
      const bool zero = o.missing_intervals == StefOptions::MissingIntervals::kZero;
      if (zero)
        for (int id = 0; id < static_cast<int>(mid.size()); ++id) tidx.push_back(id);
      else
        for (const auto& [k, h] : per_interval) tidx.push_back(interval_ids.at(k));
      const double duration = o.duration == StefOptions::Duration::kGlobal
                                  ? mid.back() - mid.front()
                                  : mid[tidx.back()] - mid[tidx.front()];
      for (int b = 0; b < kBins; ++b) {
        states.clear();
        if (zero) {
          states.assign(mid.size(), 0.0);
          for (const auto& [k, h] : per_interval) {
            const int mx = *std::max_element(h.begin(), h.end());
            states[static_cast<std::size_t>(interval_ids.at(k))] = static_cast<double>(h[b]) / mx;
          }
        } else {
          for (const auto& [k, h] : per_interval) {
            const int mx = *std::max_element(h.begin(), h.end());
            states.push_back(static_cast<double>(h[b]) / mx);  // largest bin = 100 % = 1
          }
        }
        cell.bins[b] = fitWithTables(states.data(), tidx.data(), states.size(), duration, periods,
                                     cos_t, sin_t, o);
      }
      const std::size_t d = done.fetch_add(1) + 1;
      if (worker == 0 && progress) progress(d, work.size());
    }
  });
  if (progress) progress(work.size(), work.size());
  return StefMap(std::move(cells), o.cell_size_m, o.order, o.radius_m, o.truncate_percent);
}

void writeStef(const std::string& path, const StefMap& map) {
  std::ostringstream out;
  out << kMagic << " 1\n";
  out << "# STeF-map: per cell 'x y' then for each of 8 heading bins (centred on k*45 deg): "
         "mean n_components {period_s amplitude phase_rad}*n\n";
  out << "cell_size_m " << io::formatDouble(map.cellSize()) << "\n";
  out << "order " << map.order() << "\n";
  if (map.truncatesPercent()) out << "truncate_percent 1\n";
  out << "cells " << map.cells().size() << "\n";
  for (const auto& c : map.cells()) {
    out << io::formatDouble(c.x_m) << ' ' << io::formatDouble(c.y_m);
    for (const auto& b : c.bins) {
      out << ' ' << io::formatDouble(b.mean) << ' ' << b.components.size();
      for (const auto& k : b.components)
        out << ' ' << io::formatDouble(k.period_s) << ' ' << io::formatDouble(k.amplitude) << ' '
            << io::formatDouble(k.phase_rad);
    }
    out << '\n';
  }
  io::writeFileAtomically(path, out.str());
}

StefMap readStef(const std::string& path, double radius_m) {
  io::LineReader reader(path);
  std::string line;
  auto fail = [&](const std::string& msg) -> ParseError {
    return ParseError(io::where(path, reader.lineNumber()) + msg);
  };
  std::optional<std::string> pending;  // a line read ahead and handed back
  auto nextLine = [&]() {
    if (pending) {
      line = std::move(*pending);
      pending.reset();
      return true;
    }
    while (reader.next(line)) {
      const auto first = line.find_first_not_of(" \t");
      if (first == std::string::npos || line[first] == '#') continue;
      return true;
    }
    return false;
  };
  if (!nextLine() || line.rfind(kMagic, 0) != 0)
    throw fail("not an lhmp-stef file (first line must be 'lhmp-stef 1')");
  {
    const auto f = io::splitFields(line, " \t", true);
    if (f.size() != 2 || f[1] != "1")
      throw fail("unsupported lhmp-stef version line '" + line + "'");
  }
  double cell_size = 0.0;
  long long order = -1, n_cells = -1;
  auto header = [&](const char* name) {
    if (!nextLine()) throw fail(std::string("missing header line '") + name + "'");
    const auto f = io::splitFields(line, " \t", true);
    if (f.size() != 2 || f[0] != name)
      throw fail(std::string("expected '") + name + " <value>', found '" + line + "'");
    return io::parseFiniteDouble(f[1], path, reader.lineNumber(), 2, name);
  };
  cell_size = header("cell_size_m");
  // Counts are checked before the conversion: casting a huge double to an integer is undefined.
  auto count = [&](const char* name) {
    const double v = header(name);
    if (!(v >= 0.0 && v <= 1e9 && v == std::floor(v)))
      throw fail(std::string(name) + " must be a whole number in [0, 1e9]");
    return static_cast<long long>(v);
  };
  order = count("order");
  // Optional: "truncate_percent 1" (StefOptions::truncate_percent) before the cell count.
  bool truncate = false;
  if (!nextLine()) throw fail("missing header line 'cells'");
  {
    const auto f = io::splitFields(line, " \t", true);
    if (f.size() == 2 && f[0] == "truncate_percent") {
      if (f[1] != "0" && f[1] != "1") throw fail("truncate_percent must be 0 or 1");
      truncate = f[1] == "1";
    } else {
      pending = line;
    }
  }
  n_cells = count("cells");
  if (!(cell_size > 0.0)) throw fail("cell_size_m must be > 0");
  if (order < 0 || n_cells < 0) throw fail("order and cells must be >= 0");
  std::vector<StefCell> cells;
  cells.reserve(static_cast<std::size_t>(std::min<long long>(n_cells, 1 << 20)));
  while (nextLine()) {
    const auto f = io::splitFields(line, " \t", true);
    const std::size_t ln = reader.lineNumber();
    std::size_t pos = 0;
    auto num = [&](const char* name) {
      if (pos >= f.size()) throw fail(std::string("line ends before field '") + name + "'");
      const double v = io::parseFiniteDouble(f[pos], path, ln, pos + 1, name);
      ++pos;
      return v;
    };
    StefCell c;
    c.x_m = num("x");
    c.y_m = num("y");
    for (int b = 0; b < kBins; ++b) {
      c.bins[b].mean = num("mean");
      const double n = num("n_components");
      if (n < 0 || n != std::floor(n) || n > 1000)
        throw fail("field " + std::to_string(pos) + " (n_components) must be a small integer");
      for (int k = 0; k < static_cast<int>(n); ++k) {
        FremenComponent fc;
        fc.period_s = num("period_s");
        fc.amplitude = num("amplitude");
        fc.phase_rad = num("phase_rad");
        if (!(fc.period_s > 0.0)) throw fail("period_s must be > 0");
        c.bins[b].components.push_back(fc);
      }
    }
    if (pos != f.size()) throw fail("unexpected extra fields after the 8 bins");
    cells.push_back(std::move(c));
  }
  if (static_cast<long long>(cells.size()) != n_cells)
    throw ParseError(path + ": header says " + std::to_string(n_cells) + " cells, found " +
                     std::to_string(cells.size()));
  return StefMap(std::move(cells), cell_size, static_cast<int>(order), radius_m, truncate);
}

void registerMapFormats() {
  static std::once_flag once;
  std::call_once(once, [] {
    io::MapFormat f;
    f.name = "lhmp-stef";
    f.description = "STeF-map with FreMEn models (lhmp::stef, docs/classical.md)";
    f.detect = [](const std::string&, const std::string& head) {
      return head.rfind(kMagic, 0) == 0;
    };
    f.load = [](const std::string& p, const io::MapLoadOptions& opt) {
      return std::shared_ptr<const MapOfDynamics>(
          std::make_shared<StefMap>(readStef(p, opt.radius_m)));
    };
    io::registerMapFormat(std::move(f));
  });
}

}  // namespace lhmp::stef
