#include "lhmp/predictor/Evaluation.hpp"

// The KDE metrics of a horizon (Evaluation.hpp): the KDE-NLL of the truth under the rollouts'
// end points and its calibration (the 50 % / 90 % highest-density regions).

#include <algorithm>
#include <cmath>

#include "lhmp/mod/Error.hpp"

namespace lhmp::predictor {

namespace {

// The KDE of kdeNll: sample covariance (m − 1; 0 for one sample) and H = m^(−1/3) Σ̂ + floor² I.
struct Kde {
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  Eigen::Matrix2d h;
  Eigen::Matrix2d h_inv;
  double det = 0.0;
};

Kde kdeOf(const std::vector<Eigen::Vector2d>& samples, double floor_m) {
  if (samples.empty()) throw InvalidArgument("kdeNll: no sample");
  Kde k;
  const double m = static_cast<double>(samples.size());
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : samples) mean += p;
  mean /= m;
  if (samples.size() > 1) {
    for (const auto& p : samples) k.cov += (p - mean) * (p - mean).transpose();
    k.cov /= (m - 1.0);
  }
  k.h = std::pow(m, -1.0 / 3.0) * k.cov + floor_m * floor_m * Eigen::Matrix2d::Identity();
  const Eigen::Matrix2d& h = k.h;
  k.det = h(0, 0) * h(1, 1) - h(0, 1) * h(1, 0);
  k.h_inv << h(1, 1) / k.det, -h(0, 1) / k.det, -h(1, 0) / k.det, h(0, 0) / k.det;
  return k;
}

// −½ dᵀ H⁻¹ d for every sample (d = x − sample) and their maximum.
double exponents(const std::vector<Eigen::Vector2d>& samples, const Kde& k,
                 const Eigen::Vector2d& x, std::vector<double>& e) {
  e.clear();
  e.reserve(samples.size());
  double e_max = -INFINITY;
  for (const auto& p : samples) {
    const Eigen::Vector2d d = x - p;
    e.push_back(-0.5 * d.dot(k.h_inv * d));
    e_max = std::max(e_max, e.back());
  }
  return e_max;
}

double nllOf(const std::vector<Eigen::Vector2d>& samples, const Kde& k, const Eigen::Vector2d& x,
             double max_nll) {
  const double m = static_cast<double>(samples.size());
  const double log_norm = -std::log(2.0 * M_PI) - 0.5 * std::log(k.det) - std::log(m);
  // log Σ_j exp(−½ d_jᵀ H⁻¹ d_j), stably.
  std::vector<double> e;
  const double e_max = exponents(samples, k, x, e);
  double sum = 0.0;
  for (const double v : e) sum += std::exp(v - e_max);
  const double nll = -(log_norm + e_max + std::log(sum));
  return std::isfinite(nll) ? std::min(nll, max_nll) : max_nll;
}

// Unnormalised density Σ_j exp(−½ d_jᵀ H⁻¹ d_j) on the cells of a grid (row-major, ny × nx, cell
// centres x0 + (c + ½) cell, y0 + (r + ½) cell). Along a row the exponent of one sample is a
// concave quadratic in x, so each row starts at the cell nearest its peak and walks outwards by
// ratios (two exp per sample and row, then products), stopping where the terms vanish.
std::vector<double> gridDensity(const std::vector<Eigen::Vector2d>& samples, const Kde& k,
                                double x0, double y0, double cell, int nx, int ny) {
  std::vector<double> d(static_cast<std::size_t>(nx) * ny, 0.0);
  const double a = k.h_inv(0, 0), b = k.h_inv(0, 1), c = k.h_inv(1, 1);
  const double step = cell;
  const double decay = std::exp(-a * step * step);
  for (const auto& s : samples)
    for (int r = 0; r < ny; ++r) {
      const double dy = y0 + (r + 0.5) * cell - s.y();
      // q(dx) = −½ (a dx² + 2 b dx dy + c dy²), largest at dx = −b dy / a.
      const double peak = s.x() - b * dy / a;
      const int c0 = std::clamp(static_cast<int>(std::floor((peak - x0) / cell)), 0, nx - 1);
      const double dx0 = x0 + (c0 + 0.5) * cell - s.x();
      const double q0 = -0.5 * (a * dx0 * dx0 + 2.0 * b * dx0 * dy + c * dy * dy);
      if (q0 < -700.0) continue;  // the whole row underflows
      double* row = d.data() + static_cast<std::size_t>(r) * nx;
      const double e0 = std::exp(q0);
      row[c0] += e0;
      // q(dx ± h) − q(dx) = −½ a (±2 dx h + h²) ∓ b dy h; the ratio shrinks by exp(−a h²) a cell.
      double v = e0, ratio = std::exp(-0.5 * a * (2.0 * dx0 * step + step * step) - b * dy * step);
      for (int cc = c0 + 1; cc < nx; ++cc) {
        v *= ratio;
        if (!(v > 1e-300)) break;
        row[cc] += v;
        ratio *= decay;
      }
      v = e0;
      ratio = std::exp(-0.5 * a * (-2.0 * dx0 * step + step * step) + b * dy * step);
      for (int cc = c0 - 1; cc >= 0; --cc) {
        v *= ratio;
        if (!(v > 1e-300)) break;
        row[cc] += v;
        ratio *= decay;
      }
    }
  return d;
}

}  // namespace

