// The map-conditioned forecaster's parts (Forecaster.hpp; docs/forecaster.md): the fixed-size
// encoding of the map's answers along the constant-velocity extrapolation or the flow-following
// path (map_path), the mixture-of-modes
// NLL with its gradient (Gaussian, Laplace or correlated modes), the point prediction, draws and
// the exact NLL at a step.

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <string>
#include <vector>

#include "lhmp/mod/Error.hpp"
#include "lhmp/predictor/Forecaster.hpp"

namespace lhmp::predictor {
namespace {

constexpr double kLog2Pi = 1.8378770664093453;
constexpr double kLog2 = 0.6931471805599453;

template <class T>
T softplus(T u) {
  return u > T(20) ? u : std::log1p(std::exp(u));
}
template <class T>
T sigmoid(T u) {
  return T(1) / (T(1) + std::exp(-u));
}
template <class T>
T sign(T v) {
  return T(v > T(0)) - T(v < T(0));
}

// The correlated density's mixture NLL (Forecaster.hpp, kCorrelated), accumulated in double
// whatever T (the sums over the horizon cancel: Σ w r² − P² / D is small where the loadings
// explain the residuals), its gradient added to grad in T. Per coordinate the covariance over the
// reached steps is C = diag(s²) + b bᵀ; by the matrix determinant lemma and Woodbury's identity
// log det C = Σ log s² + log D and rᵀ C⁻¹ r = Σ w r² − P² / D.
template <class T>
T correlatedNll(const T* out, const float* target, const float* mask, int K, int H, T* grad,
                int loadings_at) {
  thread_local std::vector<double> a, dk, px, py, spread;
  a.resize(K);
  dk.resize(K);
  px.resize(K);
  py.resize(K);
  spread.resize(static_cast<std::size_t>(K) * H);
  const T* logits = out + 3 * H * K;
  const T* loads = out + loadings_at;
  double lmax = static_cast<double>(logits[0]);
  for (int k = 1; k < K; ++k) lmax = std::max(lmax, static_cast<double>(logits[k]));
  double lse = 0;
  for (int k = 0; k < K; ++k) lse += std::exp(static_cast<double>(logits[k]) - lmax);
  lse = lmax + std::log(lse);
  for (int k = 0; k < K; ++k) {
    const T* mu = out + 3 * H * k;
    const T* u = mu + 2 * H;
    const T* b = loads + H * k;
    double* sk = spread.data() + static_cast<std::size_t>(k) * H;
    double n = 0, log_s2 = 0, d = 1, p_x = 0, p_y = 0, wr2 = 0;
    for (int i = 0; i < H; ++i) {
      if (!(mask[2 * i] > 0.f)) continue;
      const double s = kMinSpread + softplus(static_cast<double>(u[i]));
      sk[i] = s;
      const double w = 1 / (s * s), bi = static_cast<double>(b[i]);
      const double rx = static_cast<double>(target[2 * i]) - static_cast<double>(mu[2 * i]);
      const double ry = static_cast<double>(target[2 * i + 1]) - static_cast<double>(mu[2 * i + 1]);
      n += 1;
      log_s2 += 2 * std::log(s);
      d += bi * bi * w;
      p_x += bi * w * rx;
      p_y += bi * w * ry;
      wr2 += w * (rx * rx + ry * ry);
    }
    dk[k] = d;
    px[k] = p_x;
    py[k] = p_y;
    a[k] = static_cast<double>(logits[k]) - lse -
           (n * kLog2Pi + log_s2 + std::log(d) + 0.5 * (wr2 - (p_x * p_x + p_y * p_y) / d));
  }
  double amax = a[0];
  for (int k = 1; k < K; ++k) amax = std::max(amax, a[k]);
  double z = 0;
  for (int k = 0; k < K; ++k) z += std::exp(a[k] - amax);
  const double log_lik = amax + std::log(z);
  if (grad) {
    for (int k = 0; k < K; ++k) {
      const double r = std::exp(a[k] - log_lik);                         // responsibility
      const double pi = std::exp(static_cast<double>(logits[k]) - lse);  // weight
      grad[3 * H * K + k] += static_cast<T>(pi - r);
      const T* mu = out + 3 * H * k;
      const T* u = mu + 2 * H;
      const T* b = loads + H * k;
      const double* sk = spread.data() + static_cast<std::size_t>(k) * H;
      T* gmu = grad + 3 * H * k;
      T* gu = gmu + 2 * H;
      T* gb = grad + loadings_at + H * k;
      const double d = dk[k], p_x = px[k], p_y = py[k], pp = p_x * p_x + p_y * p_y;
      for (int i = 0; i < H; ++i) {
        if (!(mask[2 * i] > 0.f)) continue;
        const double s = sk[i], w = 1 / (s * s), bi = static_cast<double>(b[i]);
        const double rx = static_cast<double>(target[2 * i]) - static_cast<double>(mu[2 * i]);
        const double ry =
            static_cast<double>(target[2 * i + 1]) - static_cast<double>(mu[2 * i + 1]);
        gmu[2 * i] += static_cast<T>(r * (-w * rx + p_x * bi * w / d));
        gmu[2 * i + 1] += static_cast<T>(r * (-w * ry + p_y * bi * w / d));
        gb[i] += static_cast<T>(
            r * (2 * bi * w / d - (p_x * rx + p_y * ry) * w / d + pp * bi * w / (d * d)));
        const double ex = rx - p_x * bi / d, ey = ry - p_y * bi / d;
        const double g_w = -1 / w + bi * bi / d + 0.5 * (ex * ex + ey * ey);
        // w = s⁻², dw/ds = −2 s⁻³, ds/du = sigmoid(u)
        gu[i] += static_cast<T>(r * g_w * (-2 / (s * s * s)) * sigmoid(static_cast<double>(u[i])));
      }
    }
  }
  return static_cast<T>(-log_lik);
}

}  // namespace

ForecasterDensity parseForecasterDensity(const std::string& name, const std::string& key) {
  if (name == "gaussian") return ForecasterDensity::kGaussian;
  if (name == "laplace") return ForecasterDensity::kLaplace;
  if (name == "correlated") return ForecasterDensity::kCorrelated;
  throw InvalidArgument(key + " = '" + name + "'; must be one of: gaussian, laplace, correlated");
}

void checkMapPath(const std::string& name, const std::string& key) {
  if (name != "cv" && name != "flow")
    throw InvalidArgument(key + " = '" + name + "'; must be one of: cv, flow");
}

namespace {

// The nine numbers of one answered map point (Forecaster.hpp, kMapFeatures); f[0..8] stay 0 where
// the map has no answer.
void encodeAnswer(const std::optional<Mixture>& mix, float* f) {
  if (!mix) return;
  f[0] = 1.f;
  std::vector<std::size_t> order(mix->components().size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t i, std::size_t j) {
    return mix->components()[i].weight > mix->components()[j].weight;
  });
  double mx = 0, my = 0;
  for (const auto& c : mix->components()) {
    mx += c.weight * c.mean(0) * std::cos(c.mean(1));
    my += c.weight * c.mean(0) * std::sin(c.mean(1));
  }
  f[1] = static_cast<float>(mx);
  f[2] = static_cast<float>(my);
  for (std::size_t r = 0; r < 2 && r < order.size(); ++r) {
    const auto& c = mix->components()[order[r]];
    f[3 + 3 * r] = static_cast<float>(c.weight);
    f[4 + 3 * r] = static_cast<float>(c.mean(0) * std::cos(c.mean(1)));
    f[5 + 3 * r] = static_cast<float>(c.mean(0) * std::sin(c.mean(1)));
  }
}

}  // namespace

