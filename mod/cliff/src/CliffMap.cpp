#include "lhmp/cliff/CliffMap.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <limits>
#include <mutex>
#include <sstream>
#include <unordered_map>

#include "lhmp/io/ConfigBinding.hpp"
#include "lhmp/io/Manifest.hpp"
#include "lhmp/io/MapIO.hpp"
#include "lhmp/io/TextFile.hpp"
#include "lhmp/mod/Angles.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/Parallel.hpp"

namespace lhmp::cliff {
namespace {

using Key = std::pair<long long, long long>;

struct KeyHash {
  std::size_t operator()(const Key& k) const {
    return std::hash<long long>()(k.first * 1000003LL ^ k.second);
  }
};

// Calls f(i) for i in [0, n) on `threads` workers taking the next index from a shared counter
// (dense and sparse locations are interleaved in the grid, so static chunks balance badly). The
// results must be written to slot i only, so the output does not depend on the schedule.
// progress is called by whichever worker finishes an item and finds no other worker reporting
// (one call at a time; a worker descheduled on a loaded machine does not hold it up), so the
// counts it sees may arrive slightly out of order.
template <class F>
void dynamicFor(std::size_t n, int threads, F&& f, const ProgressFn& progress) {
  std::atomic<std::size_t> next{0};
  std::atomic<std::size_t> done{0};
  std::mutex reporting;
  const int t = std::max(1, std::min<int>(resolveThreads(threads), static_cast<int>(n)));
  parallelChunks(static_cast<std::size_t>(t), t, [&](std::size_t, std::size_t, int) {
    for (;;) {
      const std::size_t i = next.fetch_add(1);
      if (i >= n) break;
      f(i);
      const std::size_t d = done.fetch_add(1) + 1;
      if (progress && reporting.try_lock()) {
        std::lock_guard<std::mutex> held(reporting, std::adopt_lock);
        progress(d, n);
      }
    }
  });
  if (progress) progress(n, n);
}

MapLocation makeLocation(const Key& key, double step, const std::vector<MixtureComponent>& comps) {
  MapLocation loc;
  loc.x_m = static_cast<double>(key.first) * step;
  loc.y_m = static_cast<double>(key.second) * step;
  loc.observation_ratio = 1.0;
  for (const auto& c : comps) {
    RawComponent r;
    r.weight = c.weight;
    r.mean_speed_mps = c.mean(0);
    r.mean_heading_rad = c.mean(1);
    r.covariance = c.covariance;
    loc.components.push_back(r);
  }
  return loc;
}

std::vector<VelocityPoint> pointsOf(const std::vector<VelocitySample>& samples,
                                    const std::vector<std::size_t>& idx, int heading_decimals) {
  std::vector<VelocityPoint> pts;
  pts.reserve(idx.size());
  const double scale = heading_decimals >= 0 ? std::pow(10.0, heading_decimals) : 0.0;
  for (const std::size_t i : idx) {
    double t = wrapTo2Pi(samples[i].heading_rad);
    if (heading_decimals >= 0) t = std::nearbyint(t * scale) / scale;
    pts.emplace_back(samples[i].speed_mps, t);
  }
  return pts;
}

// Rounds the component parameters to `decimals` (−1: unchanged).
void roundComponents(std::vector<MixtureComponent>& comps, int decimals) {
  if (decimals < 0) return;
  const double scale = std::pow(10.0, decimals);
  auto r = [scale](double v) { return std::nearbyint(v * scale) / scale; };
  for (auto& c : comps) {
    c.weight = r(c.weight);
    c.mean(0) = r(c.mean(0));
    c.mean(1) = r(c.mean(1));
    for (int i = 0; i < 4; ++i) c.covariance(i / 2, i % 2) = r(c.covariance(i / 2, i % 2));
  }
}

// The extent of the samples' finite positions (n of them; n = 0: none, x0 > x1).
struct SampleExtent {
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  std::size_t n = 0;
};
SampleExtent sampleExtent(const std::vector<VelocitySample>& samples,
                          const std::vector<std::size_t>* subset) {
  SampleExtent e;
  const std::size_t m = subset ? subset->size() : samples.size();
  for (std::size_t q = 0; q < m; ++q) {
    const auto& s = samples[subset ? (*subset)[q] : q];
    if (!std::isfinite(s.x_m) || !std::isfinite(s.y_m)) continue;
    e.x0 = std::min(e.x0, s.x_m);
    e.x1 = std::max(e.x1, s.x_m);
    e.y0 = std::min(e.y0, s.y_m);
    e.y1 = std::max(e.y1, s.y_m);
    ++e.n;
  }
  return e;
}

// Limits of the grid a build may gather onto, checked before any location is allocated: the
// grid over the data's extent widened by the radius (the same 5e7 as export's and render's grids)
// and the grid locations all samples visit together (each sample reaches the (2r/step + 1)^2
// multiples of the step around it; 5e8 visits bound the member lists to about 4 GB).
constexpr double kMaxGridLocations = 5e7;
constexpr double kMaxSampleVisits = 5e8;

void requireGridFits(const std::vector<VelocitySample>& samples,
                     const std::vector<std::size_t>* subset, double step, double radius) {
  const SampleExtent e = sampleExtent(samples, subset);
  const double x0 = e.x0, x1 = e.x1, y0 = e.y0, y1 = e.y1;
  const std::size_t n = e.n;
  if (n == 0) return;
  // In double: a tiny step over a wide extent must not overflow an integer.
  const double nx = std::floor((x1 - x0 + 2 * radius) / step) + 1;
  const double ny = std::floor((y1 - y0 + 2 * radius) / step) + 1;
  if (!(nx * ny <= kMaxGridLocations))
    throw InvalidArgument(validate::message(
        "cliff.grid_step_m", validate::show(step),
        "the grid over the data (x " + formatNumber(x0) + " .. " + formatNumber(x1) + ", y " +
            formatNumber(y0) + " .. " + formatNumber(y1) + " m, widened by cliff.radius_m = " +
            formatNumber(radius) + ") has " + formatNumber(nx) + " x " + formatNumber(ny) + " = " +
            formatNumber(nx * ny) + " locations; at most 5e7: choose a larger cliff.grid_step_m"));
  const double per_sample = std::pow(std::floor(2 * radius / step) + 1, 2);
  if (!(per_sample * static_cast<double>(n) <= kMaxSampleVisits))
    throw InvalidArgument(validate::message(
        "cliff.radius_m", validate::show(radius),
        "with cliff.grid_step_m = " + formatNumber(step) + " each sample reaches up to " +
            formatNumber(per_sample) + " grid locations, " +
            formatNumber(per_sample * static_cast<double>(n)) + " for the " + std::to_string(n) +
            " samples; at most 5e8: choose a smaller radius or a larger step"));
}

}  // namespace

const io::Fields<CliffMapOptions>& CliffMapOptions::fields() {
  using O = CliffMapOptions;
  static const auto f =
      io::Fields<O>("cliff")
          .field("grid_step_m", &O::grid_step_m, "locations at integer multiples of the step [m]",
                 Rule::positive())
          .field("radius_m", &O::radius_m, "a location collects the samples within this [m]",
                 Rule::positive())
          .field("min_samples", &O::min_samples, "a location needs at least this many samples",
                 Rule::atLeast(1))
          .choice("grid_extent", &O::grid_extent,
                  "radius: every multiple of the step near a sample; bounding_box: only those in "
                  "[floor(min), ceil(max)) of the data per axis",
                  io::Choices<GridExtent>{{"radius", GridExtent::kRadius},
                                          {"bounding_box", GridExtent::kBoundingBox}})
          .field("heading_decimals", &O::heading_decimals,
                 "headings are rounded to this many decimals before fitting (-1: not)",
                 Rule::closed(-1, 12))
          .embed(&O::fit, CliffFitOptions::fields());
  return f;
}

void CliffMapOptions::validate() const { fields().check(*this); }

const io::Fields<SequenceOptions>& SequenceOptions::fields() {
  using O = SequenceOptions;
  static const auto f =
      io::Fields<O>("sequence")
          .choice("time_base", &O::time_base,
                  "hour_of_day: intervals of the local day; absolute: of the data's clock",
                  io::Choices<TimeBase>{{"hour_of_day", TimeBase::kHourOfDay},
                                        {"absolute", TimeBase::kAbsolute}})
          .field("utc_offset_h", &O::utc_offset_h, "local time = UTC + offset [h]",
                 Rule::closed(-24, 24))
          .field("interval_s", &O::interval_s, "interval length [s]; divides 86400 for hour_of_day",
                 Rule::positive())
          .field("origin_s", &O::origin_s, "absolute: intervals start at origin + k·interval [s]",
                 Rule::finite());
  return f;
}

void SequenceOptions::validate() const {
  fields().check(*this);
  if (time_base == TimeBase::kHourOfDay) {
    const double k = 86400.0 / interval_s;
    validate::require(std::abs(k - std::round(k)) <= 1e-9, "sequence.interval_s", interval_s,
                      "must divide 86400 for time_base hour_of_day");
  }
}

const io::Fields<OnlineCliffOptions>& OnlineCliffOptions::fields() {
  using O = OnlineCliffOptions;
  static const auto f =
      io::Fields<O>("online")
          .field("decay", &O::decay, "importance s <- decay · s before each batch",
                 Rule::openClosed(0, 1))
          .field("novelty_threshold", &O::novelty_threshold,
                 "a batch below this likelihood sum gets a fresh fit", Rule::nonNegative())
          .field("min_eigenvalue", &O::min_eigenvalue,
                 "covariance eigenvalues are kept >= this after each update", Rule::positive())
          .choice("fit_state", &O::fit_state,
                  "statistics: parameters re-derived from the statistics after a fit, novelty "
                  "fits blend them; parameters: the fitted parameters kept, statistics = the "
                  "batch E-step",
                  io::Choices<O::FitState>{{"statistics", O::FitState::kStatistics},
                                           {"parameters", O::FitState::kParameters}})
          .choice("empty_cells", &O::empty_cells,
                  "drop: a location whose fit found nothing is forgotten; keep: it keeps its "
                  "importance",
                  io::Choices<O::EmptyCells>{{"drop", O::EmptyCells::kDrop},
                                             {"keep", O::EmptyCells::kKeep}})
          .field("state_decimals", &O::state_decimals,
                 "parameters rounded to this many decimals after every update (-1: not)",
                 Rule::closed(-1, 12))
          .choice("motion_ratio", &O::motion_ratio,
                  "importance: s / max s; count: cumulative sample count / the largest",
                  io::Choices<O::MotionRatio>{{"importance", O::MotionRatio::kImportance},
                                              {"count", O::MotionRatio::kCount}});
  return f;
}

void OnlineCliffOptions::validate() const {
  map.validate();
  fields().check(*this);
}

void GridBounds::cover(const std::vector<VelocitySample>& samples,
                       const std::vector<std::size_t>* subset, double step) {
  const SampleExtent e = sampleExtent(samples, subset);
  const double x0 = e.x0, x1 = e.x1, y0 = e.y0, y1 = e.y1;
  if (!(x0 <= x1)) return;
  auto lo = [step](double v) { return static_cast<long long>(std::floor(v / step)); };
  auto hi = [step](double v) { return static_cast<long long>(std::ceil(v / step)); };
  long long a0 = lo(x0), a1 = hi(x1), b0 = lo(y0), b1 = hi(y1);
  if (valid) {
    a0 = std::min(a0, ix0);
    a1 = std::max(a1, ix1);
    b0 = std::min(b0, iy0);
    b1 = std::max(b1, iy1);
  }
  // One row or column of centres where the data span no step (online-mod adds one step).
  if (a0 == a1) ++a1;
  if (b0 == b1) ++b1;
  ix0 = a0;
  ix1 = a1;
  iy0 = b0;
  iy1 = b1;
  valid = true;
}

GridGather gatherOnGrid(const std::vector<VelocitySample>& samples,
                        const std::vector<std::size_t>* subset, double step, double radius,
                        const GridBounds* bounds) {
  std::unordered_map<Key, std::size_t, KeyHash> index;
  std::vector<Key> keys;
  std::vector<std::vector<std::size_t>> members;
  const double r2 = radius * radius;
  const std::size_t n = subset ? subset->size() : samples.size();
  for (std::size_t q = 0; q < n; ++q) {
    const std::size_t i = subset ? (*subset)[q] : q;
    const double x = samples[i].x_m, y = samples[i].y_m;
    if (!std::isfinite(x) || !std::isfinite(y)) continue;
    const auto ix0 = static_cast<long long>(std::ceil((x - radius) / step));
    const auto ix1 = static_cast<long long>(std::floor((x + radius) / step));
    const auto iy0 = static_cast<long long>(std::ceil((y - radius) / step));
    const auto iy1 = static_cast<long long>(std::floor((y + radius) / step));
    for (long long ix = ix0; ix <= ix1; ++ix)
      for (long long iy = iy0; iy <= iy1; ++iy) {
        if (bounds &&
            (ix < bounds->ix0 || ix >= bounds->ix1 || iy < bounds->iy0 || iy >= bounds->iy1))
          continue;
        const double dx = static_cast<double>(ix) * step - x;
        const double dy = static_cast<double>(iy) * step - y;
        if (dx * dx + dy * dy > r2) continue;
        auto [it, inserted] = index.emplace(Key{ix, iy}, keys.size());
        if (inserted) {
          keys.push_back({ix, iy});
          members.emplace_back();
        }
        members[it->second].push_back(i);
      }
  }
  std::vector<std::size_t> order(keys.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return keys[a] < keys[b]; });
  GridGather g;
  g.cells.reserve(keys.size());
  g.members.reserve(keys.size());
  for (const std::size_t o : order) {
    g.cells.push_back(keys[o]);
    g.members.push_back(std::move(members[o]));
  }
  return g;
}

