#include "lhmp/nemo/Coverage.hpp"

#include <algorithm>
#include <cmath>

#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/Validate.hpp"

namespace lhmp::nemo {
namespace {

int cellOf(double v, double lo, double hi, int n) {
  const int c = static_cast<int>(std::floor((v - lo) / (hi - lo) * n));
  return std::clamp(c, 0, n - 1);  // the upper edge belongs to the last cell
}

}  // namespace

void Coverage::validate() const {
  validate::check("coverage.nx", nx, Rule::closed(1, 1 << 16));
  validate::check("coverage.ny", ny, Rule::closed(1, 1 << 16));
  validate::check("coverage.nt", nt, Rule::closed(1, 1 << 16));
  const std::size_t n = static_cast<std::size_t>(nx) * ny * nt;
  if (counts.size() != n)
    throw InvalidArgument("coverage: " + std::to_string(counts.size()) + " counts for a " +
                          std::to_string(nx) + " × " + std::to_string(ny) + " × " +
                          std::to_string(nt) + " grid");
  for (const float c : counts)
    if (!(std::isfinite(c) && c >= 0.0f))
      throw InvalidArgument("coverage: a count is negative or not finite");
}

std::optional<std::size_t> Coverage::index(const Normalization& n, double x_m, double y_m,
                                           double t_s) const {
  if (!(x_m >= n.x_min && x_m <= n.x_max && y_m >= n.y_min && y_m <= n.y_max)) return std::nullopt;
  const int col = cellOf(x_m, n.x_min, n.x_max, nx);
  const int row = cellOf(y_m, n.y_min, n.y_max, ny);
  const double tau = n.tau(t_s);
  const int bin = std::isfinite(tau) ? cellOf(tau, 0.0, 1.0, nt) : 0;
  return (static_cast<std::size_t>(bin) * ny + row) * nx + col;
}

std::optional<double> Coverage::value(const Normalization& n, double x_m, double y_m,
                                      double t_s) const {
  if (!(reference_count > 0.0f)) return std::nullopt;
  const auto i = index(n, x_m, y_m, t_s);
  if (!i) return std::nullopt;
  return std::min(1.0, static_cast<double>(counts[*i]) / reference_count);
}

float Coverage::referenceCount() const {
  std::vector<float> positive;
  for (const float c : counts)
    if (c > 0.0f) positive.push_back(c);
  if (positive.empty()) return 0.0f;
  std::sort(positive.begin(), positive.end());
  const std::size_t rank = static_cast<std::size_t>(std::ceil(0.95 * positive.size()));
  return positive[std::max<std::size_t>(rank, 1) - 1];
}

Coverage countCoverage(const Normalization& n, const std::vector<VelocitySample>& samples, int nx,
                       int ny, int nt) {
  Coverage c;
  c.nx = nx;
  c.ny = ny;
  c.nt = n.time_mode == TimeMode::kStatic ? 1 : nt;
  if (nx < 1 || ny < 1 || nt < 1)
    throw InvalidArgument("countCoverage: sizes " + std::to_string(nx) + " × " +
                          std::to_string(ny) + " × " + std::to_string(nt) + "; must be >= 1");
  c.counts.assign(static_cast<std::size_t>(nx) * ny * c.nt, 0.0f);
  for (const auto& s : samples)
    if (const auto i = c.index(n, s.x_m, s.y_m, s.t_s)) c.counts[*i] += 1.0f;
  c.reference_count = c.referenceCount();
  return c;
}

Coverage countCoverage(const NetworkConfig& network, const Normalization& n,
                       const std::vector<VelocitySample>& samples) {
  return countCoverage(n, samples, network.grid_width, network.grid_height, kCoverageTimeBins);
}

void checkModelCoverageGrid(const Coverage& c, const NetworkConfig& network,
                            const Normalization& n) {
  const int nt = n.time_mode == TimeMode::kStatic ? 1 : kCoverageTimeBins;
  if (c.nx != network.grid_width || c.ny != network.grid_height || c.nt != nt)
    throw InvalidArgument("coverage: a grid of nx × ny × nt = " + std::to_string(c.nx) + " × " +
                          std::to_string(c.ny) + " × " + std::to_string(c.nt) +
                          "; must be the feature grid's " + std::to_string(network.grid_width) +
                          " × " + std::to_string(network.grid_height) + " cells × " +
                          std::to_string(nt) + " time bin(s)");
}

}  // namespace lhmp::nemo
