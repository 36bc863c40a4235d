#pragma once
// LayerNorm over each column (eps 1e-5, as PyTorch) and the uniform initialiser, shared by the NeMo
// network's parts.

#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <random>

#include "lhmp/nn/Linear.hpp"

namespace lhmp::nemo::detail {

// x_to_hat becomes x̂ in place; 1/std is saved per column; out = g ⊙ x̂ + b.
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

// Backward of layerNormForward: dy → dx, gradients of g and b accumulated.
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

// U(−bound, bound) into count entries from off, in order (lhmp::nn).
using nn::uniformInit;

}  // namespace lhmp::nemo::detail
