// The NeMo time encodings (NetworkParts.hpp; docs/nemo.md): SIREN for FiLM, and the time-grid and
// Fourier ablations concatenated to the MLP input.

#include <algorithm>
#include <cmath>

#include "LayerNorm.hpp"
#include "lhmp/nemo/NetworkParts.hpp"

namespace lhmp::nemo {
namespace {
constexpr double kTwoPiD = 6.283185307179586476925;
}  // namespace

using detail::layerNormBackward;
using detail::layerNormForward;
using detail::uniformInit;

template <class T>
TimeEncoder<T>::TimeEncoder(const NetworkConfig& cfg, const ParamLayout& layout)
    : cfg_(cfg), layout_(layout) {}

template <class T>
void TimeEncoder<T>::initialiseTable(T* p, std::mt19937_64& rng,
                                     std::normal_distribution<double>& normal) const {
  for (std::size_t i = 0; i < layout_.time_grid_size; ++i)
    p[layout_.time_grid + i] = static_cast<T>(normal(rng));
}

template <class T>
void TimeEncoder<T>::initialiseSiren(T* p, std::mt19937_64& rng) const {
  if (!cfg_.usesFilm()) return;
  const ParamLayout& L = layout_;
  uniformInit(p, L.siren1.w, L.siren1.out, 1.0 / L.siren1.in, rng);
  std::fill(p + L.siren1.b, p + L.siren1.b + L.siren1.out, T(0));
  uniformInit(p, L.siren2.w, static_cast<std::size_t>(L.siren2.out) * L.siren2.in,
              std::sqrt(6.0 / L.siren2.in) / cfg_.siren_omega_hidden, rng);
  std::fill(p + L.siren2.b, p + L.siren2.b + L.siren2.out, T(0));
  if (cfg_.layer_norm) {
    std::fill(p + L.ln_t.g, p + L.ln_t.g + L.ln_t.n, T(1));
    std::fill(p + L.ln_t.b, p + L.ln_t.b + L.ln_t.n, T(0));
  }
}

template <class T>
auto TimeEncoder<T>::forwardSiren(const T* p, const T* tau, int nt, const T* masks, int n,
                                  Saved& s) const -> const Matrix& {
  using MapC = Eigen::Map<const Matrix>;
  using VecC = Eigen::Map<const typename NetTypes<T>::Vector>;
  const ParamLayout& L = layout_;
  const T w0 = T(cfg_.siren_omega_first), w1 = T(cfg_.siren_omega_hidden);
  VecC sw1(p + L.siren1.w, L.siren1.out);
  VecC sb1(p + L.siren1.b, L.siren1.out);
  s.u1.resize(L.siren1.out, nt);
  for (int j = 0; j < nt; ++j) s.u1.col(j) = w0 * (sw1 * (T(2) * tau[j] - T(1)) + sb1);
  s.s1 = s.u1.array().sin().matrix();
  s.c1 = s.u1.array().cos().matrix();
  MapC SW2(p + L.siren2.w, L.siren2.out, L.siren2.in);
  VecC sb2(p + L.siren2.b, L.siren2.out);
  s.u2.resize(L.siren2.out, nt);
  s.u2.noalias() = SW2 * s.s1;
  s.u2.colwise() += sb2;
  s.u2 *= w1;
  s.s2 = s.u2.array().sin().matrix();
  s.c2 = s.u2.array().cos().matrix();
  s.e = s.s2;
  if (masks)
    for (int i = 0; i < nt; ++i) s.e.col(i) *= masks[kDropSiren * n + i];
  if (!cfg_.layer_norm) return s.e;
  s.et = s.e;  // becomes x̂ of the LayerNorm
  layerNormForward(s.et, s.rstd_t, VecC(p + L.ln_t.g, L.ln_t.n), VecC(p + L.ln_t.b, L.ln_t.n),
                   s.eo);
  return s.eo;
}

template <class T>
void TimeEncoder<T>::backwardSiren(const T* p, const T* tau, int n, const T* masks,
                                   Matrix& d_features, Saved& s, T* grad) const {
  using MapC = Eigen::Map<const Matrix>;
  using VecC = Eigen::Map<const typename NetTypes<T>::Vector>;
  using MapG = Eigen::Map<Matrix>;
  using VecG = Eigen::Map<typename NetTypes<T>::Vector>;
  const ParamLayout& L = layout_;
  const int F = cfg_.spatial_out;
  const T w0 = T(cfg_.siren_omega_first), w1 = T(cfg_.siren_omega_hidden);
  if (cfg_.layer_norm) {
    layerNormBackward(d_features, s.et, s.rstd_t, VecC(p + L.ln_t.g, F), VecG(grad + L.ln_t.g, F),
                      VecG(grad + L.ln_t.b, F), s.d_e);
  } else {
    s.d_e = d_features;
  }
  if (masks)
    for (int i = 0; i < n; ++i) s.d_e.col(i) *= masks[kDropSiren * n + i];
  s.d_e.array() *= s.c2.array() * w1;  // d(loss)/d(W s1 + b) of the second SIREN layer
  MapG(grad + L.siren2.w, L.siren2.out, L.siren2.in).noalias() += s.d_e * s.s1.transpose();
  VecG(grad + L.siren2.b, L.siren2.out) += s.d_e.rowwise().sum();
  s.d_s1.resize(L.siren1.out, n);
  s.d_s1.noalias() = MapC(p + L.siren2.w, L.siren2.out, L.siren2.in).transpose() * s.d_e;
  s.d_s1.array() *= s.c1.array() * w0;
  VecG gw1(grad + L.siren1.w, L.siren1.out);
  for (int i = 0; i < n; ++i) gw1 += s.d_s1.col(i) * (T(2) * tau[i] - T(1));
  VecG(grad + L.siren1.b, L.siren1.out) += s.d_s1.rowwise().sum();
}

template <class T>
void TimeEncoder<T>::forwardConcat(const T* p, const T* tau_in, const int* time_index, int n,
                                   Matrix& x0, Saved& s) const {
  const ParamLayout& L = layout_;
  s.tcell.resize(n);
  s.tfrac.resize(n);
  const int Ft = L.time_feature_dim;
  for (int i = 0; i < n; ++i) {
    const T tau = tau_in[time_index ? time_index[i] : i];
    x0(2, i) = tau;
    T* dst = x0.col(i).data() + 3;
    if (cfg_.time_encoding == TimeEncoding::kGrid) {
      const int K = cfg_.time_grid_bins;
      const T pos = tau * T(K);
      const T fl = std::floor(pos);
      const T fr = pos - fl;
      const long long k = static_cast<long long>(fl);
      const int k0 = static_cast<int>(((k % K) + K) % K);
      const int k1 = (k0 + 1) % K;
      s.tcell[i] = k0;
      s.tfrac[i] = fr;
      const T* t0 = p + L.time_grid + static_cast<std::size_t>(k0) * Ft;
      const T* t1 = p + L.time_grid + static_cast<std::size_t>(k1) * Ft;
      for (int c = 0; c < Ft; ++c) dst[c] = (T(1) - fr) * t0[c] + fr * t1[c];
    } else {
      for (int f = 0; f < cfg_.fourier_frequencies; ++f) {
        const T a = T(kTwoPiD) * T(1 << f) * tau;
        dst[2 * f] = std::sin(a);
        dst[2 * f + 1] = std::cos(a);
      }
    }
  }
}

template <class T>
void TimeEncoder<T>::backwardConcat(const Saved& s, const Matrix& d_x0, int n, T* grad) const {
  if (cfg_.time_encoding != TimeEncoding::kGrid) return;
  const int K = cfg_.time_grid_bins, Ft = layout_.time_feature_dim;
  for (int i = 0; i < n; ++i) {
    const int k0 = s.tcell[i], k1 = (k0 + 1) % K;
    const T fr = s.tfrac[i];
    T* t0 = grad + layout_.time_grid + static_cast<std::size_t>(k0) * Ft;
    T* t1 = grad + layout_.time_grid + static_cast<std::size_t>(k1) * Ft;
    const T* src = d_x0.col(i).data() + 3;
    for (int c = 0; c < Ft; ++c) {
      t0[c] += (T(1) - fr) * src[c];
      t1[c] += fr * src[c];
    }
  }
}

template class TimeEncoder<float>;
template class TimeEncoder<double>;

}  // namespace lhmp::nemo
