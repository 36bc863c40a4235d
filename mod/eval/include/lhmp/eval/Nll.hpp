#pragma once
// The NLL evaluation protocol (docs/math.md) and the paired comparison of two methods.

#include <cstddef>
#include <vector>

#include "lhmp/mod/Data.hpp"
#include "lhmp/mod/MapOfDynamics.hpp"

namespace lhmp::eval {

/// The score of one test sample.
struct SampleNll {
  double nll = 0.0;          ///< −log max(p(v), 1e−12); 27.631 where the map has no answer
  bool found = true;         ///< false where the map had no information (scored 27.631)
  bool time_covered = true;  ///< false where a time-indexed map answered from another interval
};

struct NllSummary {
  std::size_t n = 0;
  double nll_mean = 0.0;
  double nll_std = 0.0;  ///< over samples, ddof 0
  std::size_t not_found = 0;
  std::size_t time_fallback = 0;  ///< samples at a time with no map of its own
};

/// Scores every sample (in order) with the map, on `threads` threads (0 = all cores). The result
/// does not depend on the thread count.
std::vector<SampleNll> scoreSamples(const MapOfDynamics& map,
                                    const std::vector<VelocitySample>& samples, int threads = 0);

/// Mean and std (ddof 0) of the scores, with the counts.
NllSummary summarise(const std::vector<SampleNll>& scores);
/// The same over a subset (mask[i] true keeps sample i).
NllSummary summarise(const std::vector<SampleNll>& scores, const std::vector<bool>& mask);

/// Paired comparison on the same samples: d_i = baseline_i − ours_i (positive = ours better).
struct PairedComparison {
  std::size_t n = 0;
  double diff_mean = 0.0;
  double diff_std = 0.0;  ///< ddof 1
  double ci95_low = 0.0;  ///< mean ± t_{0.975, n−1} · std / √n
  double ci95_high = 0.0;
  double p_value = 1.0;  ///< one-sided paired t-test of mean(d) > 0
};

/// Throws InvalidArgument if the sizes differ or n < 2. With zero variance the CI collapses to the
/// mean and p is 0 (mean > 0), 1 (mean < 0) or 0.5 (mean = 0).
PairedComparison comparePaired(const std::vector<double>& ours,
                               const std::vector<double>& baseline);

}  // namespace lhmp::eval
