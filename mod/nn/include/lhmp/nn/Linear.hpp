#pragma once
// lhmp::nn — fully connected layers on one flat parameter buffer, shared by the NeMo network and
// the learned forecaster (docs/forecaster.md). A layer's weight is out × in, column-major, then
// its bias (LinearSlot). Activations are column per sample (features × n). Forward writes, and
// backward accumulates (+=) the parameter gradient into the same slots of a gradient buffer.
//
//   z = W x + b                      -> linearForward
//   dW += dz xᵀ, db += Σ dz, dx = Wᵀ dz  -> linearBackward
//   a = max(z, 0)                    -> relu; da ⊙ [z > 0] -> reluBackward
//   PyTorch's default Linear init: W and b U(±1/√in), in that order -> pytorchDefaultInit

#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <random>

namespace lhmp::nn {

/// Offsets of one Linear layer (weight out × in column-major, then bias) in the flat buffer.
struct LinearSlot {
  std::size_t w = 0, b = 0;
  int out = 0, in = 0;
  std::size_t size() const { return static_cast<std::size_t>(out) * in + out; }
};

/// A slot for an out × in layer at `offset`; advances offset past it.
inline LinearSlot placeLinear(std::size_t& offset, int out, int in) {
  LinearSlot s;
  s.out = out;
  s.in = in;
  s.w = offset;
  s.b = offset + static_cast<std::size_t>(out) * in;
  offset = s.b + out;
  return s;
}

/// U(−bound, bound) into count entries from off, in order.
template <class T>
void uniformInit(T* p, std::size_t off, std::size_t count, double bound, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-bound, bound);
  for (std::size_t i = 0; i < count; ++i) p[off + i] = static_cast<T>(u(rng));
}

/// PyTorch's default Linear init (Kaiming-uniform with a = √5, which is U(±1/√in) for the weight,
/// and U(±1/√in) for the bias), weight then bias, in buffer order.
template <class T>
void pytorchDefaultInit(T* p, const LinearSlot& s, std::mt19937_64& rng) {
  const double bound = 1.0 / std::sqrt(static_cast<double>(s.in));
  uniformInit(p, s.w, static_cast<std::size_t>(s.out) * s.in, bound, rng);
  uniformInit(p, s.b, s.out, bound, rng);
}

/// z (out × n) = W x + b.
template <class T, class M>
void linearForward(const T* p, const LinearSlot& s, const M& x,
                   Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>& z) {
  using Matrix = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>;
  using Vector = Eigen::Matrix<T, Eigen::Dynamic, 1>;
  Eigen::Map<const Matrix> W(p + s.w, s.out, s.in);
  Eigen::Map<const Vector> b(p + s.b, s.out);
  z.resize(s.out, x.cols());
  z.noalias() = W * x;
  z.colwise() += b;
}

/// Accumulates dW += dz xᵀ and db += Σ_columns dz into grad.
template <class T, class MD, class MX>
void linearBackwardParams(const LinearSlot& s, const MD& dz, const MX& x, T* grad) {
  using Matrix = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>;
  using Vector = Eigen::Matrix<T, Eigen::Dynamic, 1>;
  Eigen::Map<Matrix>(grad + s.w, s.out, s.in).noalias() += dz * x.transpose();
  Eigen::Map<Vector>(grad + s.b, s.out) += dz.rowwise().sum();
}

/// dx (in × n) = Wᵀ dz.
template <class T, class MD>
void linearBackwardInput(const T* p, const LinearSlot& s, const MD& dz,
                         Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>& dx) {
  using Matrix = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>;
  dx.resize(s.in, dz.cols());
  dx.noalias() = Eigen::Map<const Matrix>(p + s.w, s.out, s.in).transpose() * dz;
}

/// a = max(z, 0).
template <class M>
M relu(const M& z) {
  return z.cwiseMax(typename M::Scalar(0));
}

/// d ← d ⊙ [z > 0] (d(loss)/d(a) becomes d(loss)/d(z)).
template <class M, class Z>
void reluBackward(M& d, const Z& z) {
  using T = typename M::Scalar;
  d.array() *= (z.array() > T(0)).template cast<T>();
}

}  // namespace lhmp::nn
