#include "lhmp/nemo/Network.hpp"

#include <algorithm>
#include <cmath>

#include "lhmp/mod/Error.hpp"

namespace lhmp::nemo {
namespace {

constexpr double kTwoPiD = 6.283185307179586476925;

LinearSlot linear(std::size_t& off, int out, int in) {
  LinearSlot s;
  s.out = out;
  s.in = in;
  s.w = off;
  off += static_cast<std::size_t>(out) * in;
  s.b = off;
  off += out;
  return s;
}

NormSlot norm(std::size_t& off, int n) {
  NormSlot s;
  s.n = n;
  s.g = off;
  off += n;
  s.b = off;
  off += n;
  return s;
}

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

// LayerNorm over each column (eps 1e-5 as PyTorch): xhat and 1/std saved, out = g ⊙ xhat + b.
template <class M, class R, class V>
void layerNormForward(M& x_to_hat, R& rstd, const V& g, const V& b, M& out) {
  using T = typename M::Scalar;
  const int n = static_cast<int>(x_to_hat.cols());
  const T inv_f = T(1) / T(x_to_hat.rows());
  rstd.resize(n);
  out.resize(x_to_hat.rows(), n);
  for (int i = 0; i < n; ++i) {
    auto c = x_to_hat.col(i);
    const T mean = c.sum() * inv_f;
    c.array() -= mean;
    const T var = c.squaredNorm() * inv_f;
    const T rs = T(1) / std::sqrt(var + T(1e-5));
    rstd(i) = rs;
    c *= rs;
    out.col(i) = c.cwiseProduct(g) + b;
  }
}

// Backward of layerNormForward: dy → dx (in place into dx), gradients of g and b accumulated.
template <class M, class R, class V, class GV>
void layerNormBackward(const M& dy, const M& xhat, const R& rstd, const V& g, GV&& dg, GV&& db,
                       M& dx) {
  using T = typename M::Scalar;
  const int n = static_cast<int>(dy.cols());
  const T inv_f = T(1) / T(dy.rows());
  dg += dy.cwiseProduct(xhat).rowwise().sum();
  db += dy.rowwise().sum();
  dx.resize(dy.rows(), n);
  for (int i = 0; i < n; ++i) {
    auto dxh = (dy.col(i).cwiseProduct(g)).eval();
    const T m1 = dxh.sum() * inv_f;
    const T m2 = dxh.dot(xhat.col(i)) * inv_f;
    dx.col(i) = rstd(i) * (dxh.array() - m1 - xhat.col(i).array() * m2).matrix();
  }
}

}  // namespace

ParamLayout::ParamLayout(const NetworkConfig& cfg) {
  std::size_t off = 0;
  grid = off;
  grid_size = static_cast<std::size_t>(cfg.grid_height) * cfg.grid_width * cfg.grid_features;
  off += grid_size;
  switch (cfg.time_encoding) {
    case TimeEncoding::kSiren:
      time_feature_dim = 0;
      break;
    case TimeEncoding::kGrid:
      time_feature_dim = cfg.time_grid_features;
      time_grid = off;
      time_grid_size = static_cast<std::size_t>(cfg.time_grid_bins) * cfg.time_grid_features;
      off += time_grid_size;
      break;
    case TimeEncoding::kFourier:
      time_feature_dim = 2 * cfg.fourier_frequencies;
      break;
  }
  input_dim = cfg.usesFilm() ? 2 + cfg.grid_features : 3 + time_feature_dim + cfg.grid_features;
  sp1 = linear(off, cfg.spatial_hidden, input_dim);
  if (cfg.layer_norm) ln1 = norm(off, cfg.spatial_hidden);
  sp2 = linear(off, cfg.spatial_out, cfg.spatial_hidden);
  if (cfg.layer_norm) ln2 = norm(off, cfg.spatial_out);
  if (cfg.usesFilm()) {
    siren1 = linear(off, cfg.siren_hidden, 1);
    siren2 = linear(off, cfg.spatial_out, cfg.siren_hidden);
    if (cfg.layer_norm) ln_t = norm(off, cfg.spatial_out);
    film = linear(off, 2 * cfg.spatial_out, cfg.spatial_out);
  }
  head = linear(off, 6 * cfg.components, cfg.spatial_out);
  total = off;
}

template <class T>
Network<T>::Network(const NetworkConfig& cfg) : cfg_(cfg), layout_((cfg.validate(), cfg)) {}

template <class T>
void Network<T>::initialise(T* p, std::mt19937_64& rng) const {
  const ParamLayout& L = layout_;
  std::normal_distribution<double> normal(0.0, 1.0);
  auto uniform = [&](std::size_t off, std::size_t count, double bound) {
    std::uniform_real_distribution<double> u(-bound, bound);
    for (std::size_t i = 0; i < count; ++i) p[off + i] = static_cast<T>(u(rng));
  };
  auto usual = [&](const LinearSlot& s) {  // PyTorch's default Linear init
    const double bound = 1.0 / std::sqrt(static_cast<double>(s.in));
    uniform(s.w, static_cast<std::size_t>(s.out) * s.in, bound);
    uniform(s.b, s.out, bound);
  };
  auto ones = [&](const NormSlot& s) {
    for (int i = 0; i < s.n; ++i) {
      p[s.g + i] = T(1);
      p[s.b + i] = T(0);
    }
  };
  for (std::size_t i = 0; i < L.grid_size; ++i) p[L.grid + i] = static_cast<T>(normal(rng));
  for (std::size_t i = 0; i < L.time_grid_size; ++i)
    p[L.time_grid + i] = static_cast<T>(normal(rng));
  usual(L.sp1);
  if (cfg_.layer_norm) ones(L.ln1);
  usual(L.sp2);
  if (cfg_.layer_norm) ones(L.ln2);
  if (cfg_.usesFilm()) {
    // SIREN: first layer U(−1/in, 1/in), later U(−√(6/in)/ω0, √(6/in)/ω0), biases 0.
    uniform(L.siren1.w, L.siren1.out, 1.0 / L.siren1.in);
    std::fill(p + L.siren1.b, p + L.siren1.b + L.siren1.out, T(0));
    uniform(L.siren2.w, static_cast<std::size_t>(L.siren2.out) * L.siren2.in,
            std::sqrt(6.0 / L.siren2.in) / cfg_.siren_omega_hidden);
    std::fill(p + L.siren2.b, p + L.siren2.b + L.siren2.out, T(0));
    if (cfg_.layer_norm) ones(L.ln_t);
    usual(L.film);
  }
  usual(L.head);
  // Head bias per component: [weight 0, μ_ρ 0.1, μ_θ 0, log σ_ρ² −1.386, log σ_θ² −1.386, r 0].
  const T bias[6] = {T(0), T(0.1), T(0), T(-1.386), T(-1.386), T(0)};
  for (int j = 0; j < cfg_.components; ++j)
    for (int k = 0; k < 6; ++k) p[L.head.b + 6 * j + k] = bias[k];
}

template <class T>
void Network<T>::forward(const T* p, const Batch& bt, Workspace& ws) const {
  using MapC = Eigen::Map<const Matrix>;
  using VecC = Eigen::Map<const Vector>;
  const ParamLayout& L = layout_;
  const int n = bt.n;
  const int H = cfg_.grid_height, W = cfg_.grid_width, C = cfg_.grid_features;
  const int F = cfg_.spatial_out;
  const int fs0 = L.input_dim - C;
  const T* masks = bt.dropout_masks;
  auto tauOf = [&](int i) { return bt.tau[bt.time_index ? bt.time_index[i] : i]; };

  // Input: [x̂, ŷ, (τ, f_t), f_s] with the bilinear grid lookup.
  ws.x0.resize(L.input_dim, n);
  ws.cell.resize(n);
  ws.fu.resize(n);
  ws.fv.resize(n);
  const T* G = p + L.grid;
  const T sx = T(0.5) * T(W - 1), sy = T(0.5) * T(H - 1);
  for (int i = 0; i < n; ++i) {
    const T xh = bt.x_hat[i], yh = bt.y_hat[i];
    ws.x0(0, i) = xh;
    ws.x0(1, i) = yh;
    T fu, fv;
    const int iu = clampedCell((xh + T(1)) * sx, W, fu);
    const int iv = clampedCell((yh + T(1)) * sy, H, fv);
    ws.cell[i] = iv * W + iu;
    ws.fu[i] = fu;
    ws.fv[i] = fv;
    const T* g00 = G + static_cast<std::size_t>(iv * W + iu) * C;
    const T* g01 = g00 + C;
    const T* g10 = g00 + static_cast<std::size_t>(W) * C;
    const T* g11 = g10 + C;
    const T w00 = (T(1) - fu) * (T(1) - fv), w01 = fu * (T(1) - fv), w10 = (T(1) - fu) * fv,
            w11 = fu * fv;
    T* dst = ws.x0.col(i).data() + fs0;
    for (int c = 0; c < C; ++c) dst[c] = w00 * g00[c] + w01 * g01[c] + w10 * g10[c] + w11 * g11[c];
  }
  if (!cfg_.usesFilm()) {
    ws.tcell.resize(n);
    ws.tfrac.resize(n);
    const int Ft = L.time_feature_dim;
    for (int i = 0; i < n; ++i) {
      const T tau = tauOf(i);
      ws.x0(2, i) = tau;
      T* dst = ws.x0.col(i).data() + 3;
      if (cfg_.time_encoding == TimeEncoding::kGrid) {
        const int K = cfg_.time_grid_bins;
        const T pos = tau * T(K);
        const T fl = std::floor(pos);
        const T fr = pos - fl;
        const long long k = static_cast<long long>(fl);
        const int k0 = static_cast<int>(((k % K) + K) % K);
        const int k1 = (k0 + 1) % K;
        ws.tcell[i] = k0;
        ws.tfrac[i] = fr;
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

  // Spatial MLP.
  {
    MapC W1(p + L.sp1.w, L.sp1.out, L.sp1.in);
    VecC b1(p + L.sp1.b, L.sp1.out);
    ws.z1.resize(L.sp1.out, n);
    ws.z1.noalias() = W1 * ws.x0;
    ws.z1.colwise() += b1;
    if (masks)
      for (int i = 0; i < n; ++i) ws.z1.col(i) *= masks[kDropSpatial1 * n + i];
    ws.a1 = ws.z1.cwiseMax(T(0));
    if (cfg_.layer_norm) {
      ws.n1 = ws.a1;
      layerNormForward(ws.n1, ws.rstd1, VecC(p + L.ln1.g, L.ln1.n), VecC(p + L.ln1.b, L.ln1.n),
                       ws.a1);
    }
    MapC W2(p + L.sp2.w, L.sp2.out, L.sp2.in);
    VecC b2(p + L.sp2.b, L.sp2.out);
    ws.z2.resize(L.sp2.out, n);
    ws.z2.noalias() = W2 * ws.a1;
    ws.z2.colwise() += b2;
    if (masks)
      for (int i = 0; i < n; ++i) ws.z2.col(i) *= masks[kDropSpatial2 * n + i];
    if (cfg_.layer_norm) {
      ws.a2 = ws.z2.cwiseMax(T(0));
      layerNormForward(ws.a2, ws.rstd2, VecC(p + L.ln2.g, L.ln2.n), VecC(p + L.ln2.b, L.ln2.n),
                       ws.hxy);
    } else {
      ws.hxy = ws.z2.cwiseMax(T(0));
    }
  }

  const Matrix* head_in = &ws.hxy;
  if (cfg_.usesFilm()) {
    const int nt = bt.n_times;
    const T w0 = T(cfg_.siren_omega_first), w1 = T(cfg_.siren_omega_hidden);
    VecC sw1(p + L.siren1.w, L.siren1.out);
    VecC sb1(p + L.siren1.b, L.siren1.out);
    ws.u1.resize(L.siren1.out, nt);
    for (int j = 0; j < nt; ++j) ws.u1.col(j) = w0 * (sw1 * (T(2) * bt.tau[j] - T(1)) + sb1);
    ws.s1 = ws.u1.array().sin().matrix();
    ws.c1 = ws.u1.array().cos().matrix();
    MapC SW2(p + L.siren2.w, L.siren2.out, L.siren2.in);
    VecC sb2(p + L.siren2.b, L.siren2.out);
    ws.u2.resize(L.siren2.out, nt);
    ws.u2.noalias() = SW2 * ws.s1;
    ws.u2.colwise() += sb2;
    ws.u2 *= w1;
    ws.s2 = ws.u2.array().sin().matrix();
    ws.c2 = ws.u2.array().cos().matrix();
    ws.e = ws.s2;
    if (masks)
      for (int i = 0; i < nt; ++i) ws.e.col(i) *= masks[kDropSiren * n + i];
    const Matrix* film_in = &ws.e;
    if (cfg_.layer_norm) {
      ws.et = ws.e;  // becomes x̂ of the LayerNorm
      layerNormForward(ws.et, ws.rstd_t, VecC(p + L.ln_t.g, L.ln_t.n), VecC(p + L.ln_t.b, L.ln_t.n),
                       ws.eo);
      film_in = &ws.eo;
    }
    MapC FW(p + L.film.w, L.film.out, L.film.in);
    VecC fb(p + L.film.b, L.film.out);
    ws.fp.resize(L.film.out, nt);
    ws.fp.noalias() = FW * (*film_in);
    ws.fp.colwise() += fb;
    if (masks)
      for (int i = 0; i < nt; ++i) ws.fp.col(i) *= masks[kDropFilm * n + i];
    ws.fz = ws.fp.array().tanh().matrix();
    ws.hm.resize(F, n);
    for (int i = 0; i < n; ++i) {
      const int j = bt.time_index ? bt.time_index[i] : i;
      ws.hm.col(i) = (T(1) + T(0.1) * ws.fz.col(j).head(F).array()) * ws.hxy.col(i).array() +
                     ws.fz.col(j).tail(F).array();
    }
    head_in = &ws.hm;
  }
  MapC HW(p + L.head.w, L.head.out, L.head.in);
  VecC hb(p + L.head.b, L.head.out);
  ws.out.resize(L.head.out, n);
  ws.out.noalias() = HW * (*head_in);
  ws.out.colwise() += hb;
}

template <class T>
void Network<T>::backward(const T* p, const Batch& bt, Workspace& ws, const T* d_out_ptr,
                          T* grad) const {
  using MapC = Eigen::Map<const Matrix>;
  using VecC = Eigen::Map<const Vector>;
  using MapG = Eigen::Map<Matrix>;
  using VecG = Eigen::Map<Vector>;
  const ParamLayout& L = layout_;
  const int n = bt.n;
  if (bt.time_index != nullptr || bt.n_times != n)
    throw InvalidArgument("Network::backward: needs one time column per sample");
  const int H = cfg_.grid_height, W = cfg_.grid_width, C = cfg_.grid_features;
  (void)H;
  const int F = cfg_.spatial_out;
  const int fs0 = L.input_dim - C;
  const T* masks = bt.dropout_masks;
  MapC d_out(d_out_ptr, L.head.out, n);

  const Matrix& head_in = cfg_.usesFilm() ? ws.hm : ws.hxy;
  MapG(grad + L.head.w, L.head.out, L.head.in).noalias() += d_out * head_in.transpose();
  VecG(grad + L.head.b, L.head.out) += d_out.rowwise().sum();
  ws.d_hm.resize(F, n);
  ws.d_hm.noalias() = MapC(p + L.head.w, L.head.out, L.head.in).transpose() * d_out;

  if (cfg_.usesFilm()) {
    const T w0 = T(cfg_.siren_omega_first), w1 = T(cfg_.siren_omega_hidden);
    ws.d_hxy.resize(F, n);
    ws.d_fz.resize(2 * F, n);
    for (int i = 0; i < n; ++i) {
      ws.d_hxy.col(i) =
          ws.d_hm.col(i).cwiseProduct((T(1) + T(0.1) * ws.fz.col(i).head(F).array()).matrix());
      ws.d_fz.col(i).head(F) = T(0.1) * ws.d_hm.col(i).cwiseProduct(ws.hxy.col(i));
      ws.d_fz.col(i).tail(F) = ws.d_hm.col(i);
    }
    ws.d_fz.array() *= (T(1) - ws.fz.array().square());
    if (masks)
      for (int i = 0; i < n; ++i) ws.d_fz.col(i) *= masks[kDropFilm * n + i];
    const Matrix& film_in = cfg_.layer_norm ? ws.eo : ws.e;
    MapG(grad + L.film.w, L.film.out, L.film.in).noalias() += ws.d_fz * film_in.transpose();
    VecG(grad + L.film.b, L.film.out) += ws.d_fz.rowwise().sum();
    ws.d_et.resize(F, n);
    ws.d_et.noalias() = MapC(p + L.film.w, L.film.out, L.film.in).transpose() * ws.d_fz;
    if (cfg_.layer_norm) {
      layerNormBackward(ws.d_et, ws.et, ws.rstd_t, VecC(p + L.ln_t.g, F), VecG(grad + L.ln_t.g, F),
                        VecG(grad + L.ln_t.b, F), ws.d_e);
    } else {
      ws.d_e = ws.d_et;
    }
    if (masks)
      for (int i = 0; i < n; ++i) ws.d_e.col(i) *= masks[kDropSiren * n + i];
    ws.d_e.array() *= ws.c2.array() * w1;  // d(loss)/d(W s1 + b) of the second SIREN layer
    MapG(grad + L.siren2.w, L.siren2.out, L.siren2.in).noalias() += ws.d_e * ws.s1.transpose();
    VecG(grad + L.siren2.b, L.siren2.out) += ws.d_e.rowwise().sum();
    ws.d_s1.resize(L.siren1.out, n);
    ws.d_s1.noalias() = MapC(p + L.siren2.w, L.siren2.out, L.siren2.in).transpose() * ws.d_e;
    ws.d_s1.array() *= ws.c1.array() * w0;
    VecG gw1(grad + L.siren1.w, L.siren1.out);
    for (int i = 0; i < n; ++i) gw1 += ws.d_s1.col(i) * (T(2) * bt.tau[i] - T(1));
    VecG(grad + L.siren1.b, L.siren1.out) += ws.d_s1.rowwise().sum();
  } else {
    std::swap(ws.d_hxy, ws.d_hm);
  }

  // Spatial branch.
  Matrix& d_a2 = ws.d_a;
  if (cfg_.layer_norm) {
    layerNormBackward(ws.d_hxy, ws.a2, ws.rstd2, VecC(p + L.ln2.g, L.ln2.n),
                      VecG(grad + L.ln2.g, L.ln2.n), VecG(grad + L.ln2.b, L.ln2.n), d_a2);
  } else {
    d_a2 = ws.d_hxy;
  }
  d_a2.array() *= (ws.z2.array() > T(0)).template cast<T>();
  if (masks)
    for (int i = 0; i < n; ++i) d_a2.col(i) *= masks[kDropSpatial2 * n + i];
  MapG(grad + L.sp2.w, L.sp2.out, L.sp2.in).noalias() += d_a2 * ws.a1.transpose();
  VecG(grad + L.sp2.b, L.sp2.out) += d_a2.rowwise().sum();
  ws.d_b.resize(L.sp2.in, n);
  ws.d_b.noalias() = MapC(p + L.sp2.w, L.sp2.out, L.sp2.in).transpose() * d_a2;
  Matrix& d_a1 = ws.d_b;
  if (cfg_.layer_norm) {
    layerNormBackward(ws.d_b, ws.n1, ws.rstd1, VecC(p + L.ln1.g, L.ln1.n),
                      VecG(grad + L.ln1.g, L.ln1.n), VecG(grad + L.ln1.b, L.ln1.n), ws.d_a);
    std::swap(ws.d_a, ws.d_b);
  }
  d_a1.array() *= (ws.z1.array() > T(0)).template cast<T>();
  if (masks)
    for (int i = 0; i < n; ++i) d_a1.col(i) *= masks[kDropSpatial1 * n + i];
  MapG(grad + L.sp1.w, L.sp1.out, L.sp1.in).noalias() += d_a1 * ws.x0.transpose();
  VecG(grad + L.sp1.b, L.sp1.out) += d_a1.rowwise().sum();
  ws.d_x0.resize(L.input_dim, n);
  ws.d_x0.noalias() = MapC(p + L.sp1.w, L.sp1.out, L.sp1.in).transpose() * d_a1;

  // Scatter into the feature grid (and the time grid).
  T* gG = grad + L.grid;
  for (int i = 0; i < n; ++i) {
    const T fu = ws.fu[i], fv = ws.fv[i];
    const T w00 = (T(1) - fu) * (T(1) - fv), w01 = fu * (T(1) - fv), w10 = (T(1) - fu) * fv,
            w11 = fu * fv;
    T* g00 = gG + static_cast<std::size_t>(ws.cell[i]) * C;
    T* g01 = g00 + C;
    T* g10 = g00 + static_cast<std::size_t>(W) * C;
    T* g11 = g10 + C;
    const T* src = ws.d_x0.col(i).data() + fs0;
    for (int c = 0; c < C; ++c) {
      const T d = src[c];
      g00[c] += w00 * d;
      g01[c] += w01 * d;
      g10[c] += w10 * d;
      g11[c] += w11 * d;
    }
  }
  if (cfg_.time_encoding == TimeEncoding::kGrid) {
    const int K = cfg_.time_grid_bins, Ft = L.time_feature_dim;
    for (int i = 0; i < n; ++i) {
      const int k0 = ws.tcell[i], k1 = (k0 + 1) % K;
      const T fr = ws.tfrac[i];
      T* t0 = grad + L.time_grid + static_cast<std::size_t>(k0) * Ft;
      T* t1 = grad + L.time_grid + static_cast<std::size_t>(k1) * Ft;
      const T* src = ws.d_x0.col(i).data() + 3;
      for (int c = 0; c < Ft; ++c) {
        t0[c] += (T(1) - fr) * src[c];
        t1[c] += fr * src[c];
      }
    }
  }
}

template class Network<float>;
template class Network<double>;

}  // namespace lhmp::nemo