std::vector<MapLocation> buildCliffMap(const std::vector<VelocitySample>& samples,
                                       const CliffMapOptions& options, int threads,
                                       const std::vector<std::size_t>* subset,
                                       const ProgressFn& progress) {
  options.validate();
  requireGridFits(samples, subset, options.grid_step_m, options.radius_m);
  GridBounds bounds;
  if (options.grid_extent == GridExtent::kBoundingBox)
    bounds.cover(samples, subset, options.grid_step_m);
  GridGather g = gatherOnGrid(samples, subset, options.grid_step_m, options.radius_m,
                              options.grid_extent == GridExtent::kBoundingBox ? &bounds : nullptr);
  std::vector<std::size_t> work;
  for (std::size_t i = 0; i < g.cells.size(); ++i)
    if (static_cast<int>(g.members[i].size()) >= options.min_samples) work.push_back(i);
  std::vector<std::vector<MixtureComponent>> fits(work.size());
  dynamicFor(
      work.size(), threads,
      [&](std::size_t w) {
        fits[w] = fitCliffMixture(pointsOf(samples, g.members[work[w]], options.heading_decimals),
                                  options.fit);
      },
      progress);
  std::vector<MapLocation> out;
  double max_count = 0.0;
  for (std::size_t w = 0; w < work.size(); ++w)
    if (!fits[w].empty())
      max_count = std::max(max_count, static_cast<double>(g.members[work[w]].size()));
  for (std::size_t w = 0; w < work.size(); ++w) {
    if (fits[w].empty()) continue;
    MapLocation loc = makeLocation(g.cells[work[w]], options.grid_step_m, fits[w]);
    loc.motion_ratio = static_cast<double>(g.members[work[w]].size()) / max_count;
    out.push_back(std::move(loc));
  }
  return out;
}