void mapFeatures(const ForecasterHeader& h, const MapOfDynamics* map, const TrajectoryPoint* obs,
                 float* out) {
  const int P = static_cast<int>(h.map_times_s.size());
  const int F = h.map_features_per_point();
  std::fill(out, out + P * F, 0.f);
  if (!map || h.map_zero) return;
  const int m = h.observe_points;
  const TrajectoryPoint& a = obs[m - 2];
  const TrajectoryPoint& b = obs[m - 1];
  const double dt = b.t_s - a.t_s;
  const double vx = dt > 0 ? (b.x_m - a.x_m) / dt : 0.0, vy = dt > 0 ? (b.y_m - a.y_m) / dt : 0.0;
  // The heading frame: every (x, y) pair of the features rotated by −φ (velocities, offsets).
  const auto toFrame = [&h, obs, P, F, out] {
    const double phi = forecasterFrameAngle(h, obs);
    if (phi == 0.0) return;
    const double c = std::cos(phi), s = std::sin(phi);
    const auto rotate = [c, s](float* v) {
      const double x = v[0], y = v[1];
      v[0] = static_cast<float>(c * x + s * y);
      v[1] = static_cast<float>(-s * x + c * y);
    };
    for (int p = 0; p < P; ++p) {
      float* f = out + p * F;
      rotate(f + 1);
      rotate(f + 4);
      rotate(f + 7);
      if (F > kMapFeatures) rotate(f + kMapFeatures);
    }
  };
  if (!h.flow_path()) {
    for (int p = 0; p < P; ++p) {
      const double tau = h.map_times_s[p];
      encodeAnswer(map->query(b.x_m + vx * tau, b.y_m + vy * tau, b.t_s + tau), out + p * F);
    }
    toFrame();
    return;
  }
  // The flow-following path on the model's grid: path[j] = p_j (p_0 the last observed point).
  const double step = h.dt_s;
  double max_tau = 0;
  for (const double tau : h.map_times_s) max_tau = std::max(max_tau, tau);
  const int n = max_tau > 0 ? static_cast<int>(std::ceil(max_tau / step - 1e-9)) : 0;
  thread_local std::vector<Eigen::Vector2d> path;
  path.assign(static_cast<std::size_t>(n) + 1, Eigen::Vector2d(b.x_m, b.y_m));
  Eigen::Vector2d v(vx, vy);
  for (int j = 1; j <= n; ++j) {
    const Eigen::Vector2d& q = path[static_cast<std::size_t>(j) - 1];
    const auto mix = map->query(q.x(), q.y(), b.t_s + j * step);
    if (mix && !mix->components().empty()) {
      double best = std::numeric_limits<double>::infinity();
      Eigen::Vector2d chosen = v;
      for (const auto& c : mix->components()) {
        const Eigen::Vector2d u(c.mean(0) * std::cos(c.mean(1)), c.mean(0) * std::sin(c.mean(1)));
        const double d = (u - v).squaredNorm();
        if (d < best) {
          best = d;
          chosen = u;
        }
      }
      v = chosen;
    }
    path[static_cast<std::size_t>(j)] = q + v * step;
  }
  for (int p = 0; p < P; ++p) {
    const double tau = h.map_times_s[p];
    const double s = tau / step;
    const double r = std::round(s);
    Eigen::Vector2d at;
    if (std::abs(s - r) < 1e-9) {
      at = path[static_cast<std::size_t>(std::min<double>(r, n))];
    } else {
      const int j0 = std::min(static_cast<int>(std::floor(s)), n);
      const int j1 = std::min(j0 + 1, n);
      const double frac = s - std::floor(s);
      at = path[static_cast<std::size_t>(j0)] +
           frac * (path[static_cast<std::size_t>(j1)] - path[static_cast<std::size_t>(j0)]);
    }
    float* f = out + p * F;
    encodeAnswer(map->query(at.x(), at.y(), b.t_s + tau), f);
    f[kMapFeatures] = static_cast<float>(at.x() - b.x_m);
    f[kMapFeatures + 1] = static_cast<float>(at.y() - b.y_m);
  }
  toFrame();
}

