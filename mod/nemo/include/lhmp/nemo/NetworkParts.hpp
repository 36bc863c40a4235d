#pragma once
// The three parts of the NeMo network (docs/nemo.md), joined by Network (Network.hpp):
//
//   FeatureGrid   learnable H × W × C grid, bilinear lookup f_s(x̂, ŷ)
//   TimeEncoder   SIREN (feeds FiLM), or the time-grid / Fourier ablations (concatenated to the
//                 MLP input); nothing for time_encoding none (a static map)
//   FilmMlp       spatial MLP [x̂, ŷ, (τ, f_t), f_s] → h_xy, FiLM modulation by the time
//                 features, head Linear(F → 6J)
//
// Each part owns its slots of the one flat parameter buffer (ParamLayout, in the model file's
// order), initialises them, and has its own forward and backward that save and consume their
// activations in the part's own Saved struct. Gradients are accumulated (+=) into the same slots
// of a gradient buffer of the same layout. No part checks its input: Network::forward() does.

#include <Eigen/Core>
#include <cstddef>
#include <random>
#include <vector>

#include "lhmp/nemo/NemoConfig.hpp"
#include "lhmp/nn/Linear.hpp"

namespace lhmp::nemo {

/// Offsets of one Linear layer (weight out × in column-major, then bias) in the flat buffer
/// (lhmp::nn, shared with the learned forecaster).
using nn::LinearSlot;
/// Offsets of one LayerNorm (gain, bias).
struct NormSlot {
  std::size_t g = 0, b = 0;
  int n = 0;
};

/// Where every parameter lives in the flat buffer, in this order: feature grid (row by row (y),
/// then column (x), then feature, so one cell's C features are contiguous), time grid (ablation
/// only), sp1, ln1, sp2, ln2, siren1, siren2, ln_t, film, head. The order is the model file's
/// and the initialisation's; it must not change.
struct ParamLayout {
  explicit ParamLayout(const NetworkConfig& cfg);
  std::size_t grid = 0, grid_size = 0;
  std::size_t time_grid = 0, time_grid_size = 0;  ///< time-grid ablation only
  LinearSlot sp1, sp2, siren1, siren2, film, head;
  NormSlot ln1, ln2, ln_t;   ///< LayerNorms of the ETH/UCY variant (n = 0 when off)
  int input_dim = 0;         ///< width of the spatial MLP input
  int time_feature_dim = 0;  ///< concatenated time features (grid / Fourier ablations)
  std::size_t total = 0;
};

/// Dropout sites of the ETH/UCY variant; masks hold one value per sample (0 or 1/(1 − p)).
enum DropoutSite { kDropSpatial1 = 0, kDropSpatial2 = 1, kDropSiren = 2, kDropFilm = 3 };
inline constexpr int kDropoutSites = 4;

template <class T>
struct NetTypes {
  using Matrix = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>;
  using Vector = Eigen::Matrix<T, Eigen::Dynamic, 1>;
  using RowVector = Eigen::Matrix<T, 1, Eigen::Dynamic>;
};

/// Learnable feature grid; writes f_s into rows [row0, row0 + C) of the MLP input.
template <class T>
class FeatureGrid {
 public:
  using Matrix = typename NetTypes<T>::Matrix;
  struct Saved {
    std::vector<int> cell;  // lower-left grid cell per sample
    std::vector<T> fu, fv;  // fractional offsets per sample
  };
  FeatureGrid(const NetworkConfig& cfg, const ParamLayout& layout);
  /// N(0, 1) per entry, in buffer order (one normal distribution shared with the time grid, so
  /// the draws continue exactly where the grid's stop).
  void initialise(T* params, std::mt19937_64& rng, std::normal_distribution<double>& normal) const;
  /// Bilinear lookup u = (x̂ + 1)/2 · (W − 1), v = (ŷ + 1)/2 · (H − 1) (grid_index unit:
  /// u = x̂ · (W − 1), v = ŷ · (H − 1)); the lower corner is clamped to [0, W − 2] × [0, H − 2],
  /// the fractions are not (points outside extrapolate).
  void forward(const T* params, const T* x_hat, const T* y_hat, int n, int row0, Matrix& x0,
               Saved& s) const;
  /// Scatters rows [row0, row0 + C) of d_x0 into the grid's gradient.
  void backward(const Saved& s, const Matrix& d_x0, int row0, int n, T* grad) const;

