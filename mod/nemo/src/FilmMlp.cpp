// The NeMo spatial MLP, FiLM modulation and head (NetworkParts.hpp; docs/nemo.md).

#include <cmath>

#include "LayerNorm.hpp"
#include "lhmp/nemo/NetworkParts.hpp"

namespace lhmp::nemo {

using detail::layerNormBackward;
using detail::layerNormForward;

namespace {

// PyTorch's default Linear init: weight and bias U(±1/√in), in that order.
template <class T>
void usualInit(T* p, const LinearSlot& s, std::mt19937_64& rng) {
  nn::pytorchDefaultInit(p, s, rng);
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
  using VecC = Eigen::Map<const typename NetTypes<T>::Vector>;
  const ParamLayout& L = layout_;
  const int n = static_cast<int>(x0.cols());
  nn::linearForward(p, L.sp1, x0, s.z1);
  if (masks)
    for (int i = 0; i < n; ++i) s.z1.col(i) *= masks[kDropSpatial1 * n + i];
  s.a1 = nn::relu(s.z1);
  if (cfg_.layer_norm) {
    s.n1 = s.a1;
    layerNormForward(s.n1, s.rstd1, VecC(p + L.ln1.g, L.ln1.n), VecC(p + L.ln1.b, L.ln1.n), s.a1);
  }
  nn::linearForward(p, L.sp2, s.a1, s.z2);
  if (masks)
    for (int i = 0; i < n; ++i) s.z2.col(i) *= masks[kDropSpatial2 * n + i];
  if (cfg_.layer_norm) {
    s.a2 = nn::relu(s.z2);
    layerNormForward(s.a2, s.rstd2, VecC(p + L.ln2.g, L.ln2.n), VecC(p + L.ln2.b, L.ln2.n), s.hxy);
  } else {
    s.hxy = nn::relu(s.z2);
  }
}

template <class T>
void FilmMlp<T>::modulate(const T* p, const Matrix& tf, int nt, const int* time_index,
                          const T* masks, Saved& s) const {
  const ParamLayout& L = layout_;
  const int n = static_cast<int>(s.hxy.cols());
  const int F = cfg_.spatial_out;
  nn::linearForward(p, L.film, tf, s.fp);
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
  nn::linearForward(p, L.head, head_in, out);
}

template <class T>
auto FilmMlp<T>::backwardHeadAndFilm(const T* p, const T* d_out_ptr, int n, const Matrix* tf,
                                     const T* masks, Saved& s, T* grad) const -> Matrix& {
  using MapC = Eigen::Map<const Matrix>;
  const ParamLayout& L = layout_;
  const int F = cfg_.spatial_out;
  MapC d_out(d_out_ptr, L.head.out, n);
  const Matrix& head_in = cfg_.usesFilm() ? s.hm : s.hxy;
  nn::linearBackwardParams(L.head, d_out, head_in, grad);
  nn::linearBackwardInput(p, L.head, d_out, s.d_hm);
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
  nn::linearBackwardParams(L.film, s.d_fz, *tf, grad);
  nn::linearBackwardInput(p, L.film, s.d_fz, s.d_features);
  return s.d_features;
}

template <class T>
void FilmMlp<T>::backwardSpatial(const T* p, const Matrix& x0, int n, const T* masks, Saved& s,
                                 T* grad, Matrix& d_x0) const {
  using VecC = Eigen::Map<const typename NetTypes<T>::Vector>;
  using VecG = Eigen::Map<typename NetTypes<T>::Vector>;
  const ParamLayout& L = layout_;
  Matrix& d_a2 = s.d_a;
  if (cfg_.layer_norm) {
    layerNormBackward(s.d_hxy, s.a2, s.rstd2, VecC(p + L.ln2.g, L.ln2.n),
                      VecG(grad + L.ln2.g, L.ln2.n), VecG(grad + L.ln2.b, L.ln2.n), d_a2);
  } else {
    d_a2 = s.d_hxy;
  }
  nn::reluBackward(d_a2, s.z2);
  if (masks)
    for (int i = 0; i < n; ++i) d_a2.col(i) *= masks[kDropSpatial2 * n + i];
  nn::linearBackwardParams(L.sp2, d_a2, s.a1, grad);
  nn::linearBackwardInput(p, L.sp2, d_a2, s.d_b);
  Matrix& d_a1 = s.d_b;
  if (cfg_.layer_norm) {
    layerNormBackward(s.d_b, s.n1, s.rstd1, VecC(p + L.ln1.g, L.ln1.n),
                      VecG(grad + L.ln1.g, L.ln1.n), VecG(grad + L.ln1.b, L.ln1.n), s.d_a);
    std::swap(s.d_a, s.d_b);
  }
  nn::reluBackward(d_a1, s.z1);
  if (masks)
    for (int i = 0; i < n; ++i) d_a1.col(i) *= masks[kDropSpatial1 * n + i];
  nn::linearBackwardParams(L.sp1, d_a1, x0, grad);
  nn::linearBackwardInput(p, L.sp1, d_a1, d_x0);
}

template class FilmMlp<float>;
template class FilmMlp<double>;

}  // namespace lhmp::nemo