template <class T>
T mixtureNll(const T* out, const float* target, const float* mask, int K, int H, T* grad,
             ForecasterDensity density, int loadings_at) {
  if (density == ForecasterDensity::kCorrelated)
    return correlatedNll(out, target, mask, K, H, grad,
                         loadings_at < 0 ? 3 * H * K + K : loadings_at);
  const bool laplace = density == ForecasterDensity::kLaplace;
  // Per mode k: offsets out[k·3H + 2i, +1], spread σ = σ_min + softplus(u), u = out[k·3H + 2H + i];
  // logits out[3HK + k]. Each reached step's σ is computed once and kept for the gradient (the
  // same expression, so bitwise the values of computing it twice).
  thread_local std::vector<T> a, spread;
  a.resize(K);
  spread.resize(static_cast<std::size_t>(K) * H);
  const T* logits = out + 3 * H * K;
  T lmax = logits[0];
  for (int k = 1; k < K; ++k) lmax = std::max(lmax, logits[k]);
  T lse = 0;
  for (int k = 0; k < K; ++k) lse += std::exp(logits[k] - lmax);
  lse = lmax + std::log(lse);
  for (int k = 0; k < K; ++k) {
    const T* mu = out + 3 * H * k;
    const T* u = mu + 2 * H;
    T* sk = spread.data() + static_cast<std::size_t>(k) * H;
    T l = logits[k] - lse;
    for (int i = 0; i < H; ++i) {
      if (!(mask[2 * i] > 0.f)) continue;
      const T s = T(kMinSpread) + softplus(u[i]);
      sk[i] = s;
      const T dx = T(target[2 * i]) - mu[2 * i], dy = T(target[2 * i + 1]) - mu[2 * i + 1];
      if (laplace)
        l += -2 * (T(kLog2) + std::log(s)) - (std::abs(dx) + std::abs(dy)) / s;
      else
        l += -T(kLog2Pi) - 2 * std::log(s) - (dx * dx + dy * dy) / (2 * s * s);
    }
    a[k] = l;
  }
  T amax = a[0];
  for (int k = 1; k < K; ++k) amax = std::max(amax, a[k]);
  T z = 0;
  for (int k = 0; k < K; ++k) z += std::exp(a[k] - amax);
  const T log_lik = amax + std::log(z);
  if (grad) {
    for (int k = 0; k < K; ++k) {
      const T r = std::exp(a[k] - log_lik);    // responsibility of mode k
      const T pi = std::exp(logits[k] - lse);  // its weight
      grad[3 * H * K + k] += pi - r;
      const T* mu = out + 3 * H * k;
      const T* u = mu + 2 * H;
      const T* sk = spread.data() + static_cast<std::size_t>(k) * H;
      T* gmu = grad + 3 * H * k;
      T* gu = gmu + 2 * H;
      for (int i = 0; i < H; ++i) {
        if (!(mask[2 * i] > 0.f)) continue;
        const T s = sk[i];
        const T dx = T(target[2 * i]) - mu[2 * i], dy = T(target[2 * i + 1]) - mu[2 * i + 1];
        if (laplace) {  // d/dμ of (|Δx| + |Δy|) / s is −sign(Δ) / s; d/ds of the NLL 2/s − L1/s²
          gmu[2 * i] += -r * sign(dx) / s;
          gmu[2 * i + 1] += -r * sign(dy) / s;
          gu[i] += -r * (-2 / s + (std::abs(dx) + std::abs(dy)) / (s * s)) * sigmoid(u[i]);
          continue;
        }
        gmu[2 * i] += -r * dx / (s * s);
        gmu[2 * i + 1] += -r * dy / (s * s);
        const T d2 = dx * dx + dy * dy;
        gu[i] += -r * (-2 / s + d2 / (s * s * s)) * sigmoid(u[i]);
      }
    }
  }
  return -log_lik;
}

