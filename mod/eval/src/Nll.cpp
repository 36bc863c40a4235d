#include "lhmp/eval/Nll.hpp"

#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <string>

#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/Parallel.hpp"

namespace lhmp::eval {

std::vector<SampleNll> scoreSamples(const MapOfDynamics& map,
                                    const std::vector<VelocitySample>& samples, int threads) {
  std::vector<SampleNll> out(samples.size());
  scoreEach(
      map, samples.size(), threads,
      [&](std::size_t i, double& x, double& y, double& t, Velocity& v) {
        const auto& s = samples[i];
        x = s.x_m, y = s.y_m, t = s.t_s, v = Velocity{s.speed_mps, s.heading_rad};
      },
      [&](std::size_t i, const SampleNll& r) { out[i] = r; });
  return out;
}

namespace {

// The one summary code path: summarise() and ScoreStream both call it, so that a streamed
// evaluation gives the whole-vector numbers to the last digit. nll(i), found(i), covered(i) and
// keep(i) describe sample i of n; sums in long double, in index order, the std (ddof 0) from a
// second pass around the rounded mean.
template <class Nll, class Found, class Covered, class Keep>
NllSummary summariseOver(std::size_t n, const Nll& nll, const Found& found, const Covered& covered,
                         const Keep& keep) {
  NllSummary s;
  long double sum = 0.0L;
  for (std::size_t i = 0; i < n; ++i) {
    if (!keep(i)) continue;
    ++s.n;
    sum += nll(i);
    if (!found(i)) ++s.not_found;
    if (!covered(i)) ++s.time_fallback;
  }
  if (s.n == 0) return s;
  s.nll_mean = static_cast<double>(sum / s.n);
  long double ss = 0.0L;
  for (std::size_t i = 0; i < n; ++i)
    if (keep(i)) ss += (nll(i) - s.nll_mean) * (nll(i) - s.nll_mean);
  s.nll_std = std::sqrt(static_cast<double>(ss / s.n));
  return s;
}

constexpr std::uint8_t kCovered = 0x80, kFound = 0x40, kLabel = 0x3f;

}  // namespace

NllSummary summarise(const std::vector<SampleNll>& scores) {
  return summarise(scores, std::vector<bool>(scores.size(), true));
}

NllSummary summarise(const std::vector<SampleNll>& scores, const std::vector<bool>& mask) {
  if (mask.size() != scores.size()) throw InvalidArgument("summarise: mask size differs");
  return summariseOver(
      scores.size(), [&](std::size_t i) { return scores[i].nll; },
      [&](std::size_t i) { return scores[i].found; },
      [&](std::size_t i) { return scores[i].time_covered; },
      [&](std::size_t i) { return static_cast<bool>(mask[i]); });
}

void ScoreStream::add(const SampleNll& s, int label) {
  if (label < 0 || label > kMaxLabel)
    throw InvalidArgument("ScoreStream: label " + std::to_string(label) + "; must be 0.." +
                          std::to_string(kMaxLabel));
  const std::size_t k = n_ & (kBlock - 1);
  if (k == 0) blocks_.emplace_back(new Block);  // default-initialised: no page touched yet
  Block& b = *blocks_.back();
  b.nll[k] = s.nll;
  b.code[k] =
      static_cast<std::uint8_t>((s.time_covered ? kCovered : 0) | (s.found ? kFound : 0) | label);
  ++n_;
}

NllSummary ScoreStream::all() const {
  return summariseOver(
      n_, [&](std::size_t i) { return nll(i); },
      [&](std::size_t i) { return (code(i) & kFound) != 0; },
      [&](std::size_t i) { return (code(i) & kCovered) != 0; }, [](std::size_t) { return true; });
}

NllSummary ScoreStream::timeCovered() const {
  return summariseOver(
      n_, [&](std::size_t i) { return nll(i); },
      [&](std::size_t i) { return (code(i) & kFound) != 0; },
      [&](std::size_t i) { return (code(i) & kCovered) != 0; },
      [&](std::size_t i) { return (code(i) & kCovered) != 0; });
}

std::vector<std::pair<int, NllSummary>> ScoreStream::byLabel() const {
  bool seen[kMaxLabel + 1] = {};
  for (std::size_t i = 0; i < n_; ++i) seen[code(i) & kLabel] = true;
  std::vector<std::pair<int, NllSummary>> out;
  for (int l = 0; l <= kMaxLabel; ++l)
    if (seen[l])
      out.emplace_back(l, summariseOver(
                              n_, [&](std::size_t i) { return nll(i); },
                              [&](std::size_t i) { return (code(i) & kFound) != 0; },
                              [&](std::size_t i) { return (code(i) & kCovered) != 0; },
                              [&](std::size_t i) { return (code(i) & kLabel) == l; }));
  return out;
}

PairedComparison comparePaired(const std::vector<double>& ours,
                               const std::vector<double>& baseline) {
  if (ours.size() != baseline.size())
    throw InvalidArgument("paired comparison: " + std::to_string(ours.size()) + " vs " +
                          std::to_string(baseline.size()) + " samples; must be equal");
  if (ours.size() < 2) throw InvalidArgument("paired comparison needs at least 2 samples");
  PairedComparison c;
  c.n = ours.size();
  long double sum = 0.0L;
  for (std::size_t i = 0; i < c.n; ++i) sum += baseline[i] - ours[i];
  c.diff_mean = static_cast<double>(sum / c.n);
  long double ss = 0.0L;
  for (std::size_t i = 0; i < c.n; ++i) {
    const long double d = (baseline[i] - ours[i]) - c.diff_mean;
    ss += d * d;
  }
  c.diff_std = std::sqrt(static_cast<double>(ss / (c.n - 1)));
  const double se = c.diff_std / std::sqrt(static_cast<double>(c.n));
  const boost::math::students_t dist(static_cast<double>(c.n - 1));
  if (se == 0.0) {
    c.ci95_low = c.ci95_high = c.diff_mean;
    c.p_value = c.diff_mean > 0 ? 0.0 : (c.diff_mean < 0 ? 1.0 : 0.5);
    return c;
  }
  const double tcrit = boost::math::quantile(dist, 0.975);
  c.ci95_low = c.diff_mean - tcrit * se;
  c.ci95_high = c.diff_mean + tcrit * se;
  c.p_value = boost::math::cdf(boost::math::complement(dist, c.diff_mean / se));
  return c;
}

}  // namespace lhmp::eval
