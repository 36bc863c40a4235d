#pragma once
// lhmp::nn — one Adam step on a slice of a flat float buffer, as torch.optim.Adam (and AdamW's
// decoupled weight decay): m ← β1 m + (1 − β1) g, v ← β2 v + (1 − β2) g², p ← p (1 − lr·wd),
// p ← p − (lr / (1 − β1ᵗ)) m / (√v / √(1 − β2ᵗ) + ε). Shared by NeMo's trainer and the learned
// forecaster; the expression is the trainer's, so results are bitwise those of the code before
// the extraction.

#include <Eigen/Core>
#include <cmath>
#include <cstdint>

namespace lhmp::nn {

/// The scalars of step t (from 1).
struct AdamStep {
  float step_size = 0.f;  ///< lr / (1 − β1ᵗ)
  float bc2_sqrt = 1.f;   ///< √(1 − β2ᵗ)
  float b1 = 0.9f, b2 = 0.999f, eps = 1e-8f;
  float decay = 0.f;  ///< lr · weight decay (0: plain Adam)
  static AdamStep at(std::int64_t t, double lr, double beta1, double beta2, double epsilon,
                     double weight_decay = 0.0) {
    AdamStep s;
    const double bc1 = 1.0 - std::pow(beta1, static_cast<double>(t));
    const double bc2 = 1.0 - std::pow(beta2, static_cast<double>(t));
    s.step_size = static_cast<float>(lr / bc1);
    s.bc2_sqrt = static_cast<float>(std::sqrt(bc2));
    s.b1 = static_cast<float>(beta1);
    s.b2 = static_cast<float>(beta2);
    s.eps = static_cast<float>(epsilon);
    s.decay = static_cast<float>(lr * weight_decay);
    return s;
  }
};

using FloatSlice = Eigen::Map<Eigen::ArrayXf>;

/// One step on the slice: p, m, v are updated in place from the gradient g.
inline void adamUpdate(FloatSlice& p, FloatSlice& m, FloatSlice& v, const FloatSlice& g,
                       const AdamStep& s) {
  m = s.b1 * m + (1.f - s.b1) * g;
  v = s.b2 * v + (1.f - s.b2) * g.square();
  if (s.decay > 0) p *= 1.f - s.decay;  // decoupled weight decay (AdamW), before the step
  p -= s.step_size * m / (v.sqrt() / s.bc2_sqrt + s.eps);
}

}  // namespace lhmp::nn