template double mixtureNll<double>(const double*, const float*, const float*, int, int, double*,
                                   ForecasterDensity, int);
template float mixtureNll<float>(const float*, const float*, const float*, int, int, float*,
                                 ForecasterDensity, int);

template <class T>
T pointHeadL1(const T* point, const float* target, const float* mask, int H, T weight, T* grad) {
  T l = 0;
  for (int i = 0; i < H; ++i) {
    if (!(mask[2 * i] > 0.f)) continue;
    for (int c = 2 * i; c < 2 * i + 2; ++c) {
      const T d = point[c] - T(target[c]);
      l += std::abs(d);
      if (grad) grad[c] += weight * sign(d);
    }
  }
  return weight * l;
}

template double pointHeadL1<double>(const double*, const float*, const float*, int, double,
                                    double*);
template float pointHeadL1<float>(const float*, const float*, const float*, int, float, float*);

MixtureForecast decodeMixture(const float* out, int K, int H, ForecasterDensity density,
                              int loadings_at) {
  MixtureForecast f;
  f.density = density;
  f.weights.resize(K);
  const float* logits = out + 3 * H * K;
  const double lmax = *std::max_element(logits, logits + K);
  double z = 0;
  for (int k = 0; k < K; ++k) z += std::exp(logits[k] - lmax);
  for (int k = 0; k < K; ++k) f.weights[k] = std::exp(logits[k] - lmax) / z;
  f.means.assign(K, std::vector<Eigen::Vector2d>(H));
  f.spreads.assign(K, std::vector<double>(H));
  for (int k = 0; k < K; ++k)
    for (int i = 0; i < H; ++i) {
      f.means[k][i] = Eigen::Vector2d(out[3 * H * k + 2 * i], out[3 * H * k + 2 * i + 1]);
      f.spreads[k][i] = kMinSpread + softplus(static_cast<double>(out[3 * H * k + 2 * H + i]));
    }
  if (density == ForecasterDensity::kCorrelated) {
    const float* loads = out + (loadings_at < 0 ? 3 * H * K + K : loadings_at);
    f.loadings.assign(K, std::vector<double>(H));
    for (int k = 0; k < K; ++k)
      for (int i = 0; i < H; ++i) f.loadings[k][i] = loads[H * k + i];
  }
  return f;
}

