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

NllSummary summarise(const std::vector<SampleNll>& scores) {
  return summarise(scores, std::vector<bool>(scores.size(), true));
}

NllSummary summarise(const std::vector<SampleNll>& scores, const std::vector<bool>& mask) {
  if (mask.size() != scores.size()) throw InvalidArgument("summarise: mask size differs");
  NllSummary s;
  long double sum = 0.0L;
  for (std::size_t i = 0; i < scores.size(); ++i) {
    if (!mask[i]) continue;
    ++s.n;
    sum += scores[i].nll;
    if (!scores[i].found) ++s.not_found;
    if (!scores[i].time_covered) ++s.time_fallback;
  }
  if (s.n == 0) return s;
  s.nll_mean = static_cast<double>(sum / s.n);
  long double ss = 0.0L;
  for (std::size_t i = 0; i < scores.size(); ++i)
    if (mask[i]) ss += (scores[i].nll - s.nll_mean) * (scores[i].nll - s.nll_mean);
  s.nll_std = std::sqrt(static_cast<double>(ss / s.n));
  return s;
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