std::vector<TimeInterval> splitIntoIntervals(const std::vector<VelocitySample>& samples,
                                             const SequenceOptions& o) {
  o.validate();
  std::map<long long, TimeInterval> bins;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const double t = samples[i].t_s;
    if (!std::isfinite(t)) continue;
    long long k;
    if (o.time_base == TimeBase::kHourOfDay) {
      double local = std::fmod(t + 3600.0 * o.utc_offset_h, 86400.0);
      if (local < 0.0) local += 86400.0;
      k = static_cast<long long>(std::floor(local / o.interval_s));
      const long long per_day = std::llround(86400.0 / o.interval_s);
      k = std::min(k, per_day - 1);
    } else {
      k = static_cast<long long>(std::floor((t - o.origin_s) / o.interval_s));
    }
    auto [it, inserted] = bins.try_emplace(k);
    if (inserted) {
      if (o.time_base == TimeBase::kHourOfDay) {
        it->second.start = static_cast<double>(k) * o.interval_s / 3600.0;
        it->second.end = static_cast<double>(k + 1) * o.interval_s / 3600.0;
      } else {
        it->second.start = o.origin_s + static_cast<double>(k) * o.interval_s;
        it->second.end = o.origin_s + static_cast<double>(k + 1) * o.interval_s;
      }
    }
    it->second.samples.push_back(i);
  }
  std::vector<TimeInterval> out;
  for (auto& [k, v] : bins) out.push_back(std::move(v));
  return out;
}