double MixtureForecast::marginalSpread(std::size_t k, int step) const {
  const double s = spreads[k][step];
  if (density != ForecasterDensity::kCorrelated) return s;
  const double b = loadings[k][step];
  return std::sqrt(b * b + s * s);
}

double MixtureForecast::nllAt(int step, const Eigen::Vector2d& offset) const {
  double best = -1e300;
  std::vector<double> l(weights.size());
  for (std::size_t k = 0; k < weights.size(); ++k) {
    const double s = marginalSpread(k, step);
    if (density == ForecasterDensity::kLaplace)
      l[k] = std::log(weights[k]) - 2 * (kLog2 + std::log(s)) -
             (offset - means[k][step]).lpNorm<1>() / s;
    else
      l[k] = std::log(weights[k]) - kLog2Pi - 2 * std::log(s) -
             (offset - means[k][step]).squaredNorm() / (2 * s * s);
    best = std::max(best, l[k]);
  }
  double z = 0;
  for (const double v : l) z += std::exp(v - best);
  return -(best + std::log(z));
}

Eigen::Vector2d MixtureForecast::meanAt(int step) const {
  Eigen::Vector2d m = Eigen::Vector2d::Zero();
  for (std::size_t k = 0; k < weights.size(); ++k) m += weights[k] * means[k][step];
  return m;
}

std::size_t MixtureForecast::mostLikelyMode() const {
  return static_cast<std::size_t>(std::max_element(weights.begin(), weights.end()) -
                                  weights.begin());
}

}  // namespace lhmp::predictor
