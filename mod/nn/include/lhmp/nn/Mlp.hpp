#pragma once
// lhmp::nn — a multilayer perceptron on one flat parameter buffer: Linear → ReLU → … → Linear (no
// activation after the last layer). Layer l's slot follows layer l − 1's (LinearSlot order:
// weight, then bias). Templated on the scalar: float for training and prediction, double for the
// finite-difference gradient checks.

#include <Eigen/Core>
#include <cstddef>
#include <random>
#include <vector>

#include "lhmp/nn/Linear.hpp"

namespace lhmp::nn {

template <class T>
class Mlp {
 public:
  using Matrix = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>;

  /// widths = [input, hidden..., output], at least two entries, each ≥ 1; throws InvalidArgument
  /// otherwise. The layers start at `offset` of the buffer.
  explicit Mlp(std::vector<int> widths, std::size_t offset = 0);

  const std::vector<int>& widths() const { return widths_; }
  const std::vector<LinearSlot>& layers() const { return layers_; }
  int inputDim() const { return widths_.front(); }
  int outputDim() const { return widths_.back(); }
  /// Parameters of all layers (the buffer holds offset + numParams() at least).
  std::size_t numParams() const { return params_; }

  /// PyTorch's default Linear init, layer by layer.
  void initialise(T* params, std::mt19937_64& rng) const;

  /// Saved activations (one column per sample).
  struct Workspace {
    std::vector<Matrix> z;  ///< pre-activations per layer (the last is the output)
    std::vector<Matrix> a;  ///< ReLU outputs of the hidden layers
    Matrix d, d_prev;       ///< backward scratch
  };
  /// Returns the output (outputDim × n), which lives in ws.
  const Matrix& forward(const T* params, const Matrix& x, Workspace& ws) const;
  /// Adds d(loss)/d(params) to grad given d(loss)/d(output) (outputDim × n), after the forward()
  /// of the same x in ws. d_x: d(loss)/d(x) when not null.
  void backward(const T* params, const Matrix& x, Workspace& ws, const Matrix& d_out, T* grad,
                Matrix* d_x = nullptr) const;

 private:
  std::vector<int> widths_;
  std::vector<LinearSlot> layers_;
  std::size_t params_ = 0;
};

extern template class Mlp<float>;
extern template class Mlp<double>;

}  // namespace lhmp::nn