double kdeNll(const std::vector<Eigen::Vector2d>& samples, const Eigen::Vector2d& truth,
              double floor_m, double max_nll) {
  return nllOf(samples, kdeOf(samples, floor_m), truth, max_nll);
}

KdeScore kdeScore(const std::vector<Eigen::Vector2d>& samples, const Eigen::Vector2d& truth,
                  double floor_m, double max_nll) {
  const Kde k = kdeOf(samples, floor_m);
  KdeScore out;
  out.nll = nllOf(samples, k, truth, max_nll);
  const double tr = k.cov.trace();
  const double det_cov = k.cov(0, 0) * k.cov(1, 1) - k.cov(0, 1) * k.cov(1, 0);
  out.degenerate = !(tr > 0.0) || det_cov <= 1e-12 * 0.25 * tr * tr;
  // The grid of viz::kdeContours: the samples ± 4 bandwidths, square cells.
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  for (const auto& s : samples) {
    if (!std::isfinite(s.x()) || !std::isfinite(s.y()))
      throw InvalidArgument("kdeScore: a sample is not finite");
    x0 = std::min(x0, s.x());
    x1 = std::max(x1, s.x());
    y0 = std::min(y0, s.y());
    y1 = std::max(y1, s.y());
  }
  const double bx = 4.0 * std::sqrt(k.h(0, 0)), by = 4.0 * std::sqrt(k.h(1, 1));
  x0 -= bx;
  x1 += bx;
  y0 -= by;
  y1 += by;
  const double cell = std::max(x1 - x0, y1 - y0) / kKdeRegionCells;
  const int nx = std::max(1, static_cast<int>(std::ceil((x1 - x0) / cell - 1e-9)));
  const int ny = std::max(1, static_cast<int>(std::ceil((y1 - y0) / cell - 1e-9)));
  std::vector<double> d = gridDensity(samples, k, x0, y0, cell, nx, ny);
  double total = 0.0;
  for (const double v : d) total += v;
  // Thresholds: the density of the cell at which the cumulated mass, highest cells first, first
  // reaches α. A max-heap pops the cells in that order without sorting the low ones (the same
  // thresholds as a full sort, in O(cells + popped · log cells)).
  const double masses[2] = {0.5, 0.9};
  std::make_heap(d.begin(), d.end());
  double thresholds[2] = {d.front(), d.front()};
  double acc = 0.0;
  int next = 0;
  for (auto end = d.end(); end != d.begin() && next < 2; --end) {
    std::pop_heap(d.begin(), end);
    const double v = *(end - 1);
    acc += v;
    while (next < 2 && acc >= masses[next] * total) thresholds[next++] = v;
  }
  std::vector<double> e;
  exponents(samples, k, truth, e);
  double f = 0.0;
  for (const double v : e) f += std::exp(v);
  // A KDE too narrow for the grid to resolve (every cell underflows) has no region to hold it.
  out.in_50 = total > 0.0 && f >= thresholds[0];
  out.in_90 = total > 0.0 && f >= thresholds[1];
  return out;
}

}  // namespace lhmp::predictor