 private:
  std::size_t offset_;
  int height_, width_, features_;
  bool unit_;
};

/// The time encoding: SIREN for the FiLM models, or features concatenated to the MLP input.
template <class T>
class TimeEncoder {
 public:
  using Matrix = typename NetTypes<T>::Matrix;
  using RowVector = typename NetTypes<T>::RowVector;
  struct Saved {
    Matrix u1, s1, c1, u2, s2, c2, e, et, eo;  // SIREN layers, dropout, LayerNorm (per column)
    RowVector rstd_t;
    std::vector<int> tcell;  // time-grid lower bin per sample
    std::vector<T> tfrac;
    Matrix d_e, d_s1;  // backward scratch
  };
  TimeEncoder(const NetworkConfig& cfg, const ParamLayout& layout);
  /// The time-grid table, N(0, 1) (time-grid ablation; nothing otherwise).
  void initialiseTable(T* params, std::mt19937_64& rng,
                       std::normal_distribution<double>& normal) const;
  /// SIREN: first layer U(−1/in, 1/in), the second U(±√(6/in)/ω0), biases 0, LayerNorm 1/0.
  void initialiseSiren(T* params, std::mt19937_64& rng) const;

  /// SIREN on nt time columns τ (input t̂ = 2τ − 1); masks as Network::Batch (site × n). Returns
  /// the F × nt features FiLM consumes (after dropout and LayerNorm where configured).
  const Matrix& forwardSiren(const T* params, const T* tau, int nt, const T* masks, int n,
                             Saved& s) const;
  /// Given d(loss)/d(features) (F × n, one time column per sample), accumulates the SIREN's
  /// gradient. d_features is consumed (overwritten).
  void backwardSiren(const T* params, const T* tau, int n, const T* masks, Matrix& d_features,
                     Saved& s, T* grad) const;

  /// Ablations: writes τ into row 2 and the time features into rows [3, 3 + F_t) of x0; sample
  /// i's τ is tau[time_index[i]] (time_index nullptr: tau[i]).
  void forwardConcat(const T* params, const T* tau, const int* time_index, int n, Matrix& x0,
                     Saved& s) const;
  /// Scatters rows [3, 3 + F_t) of d_x0 into the time grid's gradient (Fourier: nothing).
  void backwardConcat(const Saved& s, const Matrix& d_x0, int n, T* grad) const;

 private:
  NetworkConfig cfg_;
  ParamLayout layout_;
};

/// Spatial MLP, FiLM and head.
template <class T>
class FilmMlp {
 public:
  using Matrix = typename NetTypes<T>::Matrix;
  using RowVector = typename NetTypes<T>::RowVector;
  struct Saved {
    Matrix z1, a1, n1, z2, a2, hxy;  // spatial branch
    RowVector rstd1, rstd2;
    Matrix fp, fz, hm;  // FiLM pre-activation, tanh, modulated features
    Matrix d_hm, d_hxy, d_fz, d_features, d_a, d_b;  // backward scratch
  };
  FilmMlp(const NetworkConfig& cfg, const ParamLayout& layout);
  /// PyTorch's default Linear init U(±1/√in), LayerNorm 1/0; the head bias per component is
  /// [weight 0, μ_ρ 0.1, μ_θ 0, log σ_ρ² −1.386, log σ_θ² −1.386, r 0].
  void initialiseSpatial(T* params, std::mt19937_64& rng) const;
  void initialiseFilmAndHead(T* params, std::mt19937_64& rng) const;

  /// x0 (input_dim × n) → h_xy (F × n), with dropout and LayerNorm where configured.
  void forwardSpatial(const T* params, const Matrix& x0, const T* masks, Saved& s) const;
  /// FiLM: z = tanh(W f + b) per time column, γ = 1 + 0.1 g, h = γ ⊙ h_xy + β; time_index picks
  /// each sample's column (nullptr: column i).
  void modulate(const T* params, const Matrix& time_features, int nt, const int* time_index,
                const T* masks, Saved& s) const;
  /// Head: out (6J × n) from h (FiLM models) or h_xy.
  void forwardHead(const T* params, Saved& s, Matrix& out) const;

  /// From d(loss)/d(out): head and FiLM gradients; returns d(loss)/d(time features) (F × n, FiLM
  /// models only; time_features as given to modulate()) and leaves d(loss)/d(h_xy) in s.
  Matrix& backwardHeadAndFilm(const T* params, const T* d_out, int n, const Matrix* time_features,
                              const T* masks, Saved& s, T* grad) const;
  /// From d(loss)/d(h_xy) in s: the spatial MLP's gradients and d(loss)/d(x0) into d_x0.
  void backwardSpatial(const T* params, const Matrix& x0, int n, const T* masks, Saved& s, T* grad,
                       Matrix& d_x0) const;

 private:
  NetworkConfig cfg_;
  ParamLayout layout_;
};

}  // namespace lhmp::nemo
