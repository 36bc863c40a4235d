// The feature-grid smoothness penalty of the trainer (training.grid_smoothness; Trainer.hpp).

#include "lhmp/nemo/Trainer.hpp"

namespace lhmp::nemo {

template <class T>
double gridSmoothnessPenalty(const T* grid, int height, int width, int features, T lambda,
                             T* grad) {
  // R = (λ/2) Σ over horizontally and vertically adjacent cells a, b of ‖G_a − G_b‖²;
  // ∂R/∂G_a = λ Σ_{b ∈ nbr(a)} (G_a − G_b) (minus λ times the discrete Laplacian).
  const int C = features;
  double r = 0.0;
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u) {
      const T* a = grid + (static_cast<std::size_t>(v) * width + u) * C;
      T* ga = grad ? grad + (static_cast<std::size_t>(v) * width + u) * C : nullptr;
      if (u + 1 < width) {
        const T* b = a + C;
        T* gb = ga ? ga + C : nullptr;
        for (int c = 0; c < C; ++c) {
          const T d = a[c] - b[c];
          r += static_cast<double>(d) * d;
          if (ga) ga[c] += lambda * d, gb[c] -= lambda * d;
        }
      }
      if (v + 1 < height) {
        const T* b = a + static_cast<std::size_t>(width) * C;
        T* gb = ga ? ga + static_cast<std::size_t>(width) * C : nullptr;
        for (int c = 0; c < C; ++c) {
          const T d = a[c] - b[c];
          r += static_cast<double>(d) * d;
          if (ga) ga[c] += lambda * d, gb[c] -= lambda * d;
        }
      }
    }
  return 0.5 * static_cast<double>(lambda) * r;
}
template double gridSmoothnessPenalty<float>(const float*, int, int, int, float, float*);
template double gridSmoothnessPenalty<double>(const double*, int, int, int, double, double*);

}  // namespace lhmp::nemo
