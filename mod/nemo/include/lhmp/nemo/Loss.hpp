#pragma once
// The head's output activations and the semi-wrapped mixture NLL with its analytic gradient
// (docs/nemo.md). Per component j the head emits 6 numbers o = [a, m_ρ, m_θ, l_ρ, l_θ, c]:
//   w = softmax(a), μ_ρ = max(0, m_ρ), μ_θ = m_θ mod 2π, σ² = exp(clamp(l, −10, 10)),
//   r = 0.99 tanh(c).
// The training loss of one sample is −log Σ_{j,k} w_j N([ρ, θ + 2πk]; μ_j, Σ_j) with the angular
// residual wrapped once and k ∈ {−1, 0, 1} (docs/math.md): the exact log-softmax, no floors (the
// activations keep σ² ≥ e^−10 and |r| ≤ 0.99).

#include <algorithm>
#include <cmath>
#include <limits>

namespace lhmp::nemo {

inline constexpr int kMaxComponents = 16;
inline constexpr double kVarianceLogClamp = 10.0;
inline constexpr double kCorrelationScale = 0.99;

/// Decoded parameters of one component (double precision).
struct ComponentParams {
  double weight = 0, mu_rho = 0, mu_theta = 0, var_rho = 0, var_theta = 0, r = 0;
};

/// Applies the output activations to one sample's head output o (6J values).
template <class T>
void decodeComponents(const T* o, int J, ComponentParams* out) {
  double amax = -std::numeric_limits<double>::infinity();
  for (int j = 0; j < J; ++j) amax = std::max(amax, static_cast<double>(o[6 * j]));
  double z = 0.0;
  for (int j = 0; j < J; ++j) z += std::exp(static_cast<double>(o[6 * j]) - amax);
  constexpr double kTwoPi = 6.283185307179586476925;
  for (int j = 0; j < J; ++j) {
    const T* c = o + 6 * j;
    ComponentParams& q = out[j];
    q.weight = std::exp(static_cast<double>(c[0]) - amax) / z;
    q.mu_rho = std::max(0.0, static_cast<double>(c[1]));
    double th = std::fmod(static_cast<double>(c[2]), kTwoPi);
    if (th < 0) th += kTwoPi;
    if (th >= kTwoPi) th = 0.0;
    q.mu_theta = th;
    q.var_rho =
        std::exp(std::clamp(static_cast<double>(c[3]), -kVarianceLogClamp, kVarianceLogClamp));
    q.var_theta =
        std::exp(std::clamp(static_cast<double>(c[4]), -kVarianceLogClamp, kVarianceLogClamp));
    q.r = kCorrelationScale * std::tanh(static_cast<double>(c[5]));
  }
}

/// −log p(ρ, θ) of one sample given its head output o (6J values, J ≤ kMaxComponents). If d_o is
/// not null, writes d(NLL)/d(o) · scale into d_o (6J values).
template <class T>
T mixtureNll(const T* o, int J, T speed, T heading, T* d_o, T scale = T(1)) {
  const T kPi = T(3.14159265358979323846);
  const T kTwoPi = T(6.283185307179586476925);
  const T kLog2Pi = T(1.8378770664093453);
  const T lclamp = T(kVarianceLogClamp);
  const T rs = T(kCorrelationScale);
  T amax = o[0];
  for (int j = 1; j < J; ++j) amax = std::max(amax, o[6 * j]);
  T z = T(0);
  for (int j = 0; j < J; ++j) z += std::exp(o[6 * j] - amax);
  const T log_z = amax + std::log(z);

  // Per component: shared quantities, then three windings.
  T terms[3 * kMaxComponents];
  T nr[kMaxComponents], nt[3 * kMaxComponents], isr[kMaxComponents], ist[kMaxComponents],
      r[kMaxComponents], th[kMaxComponents], dd[kMaxComponents];
  T tmax = -std::numeric_limits<T>::infinity();
  for (int j = 0; j < J; ++j) {
    const T* c = o + 6 * j;
    const T mu_r = std::max(T(0), c[1]);
    const T lr = std::clamp(c[3], -lclamp, lclamp);
    const T lt = std::clamp(c[4], -lclamp, lclamp);
    th[j] = std::tanh(c[5]);
    r[j] = rs * th[j];
    dd[j] = T(1) - r[j] * r[j];
    isr[j] = std::exp(T(-0.5) * lr);
    ist[j] = std::exp(T(-0.5) * lt);
    nr[j] = (speed - mu_r) * isr[j];
    // δ0 = wrap_[−π,π](θ − μ_θ); μ_θ = m_θ mod 2π drops out of the wrap.
    T d0 = heading - c[2];
    d0 -= kTwoPi * std::floor((d0 + kPi) / kTwoPi);
    const T base = (c[0] - log_z) - kLog2Pi - T(0.5) * (lr + lt) - T(0.5) * std::log(dd[j]);
    for (int k = 0; k < 3; ++k) {
      const T ntk = (d0 + kTwoPi * T(k - 1)) * ist[j];
      nt[3 * j + k] = ntk;
      const T q = nr[j] * nr[j] - T(2) * r[j] * nr[j] * ntk + ntk * ntk;
      const T v = base - T(0.5) * q / dd[j];
      terms[3 * j + k] = v;
      tmax = std::max(tmax, v);
    }
  }
  T s = T(0);
  for (int i = 0; i < 3 * J; ++i) s += std::exp(terms[i] - tmax);
  const T total = tmax + std::log(s);
  if (d_o != nullptr) {
    for (int j = 0; j < J; ++j) {
      const T* c = o + 6 * j;
      T* g = d_o + 6 * j;
      T qj = T(0), g_nr = T(0), g_mt = T(0), g_lr = T(0), g_lt = T(0), g_r = T(0);
      for (int k = 0; k < 3; ++k) {
        const T q = std::exp(terms[3 * j + k] - total);  // responsibility of (j, k)
        const T a = nr[j], b = nt[3 * j + k], rr = r[j], D = dd[j];
        const T dl_dnr = -(a - rr * b) / D;
        const T dl_dnt = -(b - rr * a) / D;
        const T Q = a * a - T(2) * rr * a * b + b * b;
        qj += q;
        g_nr += q * dl_dnr;
        g_mt += q * dl_dnt * (-ist[j]);
        g_lr += q * (T(-0.5) + dl_dnr * (T(-0.5) * a));
        g_lt += q * (T(-0.5) + dl_dnt * (T(-0.5) * b));
        g_r += q * (a * b / D - Q * rr / (D * D) + rr / D);
      }
      const T w = std::exp(c[0] - log_z);
      // The loss is −total: negate every d(total)/d(·).
      g[0] = scale * (w - qj);
      g[1] = c[1] > T(0) ? scale * (g_nr * isr[j]) : T(0);  // ∂n_ρ/∂μ_ρ = −1/σ_ρ
      g[2] = -scale * g_mt;
      g[3] = (c[3] > -lclamp && c[3] < lclamp) ? -scale * g_lr : T(0);
      g[4] = (c[4] > -lclamp && c[4] < lclamp) ? -scale * g_lt : T(0);
      g[5] = -scale * g_r * rs * (T(1) - th[j] * th[j]);
    }
  }
  return -total;
}

}  // namespace lhmp::nemo
