#pragma once
// The NeMo network (docs/nemo.md) as a function of one flat parameter buffer: the composite of
// three parts (NetworkParts.hpp) — the feature grid, the time encoding (SIREN, time grid or
// Fourier) and the spatial MLP with FiLM and head. forward() saves the activations in a
// Workspace that backward() consumes. Templated on the scalar type: float for training and
// queries, double for the finite-difference gradient checks.
//
// Math-to-code (docs/nemo.md):
//   feature grid, bilinear, lower index clamped   -> FeatureGrid::forward / backward
//   spatial MLP [x̂, ŷ, f_s] → 128 → 64, ReLU       -> FilmMlp::forwardSpatial: z1/a1, z2/hxy
//   SIREN sin(ω0 (W t̂ + b)), 1 → 128 → 64         -> TimeEncoder::forwardSiren: u1/s1, u2/s2
//   time grid / Fourier features (ablations)      -> TimeEncoder::forwardConcat
//   FiLM z = tanh(W s + b), γ = 1 + 0.1 g, h = γ ⊙ h_xy + β  -> FilmMlp::modulate: fz, hm
//   head Linear(64 → 6J)                          -> FilmMlp::forwardHead: out
//   output activations and the semi-wrapped NLL   -> Loss.hpp
//
// The buffer contract: params (and grad) point to numParams() values laid out as ParamLayout
// says; forward() and backward() read params and never write it; backward() adds (+=) into
// grad, which the caller zeroes.

#include <Eigen/Core>
#include <Eigen/StdVector>
#include <cstddef>
#include <random>
#include <vector>

#include "lhmp/nemo/NemoConfig.hpp"
#include "lhmp/nemo/NetworkParts.hpp"

namespace lhmp::nemo {

/// Float buffers aligned as Eigen's own allocations (64 bytes with AVX-512). Eigen's vectorised
/// kernels peel a different number of scalar (non-FMA) iterations depending on a pointer's
/// alignment, so buffers handed to the network must be aligned alike for bitwise reproducible
/// results across runs and processes.
using AlignedFloats = std::vector<float, Eigen::aligned_allocator<float>>;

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
    Matrix x0;   ///< MLP input [x̂, ŷ, (τ, f_t), f_s] (input_dim × n)
    Matrix out;  ///< head output (6J × n)
    Matrix d_x0;
    typename FeatureGrid<T>::Saved grid;
    typename TimeEncoder<T>::Saved time;
    typename FilmMlp<T>::Saved mlp;
  };

  /// Computes ws.out (6J × n). Thread-safe for distinct workspaces. Checks the batch first and
  /// throws InvalidArgument (naming the field) for a null params, n < 0, null x̂/ŷ/τ with n > 0,
  /// n_times < 1, n_times ≠ n without a time_index, a time_index entry outside [0, n_times), or
  /// dropout masks with a time_index (masks need one time column per sample).
  void forward(const T* params, const Batch& batch, Workspace& ws) const;

  /// Adds d(loss)/d(params) to grad given d(loss)/d(out) (6J × n, column-major). Requires the
  /// forward() of the same batch in ws and one time column per sample (time_index == nullptr);
  /// throws InvalidArgument otherwise, or for null pointers.
  void backward(const T* params, const Batch& batch, Workspace& ws, const T* d_out, T* grad) const;

 private:
  void checkBatch(const T* params, const Batch& batch) const;

  NetworkConfig cfg_;
  ParamLayout layout_;
  FeatureGrid<T> grid_;
  TimeEncoder<T> time_;
  FilmMlp<T> mlp_;
};

extern template class Network<float>;
extern template class Network<double>;

}  // namespace lhmp::nemo