std::vector<SequenceMap> buildCliffSequence(const std::vector<VelocitySample>& samples,
                                            const CliffMapOptions& map_options,
                                            const SequenceOptions& sequence, int threads,
                                            const ProgressFn& progress) {
  map_options.validate();
  const auto intervals = splitIntoIntervals(samples, sequence);
  std::vector<SequenceMap> out;
  for (std::size_t k = 0; k < intervals.size(); ++k) {
    SequenceMap m;
    m.start = intervals[k].start;
    m.end = intervals[k].end;
    m.locations = buildCliffMap(samples, map_options, threads, &intervals[k].samples);
    out.push_back(std::move(m));
    if (progress) progress(k + 1, intervals.size());
  }
  return out;
}

// ---- Online CLiFF-map -----------------------------------------------------------------------

OnlineCliffMap::OnlineCliffMap(OnlineCliffOptions options) : options_(std::move(options)) {
  options_.validate();
}

namespace {

// Parameters from statistics: μ = S/N, Σ = T/N − μμᵀ, then μ_θ re-wrapped into [0, 2π) with the
// angular parts of S and T shifted alike, and Σ's eigenvalues kept ≥ min_eig (T adjusted so the
// statistics reproduce the repaired Σ).
void parametersFromStats(std::vector<MixtureComponent>& comps, std::vector<SufficientStats>& stats,
                         double min_eig) {
  std::vector<MixtureComponent> kc;
  std::vector<SufficientStats> ks;
  double total = 0.0;
  for (std::size_t j = 0; j < comps.size(); ++j)
    if (stats[j].n > 1e-12 && stats[j].s.allFinite() && stats[j].t.allFinite()) total += stats[j].n;
  for (std::size_t j = 0; j < comps.size(); ++j) {
    SufficientStats st = stats[j];
    if (!(st.n > 1e-12) || !st.s.allFinite() || !st.t.allFinite()) continue;
    Eigen::Vector2d mu = st.s / st.n;
    const double shift = kTwoPi * std::floor(mu(1) / kTwoPi);
    if (shift != 0.0) {
      // x_θ → x_θ − c for every sample: S_θ −= cN, T_θθ −= 2cS_θ − c²N, T_ρθ −= cS_ρ.
      const double c = shift;
      st.t(1, 1) += -2.0 * c * st.s(1) + c * c * st.n;
      st.t(0, 1) -= c * st.s(0);
      st.t(1, 0) = st.t(0, 1);
      st.s(1) -= c * st.n;
      mu = st.s / st.n;
    }
    Eigen::Matrix2d cov = st.t / st.n - mu * mu.transpose();
    cov(0, 1) = cov(1, 0) = 0.5 * (cov(0, 1) + cov(1, 0));
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov);
    Eigen::Vector2d ev = es.eigenvalues();
    if (ev(0) < min_eig || ev(1) < min_eig) {
      ev = ev.cwiseMax(min_eig);
      cov = es.eigenvectors() * ev.asDiagonal() * es.eigenvectors().transpose();
      cov(0, 1) = cov(1, 0) = 0.5 * (cov(0, 1) + cov(1, 0));
      st.t = st.n * (cov + mu * mu.transpose());
    }
    MixtureComponent c;
    c.weight = st.n / total;
    c.mean = mu;
    c.mean(1) = wrapTo2Pi(mu(1));  // already in [0, 2π) up to rounding
    c.covariance = cov;
    kc.push_back(c);
    ks.push_back(st);
  }
  comps = std::move(kc);
  stats = std::move(ks);
}

}  // namespace

