#pragma once
// The NLL evaluation protocol (docs/math.md) and the paired comparison of two methods.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include "lhmp/mod/Data.hpp"
#include "lhmp/mod/MapOfDynamics.hpp"
#include "lhmp/mod/Parallel.hpp"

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

/// The score of one sample: the map's floored log-likelihood, 27.631 where it has no answer.
inline SampleNll scoreSample(const MapOfDynamics& map, double x_m, double y_m, double t_s,
                             const Velocity& v) {
  const auto ll = map.logLikelihood(x_m, y_m, t_s, v);
  SampleNll r;
  r.found = ll.has_value();
  r.nll = ll ? -*ll : DensityFloors::kMaxNll;
  r.time_covered = map.coversTime(t_s);
  return r;
}

/// Below this many samples per thread, starting threads costs more than it saves.
inline constexpr std::size_t kMinSamplesPerThread = 4096;

/// The loop of scoreSamples over any row source, for callers whose samples are not
/// VelocitySamples (the Python module's arrays): emit(i, scoreSample(map, x, y, t, v)) for every
/// i in [0, n), where at(i, x, y, t, v) fills row i; on `threads` threads (0 = all cores; one
/// below 2 · kMinSamplesPerThread samples). Both callbacks are called concurrently for distinct i.
template <class At, class Emit>
void scoreEach(const MapOfDynamics& map, std::size_t n, int threads, const At& at,
               const Emit& emit) {
  const int t = n < 2 * kMinSamplesPerThread ? 1 : threads;
  parallelChunks(n, t, [&](std::size_t b, std::size_t e, int) {
    for (std::size_t i = b; i < e; ++i) {
      double x = 0.0, y = 0.0, t_s = 0.0;
      Velocity v;
      at(i, x, y, t_s, v);
      emit(i, scoreSample(map, x, y, t_s, v));
    }
  });
}

/// Scores every sample (in order) with the map, on `threads` threads (0 = all cores). The result
/// does not depend on the thread count.
std::vector<SampleNll> scoreSamples(const MapOfDynamics& map,
                                    const std::vector<VelocitySample>& samples, int threads = 0);

/// Mean and std (ddof 0) of the scores, with the counts.
NllSummary summarise(const std::vector<SampleNll>& scores);
/// The same over a subset (mask[i] true keeps sample i).
NllSummary summarise(const std::vector<SampleNll>& scores, const std::vector<bool>& mask);

/// The scores of a stream of samples, kept compactly (9 bytes a sample: the NLL and a byte of
/// flags and label, in blocks that are never copied as they grow) so that `lhmp eval-nll` can read
/// and score a recording in chunks and still summarise it exactly as summarise() does over the
/// whole vector: the same sums, in the same order, by the same code (the std needs the mean first,
/// hence the kept NLLs). Each sample may carry a label (0..63, e.g. its local hour) for per-label
/// summaries.
class ScoreStream {
 public:
  static constexpr int kMaxLabel = 63;
  /// Appends one score (label in [0, kMaxLabel]; throws InvalidArgument otherwise).
  void add(const SampleNll& s, int label = 0);
  std::size_t size() const { return n_; }
  /// summarise() of every score added so far.
  NllSummary all() const;
  /// summarise() of the time-covered scores (SampleNll::time_covered).
  NllSummary timeCovered() const;
  /// summarise() of each label's scores, ascending by label; labels never added are left out.
  std::vector<std::pair<int, NllSummary>> byLabel() const;

 private:
  static constexpr int kBlockBits = 16;
  static constexpr std::size_t kBlock = std::size_t{1} << kBlockBits;
  struct Block {
    double nll[kBlock];
    std::uint8_t code[kBlock];  // bit 7: time covered, bit 6: found, bits 0-5: label
  };
  double nll(std::size_t i) const { return blocks_[i >> kBlockBits]->nll[i & (kBlock - 1)]; }
  std::uint8_t code(std::size_t i) const {
    return blocks_[i >> kBlockBits]->code[i & (kBlock - 1)];
  }
  std::vector<std::unique_ptr<Block>> blocks_;  // left uninitialised: untouched pages cost nothing
  std::size_t n_ = 0;
};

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
