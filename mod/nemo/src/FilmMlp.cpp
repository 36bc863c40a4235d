// The NeMo spatial MLP, FiLM modulation and head (NetworkParts.hpp; docs/nemo.md).

#include <cmath>

#include "LayerNorm.hpp"
#include "lhmp/nemo/NetworkParts.hpp"

namespace lhmp::nemo {

using detail::layerNormBackward;
using detail::layerNormForward;
using detail::uniformInit;

namespace {

// PyTorch's default Linear init: weight and bias U(±1/√in), in that order.
template <class T>
void usualInit(T* p, const LinearSlot& s, std::mt19937_64& rng) {
  const double bound = 1.0 / std::sqrt(static_cast<double>(s.in));
  uniformInit(p, s.w, static_cast<std::size_t>(s.out) * s.in, bound, rng);
  uniformInit(p, s.b, s.out, bound, rng);
}

template <class T>
void onesInit(T* p, const NormSlot& s) {
  for (int i = 0; i < s.n; ++i) {
    p[s.g + i] = T(1);
    p[s.b + i] = T(0);
  }
}

}  // namespace

template <class T>
FilmMlp<T>::FilmMlp(const NetworkConfig& cfg, const ParamLayout& layout)
    : cfg_(cfg), layout_(layout) {}

template <class T>
void FilmMlp<T>::initialiseSpatial(T* p, std::mt19937_64& rng) const {
  usualInit(p, layout_.sp1, rng);
  if (cfg_.layer_norm) onesInit(p, layout_.ln1);
  usualInit(p, layout_.sp2, rng);
  if (cfg_.layer_norm) onesInit(p, layout_.ln2);
}

template <class T>
void FilmMlp<T>::initialiseFilmAndHead(T* p, std::mt19937_64& rng) const {
  if (cfg_.usesFilm()) usualInit(p, layout_.film, rng);
  usualInit(p, layout_.head, rng);
  // Only the SIREN/FiLM model sets the special head bias; the official time-grid and Fourier
  // models (MoDGMMFeatureTimeModel, MoDGMMFeatureFFModel) keep PyTorch's default U(±1/√in) bias.
  if (!cfg_.usesFilm()) return;
  const T bias[6] = {T(0), T(0.1), T(0), T(-1.386), T(-1.386), T(0)};
  for (int j = 0; j < cfg_.components; ++j)
    for (int k = 0; k < 6; ++k) p[layout_.head.b + 6 * j + k] = bias[k];
}

template <class T>
void FilmMlp<T>::forwardSpatial(const T* p, const Matrix& x0, const T* masks, Saved& s) const {
  using MapC = Eigen::Map<const Matrix>;
  using VecC = Eigen::Map<const typename NetTypes<T>::Vector>;
  const ParamLayout& L = layout_;
  const int n = static_cast<int>(x0.cols());
  MapC W1(p + L.sp1.w, L.sp1.out, L.sp1.in);
  VecC b1(p + L.sp1.b, L.sp1.out);
  s.z1.resize(L.sp1.out, n);
  s.z1.noalias() = W1 * x0;
  s.z1.colwise() += b1;
  if (masks)
    for (int i = 0; i < n; ++i) s.z1.col(i) *= masks[kDropSpatial1 * n + i];
  s.a1 = s.z1.cwiseMax(T(0));
  if (cfg_.layer_norm) {
    s.n1 = s.a1;
    layerNormForward(s.n1, s.rstd1, VecC(p + L.ln1.g, L.ln1.n), VecC(p + L.ln1.b, L.ln1.n), s.a1);
  }
  MapC W2(p + L.sp2.w, L.sp2.out, L.sp2.in);
  VecC b2(p + L.sp2.b, L.sp2.out);
  s.z2.resize(L.sp2.out, n);
  s.z2.noalias() = W2 * s.a1;
  s.z2.colwise() += b2;
  if (masks)
    for (int i = 0; i < n; ++i) s.z2.col(i) *= masks[kDropSpatial2 * n + i];
  if (cfg_.layer_norm) {
    s.a2 = s.z2.cwiseMax(T(0));
    layerNormForward(s.a2, s.rstd2, VecC(p + L.ln2.g, L.ln2.n), VecC(p + L.ln2.b, L.ln2.n), s.hxy);
  } else {
    s.hxy = s.z2.cwiseMax(T(0));
  }
}

template <class T>
void FilmMlp<T>::modulate(const T* p, const Matrix& tf, int nt, const int* time_index,
                          const T* masks, Saved& s) const {
  using MapC = Eigen::Map<const Matrix>;
  using VecC = Eigen::Map<const typename NetTypes<T>::Vector>;
  const ParamLayout& L = layout_;
  const int n = static_cast<int>(s.hxy.cols());
  const int F = cfg_.spatial_out;
  MapC FW(p + L.film.w, L.film.out, L.film.in);
  VecC fb(p + L.film.b, L.film.out);
  s.fp.resize(L.film.out, nt);
  s.fp.noalias() = FW * tf;
  s.fp.colwise() += fb;
  if (masks)
    for (int i = 0; i < nt; ++i) s.fp.col(i) *= masks[kDropFilm * n + i];
  s.fz = s.fp.array().tanh().matrix();
  s.hm.resize(F, n);
  for (int i = 0; i < n; ++i) {
    const int j = time_index ? time_index[i] : i;
    s.hm.col(i) = (T(1) + T(0.1) * s.fz.col(j).head(F).array()) * s.hxy.col(i).array() +
                  s.fz.col(j).tail(F).array();
  }
}

template <class T>
void FilmMlp<T>::forwardHead(const T* p, Saved& s, Matrix& out) const {
  const ParamLayout& L = layout_;
  const Matrix& head_in = cfg_.usesFilm() ? s.hm : s.hxy;
  Eigen::Map<const Matrix> HW(p + L.head.w, L.head.out, L.head.in);
  Eigen::Map<const typename NetTypes<T>::Vector> hb(p + L.head.b, L.head.out);
  out.resize(L.head.out, head_in.cols());
  out.noalias() = HW * head_in;
  out.colwise() += hb;
}

template <class T>
auto FilmMlp<T>::backwardHeadAndFilm(const T* p, const T* d_out_ptr, int n, const Matrix* tf,
                                     const T* masks, Saved& s, T* grad) const -> Matrix& {
  using MapC = Eigen::Map<const Matrix>;
  using MapG = Eigen::Map<Matrix>;
  using VecG = Eigen::Map<typename NetTypes<T>::Vector>;
  const ParamLayout& L = layout_;
  const int F = cfg_.spatial_out;
  MapC d_out(d_out_ptr, L.head.out, n);
  const Matrix& head_in = cfg_.usesFilm() ? s.hm : s.hxy;
  MapG(grad + L.head.w, L.head.out, L.head.in).noalias() += d_out * head_in.transpose();
  VecG(grad + L.head.b, L.head.out) += d_out.rowwise().sum();
  s.d_hm.resize(F, n);
  s.d_hm.noalias() = MapC(p + L.head.w, L.head.out, L.head.in).transpose() * d_out;
  if (!cfg_.usesFilm()) {
    std::swap(s.d_hxy, s.d_hm);
    return s.d_features;
  }
  s.d_hxy.resize(F, n);
  s.d_fz.resize(2 * F, n);
  for (int i = 0; i < n; ++i) {
    s.d_hxy.col(i) =
        s.d_hm.col(i).cwiseProduct((T(1) + T(0.1) * s.fz.col(i).head(F).array()).matrix());
    s.d_fz.col(i).head(F) = T(0.1) * s.d_hm.col(i).cwiseProduct(s.hxy.col(i));
    s.d_fz.col(i).tail(F) = s.d_hm.col(i);
  }
  s.d_fz.array() *= (T(1) - s.fz.array().square());
  if (masks)
    for (int i = 0; i < n; ++i) s.d_fz.col(i) *= masks[kDropFilm * n + i];
  MapG(grad + L.film.w, L.film.out, L.film.in).noalias() += s.d_fz * tf->transpose();
  VecG(grad + L.film.b, L.film.out) += s.d_fz.rowwise().sum();
  s.d_features.resize(F, n);
  s.d_features.noalias() = MapC(p + L.film.w, L.film.out, L.film.in).transpose() * s.d_fz;
  return s.d_features;
}

template <class T>
void FilmMlp<T>::backwardSpatial(const T* p, const Matrix& x0, int n, const T* masks, Saved& s,
                                 T* grad, Matrix& d_x0) const {
  using MapC = Eigen::Map<const Matrix>;
  using VecC = Eigen::Map<const typename NetTypes<T>::Vector>;
  using MapG = Eigen::Map<Matrix>;
  using VecG = Eigen::Map<typename NetTypes<T>::Vector>;
  const ParamLayout& L = layout_;
  Matrix& d_a2 = s.d_a;
  if (cfg_.layer_norm) {
    layerNormBackward(s.d_hxy, s.a2, s.rstd2, VecC(p + L.ln2.g, L.ln2.n),
                      VecG(grad + L.ln2.g, L.ln2.n), VecG(grad + L.ln2.b, L.ln2.n), d_a2);
  } else {
    d_a2 = s.d_hxy;
  }
  d_a2.array() *= (s.z2.array() > T(0)).template cast<T>();
  if (masks)
    for (int i = 0; i < n; ++i) d_a2.col(i) *= masks[kDropSpatial2 * n + i];
  MapG(grad + L.sp2.w, L.sp2.out, L.sp2.in).noalias() += d_a2 * s.a1.transpose();
  VecG(grad + L.sp2.b, L.sp2.out) += d_a2.rowwise().sum();
  s.d_b.resize(L.sp2.in, n);
  s.d_b.noalias() = MapC(p + L.sp2.w, L.sp2.out, L.sp2.in).transpose() * d_a2;
  Matrix& d_a1 = s.d_b;
  if (cfg_.layer_norm) {
    layerNormBackward(s.d_b, s.n1, s.rstd1, VecC(p + L.ln1.g, L.ln1.n),
                      VecG(grad + L.ln1.g, L.ln1.n), VecG(grad + L.ln1.b, L.ln1.n), s.d_a);
    std::swap(s.d_a, s.d_b);
  }
  d_a1.array() *= (s.z1.array() > T(0)).template cast<T>();
  if (masks)
    for (int i = 0; i < n; ++i) d_a1.col(i) *= masks[kDropSpatial1 * n + i];
  MapG(grad + L.sp1.w, L.sp1.out, L.sp1.in).noalias() += d_a1 * x0.transpose();
  VecG(grad + L.sp1.b, L.sp1.out) += d_a1.rowwise().sum();
  d_x0.resize(L.input_dim, n);
  d_x0.noalias() = MapC(p + L.sp1.w, L.sp1.out, L.sp1.in).transpose() * d_a1;
}

template class FilmMlp<float>;
template class FilmMlp<double>;

}  // namespace lhmp::nemo