bool OnlineCliffMap::updateCell(Cell& cell, const std::vector<VelocityPoint>& batch,
                                const OnlineCliffOptions& o) {
  const double n = static_cast<double>(batch.size());
  const bool keep_params = o.fit_state == OnlineCliffOptions::FitState::kParameters;
  const bool zero = o.map.fit.zero_below_eps;
  cell.count += n;
  if (cell.components.empty()) {
    // A first batch, or (EmptyCells::kKeep) a location whose fits have found nothing so far: its
    // importance decays like any other before the batch is added.
    const double s = cell.seen ? o.decay * cell.importance : 0.0;
    cell.seen = true;
    cell.importance = s + n;
    auto fit = fitCliffMixture(batch, o.map.fit);
    if (fit.empty()) return false;
    cell.components = fit;
    cell.stats = eStepStatistics(batch, cell.components, nullptr, zero);
    if (!keep_params) parametersFromStats(cell.components, cell.stats, o.min_eigenvalue);
    roundComponents(cell.components, o.state_decimals);
    return false;
  }
  cell.importance *= o.decay;
  const double s = cell.importance;
  double density = 0.0;
  auto batch_stats = eStepStatistics(batch, cell.components, &density, zero);
  if (density < o.novelty_threshold) {
    auto fresh = fitCliffMixture(batch, o.map.fit);
    if (keep_params) {
      // The old components keep their parameters and share s / (s + n) of the weight, the fresh
      // fit's share n / (s + n) (an empty fresh fit leaves the old weights summing below 1); the
      // statistics are the batch's E-step of the combined mixture.
      roundComponents(fresh, o.state_decimals);
      auto scale = [](std::vector<MixtureComponent>& cs, double share) {
        double total = 0.0;
        for (const auto& c : cs) total += c.weight;
        if (total > 0.0)
          for (auto& c : cs) c.weight *= share / total;
      };
      scale(cell.components, s / (s + n));
      scale(fresh, n / (s + n));
      cell.components.insert(cell.components.end(), fresh.begin(), fresh.end());
      cell.stats = eStepStatistics(batch, cell.components, nullptr, zero);
      cell.importance = s + n;
      return !fresh.empty();
    }
    if (!fresh.empty()) {
      auto fresh_stats = eStepStatistics(batch, fresh, nullptr, zero);
      const double a = s / (s + n), b = n / (s + n);
      for (auto& st : cell.stats) {
        st.n *= a;
        st.s *= a;
        st.t *= a;
      }
      for (auto& st : fresh_stats) {
        st.n *= b;
        st.s *= b;
        st.t *= b;
      }
      cell.components.insert(cell.components.end(), fresh.begin(), fresh.end());
      cell.stats.insert(cell.stats.end(), fresh_stats.begin(), fresh_stats.end());
      parametersFromStats(cell.components, cell.stats, o.min_eigenvalue);
      roundComponents(cell.components, o.state_decimals);
      cell.importance = s + n;
      return true;
    }
  }
  const double gamma = n / (s + n);
  for (std::size_t j = 0; j < cell.stats.size(); ++j) {
    auto& st = cell.stats[j];
    const auto& nw = batch_stats[j];
    st.n += gamma * (nw.n - st.n);
    st.s += gamma * (nw.s - st.s);
    st.t += gamma * (nw.t - st.t);
  }
  parametersFromStats(cell.components, cell.stats, o.min_eigenvalue);
  roundComponents(cell.components, o.state_decimals);
  cell.importance = s + n;
  return false;
}

