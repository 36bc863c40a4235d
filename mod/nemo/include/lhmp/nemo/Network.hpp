#pragma once
// The NeMo network (docs/nemo.md) as a function of one flat parameter buffer: forward() saves the
// activations in a Workspace that backward() consumes. Templated on the scalar type: float for
// training and queries, double for the finite-difference gradient checks.
//
// Math-to-code (docs/nemo.md):
//   feature grid, bilinear, lower index clamped   -> Network::gatherGrid / scatterGrid
//   spatial MLP [x̂, ŷ, f_s] → 128 → 64, ReLU       -> forward(): z1/a1, z2/hxy
//   SIREN sin(ω0 (W t̂ + b)), 1 → 128 → 64         -> forward(): u1/s1, u2/s2
//   FiLM z = tanh(W s + b), γ = 1 + 0.1 g, h = γ ⊙ h_xy + β  -> forward(): fz, hm
//   head Linear(64 → 6J)                          -> forward(): out
//   output activations and the semi-wrapped NLL   -> Loss.hpp

#include <Eigen/Core>
#include <Eigen/StdVector>
#include <cstddef>
#include <random>
#include <vector>

#include "lhmp/nemo/NemoConfig.hpp"

namespace lhmp::nemo {

/// Offsets of one Linear layer (weight out × in column-major, then bias) in the flat buffer.
struct LinearSlot {
  std::size_t w = 0, b = 0;
  int out = 0, in = 0;
};
/// Offsets of one LayerNorm (gain, bias).
struct NormSlot {
  std::size_t g = 0, b = 0;
  int n = 0;
};

/// Where every parameter lives in the flat buffer. The grid is stored row by row (y), then column
/// (x), then feature, so one cell's C features are contiguous.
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

/// Float buffers aligned as Eigen's own allocations (64 bytes with AVX-512). Eigen's vectorised
/// kernels peel a different number of scalar (non-FMA) iterations depending on a pointer's
/// alignment, so buffers handed to the network must be aligned alike for bitwise reproducible
/// results across runs and processes.
using AlignedFloats = std::vector<float, Eigen::aligned_allocator<float>>;

/// Dropout sites of the ETH/UCY variant; masks hold one value per sample (0 or 1/(1 − p)).
enum DropoutSite { kDropSpatial1 = 0, kDropSpatial2 = 1, kDropSiren = 2, kDropFilm = 3 };
inline constexpr int kDropoutSites = 4;

template <class T>
class Network {
 public:
  using Matrix = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>;
  using Vector = Eigen::Matrix<T, Eigen::Dynamic, 1>;
  using RowVector = Eigen::Matrix<T, 1, Eigen::Dynamic>;

  /// Throws InvalidArgument if the config is invalid.
  explicit Network(const NetworkConfig& cfg);

  const NetworkConfig& config() const { return cfg_; }
  const ParamLayout& layout() const { return layout_; }
  std::size_t numParams() const { return layout_.total; }
  int outputDim() const { return 6 * cfg_.components; }

  /// The published initialisation (docs/nemo.md), drawn from rng in a fixed order.
  void initialise(T* params, std::mt19937_64& rng) const;

  /// A batch of n samples. x̂, ŷ are normalised positions; times are τ ∈ [0, 1] per time column.
  /// time_index[i] picks sample i's time column (nullptr: n_times == n, column i). Dropout masks
  /// (kDropoutSites × n, column-major by site: mask[site * n + i]) are given only while training.
  struct Batch {
    const T* x_hat = nullptr;
    const T* y_hat = nullptr;
    int n = 0;
    const T* tau = nullptr;
    int n_times = 0;
    const int* time_index = nullptr;
    const T* dropout_masks = nullptr;
  };

  /// Saved activations, one column per sample (or per time column for the time branch).
  struct Workspace {
    Matrix x0, z1, a1, n1, z2, a2, hxy;  // spatial branch
    RowVector rstd1, rstd2;
    Matrix u1, s1, c1, u2, s2, c2, e, et, eo, fp, fz;  // time branch + FiLM (per time column)
    RowVector rstd_t;
    Matrix hm, out;  // modulated features, head output (6J × n)
    // backward scratch
    Matrix d_hm, d_hxy, d_fz, d_et, d_e, d_s1, d_a, d_b, d_x0;
    std::vector<int> cell;   // lower-left grid cell per sample
    std::vector<T> fu, fv;   // fractional offsets per sample
    std::vector<int> tcell;  // time-grid lower bin per sample
    std::vector<T> tfrac;
  };

  /// Computes ws.out (6J × n). Thread-safe for distinct workspaces.
  void forward(const T* params, const Batch& batch, Workspace& ws) const;

  /// Adds d(loss)/d(params) to grad given d(loss)/d(out) (6J × n, column-major). Requires the
  /// forward() of the same batch in ws and one time column per sample (time_index == nullptr).
  void backward(const T* params, const Batch& batch, Workspace& ws, const T* d_out, T* grad) const;

 private:
  NetworkConfig cfg_;
  ParamLayout layout_;
};

extern template class Network<float>;
extern template class Network<double>;

}  // namespace lhmp::nemo
