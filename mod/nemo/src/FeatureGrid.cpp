// The NeMo feature grid (NetworkParts.hpp; docs/nemo.md): bilinear lookup and its scatter.

#include <cmath>

#include "lhmp/nemo/NetworkParts.hpp"

namespace lhmp::nemo {
namespace {

// Lower cell index clamped to [0, size − 2]; the fractional part is left unclamped, so points
// outside the bounds extrapolate (as in the published code).
template <class T>
int clampedCell(T u, int size, T& frac) {
  const T fl = std::floor(u);
  int i;
  if (fl < T(0))
    i = 0;
  else if (fl > T(size - 2))
    i = size - 2;
  else
    i = static_cast<int>(fl);
  frac = u - T(i);
  return i;
}

}  // namespace

template <class T>
FeatureGrid<T>::FeatureGrid(const NetworkConfig& cfg, const ParamLayout& layout)
    : offset_(layout.grid),
      height_(cfg.grid_height),
      width_(cfg.grid_width),
      features_(cfg.grid_features),
      unit_(cfg.grid_index == GridIndex::kUnit) {}

template <class T>
void FeatureGrid<T>::initialise(T* p, std::mt19937_64& rng,
                                std::normal_distribution<double>& normal) const {
  const std::size_t size = static_cast<std::size_t>(height_) * width_ * features_;
  for (std::size_t i = 0; i < size; ++i) p[offset_ + i] = static_cast<T>(normal(rng));
}

template <class T>
void FeatureGrid<T>::forward(const T* p, const T* x_hat, const T* y_hat, int n, int row0,
                             Matrix& x0, Saved& s) const {
  const int H = height_, W = width_, C = features_;
  s.cell.resize(n);
  s.fu.resize(n);
  s.fv.resize(n);
  const T* G = p + offset_;
  const T sx = T(0.5) * T(W - 1), sy = T(0.5) * T(H - 1);
  for (int i = 0; i < n; ++i) {
    const T xh = x_hat[i], yh = y_hat[i];
    T fu, fv;
    // unit (MoDGMMFeatureModel): x̂ · (W − 1), as that class computes it (one float product).
    const int iu = clampedCell(unit_ ? xh * T(W - 1) : (xh + T(1)) * sx, W, fu);
    const int iv = clampedCell(unit_ ? yh * T(H - 1) : (yh + T(1)) * sy, H, fv);
    s.cell[i] = iv * W + iu;
    s.fu[i] = fu;
    s.fv[i] = fv;
    const T* g00 = G + static_cast<std::size_t>(iv * W + iu) * C;
    const T* g01 = g00 + C;
    const T* g10 = g00 + static_cast<std::size_t>(W) * C;
    const T* g11 = g10 + C;
    const T w00 = (T(1) - fu) * (T(1) - fv), w01 = fu * (T(1) - fv), w10 = (T(1) - fu) * fv,
            w11 = fu * fv;
    T* dst = x0.col(i).data() + row0;
    for (int c = 0; c < C; ++c) dst[c] = w00 * g00[c] + w01 * g01[c] + w10 * g10[c] + w11 * g11[c];
  }
}

template <class T>
void FeatureGrid<T>::backward(const Saved& s, const Matrix& d_x0, int row0, int n, T* grad) const {
  const int W = width_, C = features_;
  T* gG = grad + offset_;
  for (int i = 0; i < n; ++i) {
    const T fu = s.fu[i], fv = s.fv[i];
    const T w00 = (T(1) - fu) * (T(1) - fv), w01 = fu * (T(1) - fv), w10 = (T(1) - fu) * fv,
            w11 = fu * fv;
    T* g00 = gG + static_cast<std::size_t>(s.cell[i]) * C;
    T* g01 = g00 + C;
    T* g10 = g00 + static_cast<std::size_t>(W) * C;
    T* g11 = g10 + C;
    const T* src = d_x0.col(i).data() + row0;
    for (int c = 0; c < C; ++c) {
      const T d = src[c];
      g00[c] += w00 * d;
      g01[c] += w01 * d;
      g10[c] += w10 * d;
      g11[c] += w11 * d;
    }
  }
}

template class FeatureGrid<float>;
template class FeatureGrid<double>;

}  // namespace lhmp::nemo