OnlineUpdateSummary OnlineCliffMap::update(const std::vector<VelocitySample>& samples,
                                           const std::vector<std::size_t>* subset, int threads) {
  requireGridFits(samples, subset, options_.map.grid_step_m, options_.map.radius_m);
  const bool boxed = options_.map.grid_extent == GridExtent::kBoundingBox;
  if (boxed) bounds_.cover(samples, subset, options_.map.grid_step_m);
  GridGather g = gatherOnGrid(samples, subset, options_.map.grid_step_m, options_.map.radius_m,
                              boxed ? &bounds_ : nullptr);
  OnlineUpdateSummary summary;
  // Make sure every location with enough data has a cell, then update those in parallel (each
  // cell is touched by one worker only) and decay the rest.
  std::vector<Cell*> targets(g.cells.size(), nullptr);
  std::vector<char> was_new(g.cells.size(), 0);
  for (std::size_t i = 0; i < g.cells.size(); ++i) {
    if (static_cast<int>(g.members[i].size()) < options_.map.min_samples) continue;
    auto [it, inserted] = cells_.try_emplace(g.cells[i]);
    targets[i] = &it->second;
    was_new[i] = it->second.components.empty() ? 1 : 0;
  }
  std::vector<char> novel(g.cells.size(), 0);
  dynamicFor(g.cells.size(), threads,
             [&](std::size_t i) {
               if (!targets[i]) return;
               novel[i] = updateCell(*targets[i],
                                     pointsOf(samples, g.members[i], options_.map.heading_decimals),
                                     options_)
                              ? 1
                              : 0;
             },
             {});
  std::map<Key, char> touched;
  for (std::size_t i = 0; i < g.cells.size(); ++i) {
    if (!targets[i]) continue;
    touched[g.cells[i]] = 1;
    if (was_new[i])
      ++summary.created;
    else if (novel[i])
      ++summary.novel;
    else
      ++summary.updated;
  }
  for (auto it = cells_.begin(); it != cells_.end();) {
    if (it->second.components.empty() &&
        options_.empty_cells == OnlineCliffOptions::EmptyCells::kDrop) {
      it = cells_.erase(it);  // a first batch whose fit found nothing
      continue;
    }
    if (!touched.count(it->first)) {
      it->second.importance *= options_.decay;
      ++summary.decayed;
    }
    ++it;
  }
  for (std::size_t i = 0; i < g.cells.size(); ++i)
    if (!targets[i] && cells_.count(g.cells[i])) ++summary.too_few;
  return summary;
}

std::vector<MapLocation> OnlineCliffMap::locations() const {
  std::vector<MapLocation> out;
  const bool by_count = options_.motion_ratio == OnlineCliffOptions::MotionRatio::kCount;
  auto ratio = [by_count](const Cell& c) { return by_count ? c.count : c.importance; };
  double max_s = 0.0;
  for (const auto& [k, c] : cells_)
    if (!c.components.empty()) max_s = std::max(max_s, ratio(c));
  for (const auto& [k, c] : cells_) {
    if (c.components.empty()) continue;
    MapLocation loc = makeLocation(k, options_.map.grid_step_m, c.components);
    loc.motion_ratio = max_s > 0.0 ? ratio(c) / max_s : 0.0;
    out.push_back(std::move(loc));
  }
  return out;
}

std::vector<SequenceMap> buildOnlineCliffSequence(const std::vector<VelocitySample>& samples,
                                                  const OnlineCliffOptions& options,
                                                  const SequenceOptions& sequence, int threads,
                                                  const ProgressFn& progress) {
  OnlineCliffMap online(options);
  const auto intervals = splitIntoIntervals(samples, sequence);
  std::vector<SequenceMap> out;
  for (std::size_t k = 0; k < intervals.size(); ++k) {
    online.update(samples, &intervals[k].samples, threads);
    SequenceMap m;
    m.start = intervals[k].start;
    m.end = intervals[k].end;
    m.locations = online.locations();
    out.push_back(std::move(m));
    if (progress) progress(k + 1, intervals.size());
  }
  return out;
}

void writeDiscreteSequence(const std::string& manifest_path, const SequenceOptions& sequence,
                           const std::vector<SequenceMap>& maps) {
  namespace fs = std::filesystem;
  if (maps.empty()) throw InvalidArgument("writeDiscreteSequence: no map to write");
  const fs::path manifest(manifest_path);
  const fs::path dir = manifest.has_parent_path() ? manifest.parent_path() : fs::path(".");
  const std::string stem = manifest.stem().string();
  io::Manifest out;
  out.time_base = sequence.time_base;
  out.utc_offset_h = sequence.utc_offset_h;
  for (std::size_t i = 0; i < maps.size(); ++i) {
    const std::string name = stem + "." + std::to_string(i) + ".lhmp";
    io::writeLhmpDiscrete((dir / name).string(), maps[i].locations);
    out.maps.push_back({maps[i].start, maps[i].end, name, "lhmp-discrete"});
  }
  io::writeManifest(manifest_path, out);
}

}  // namespace lhmp::cliff
