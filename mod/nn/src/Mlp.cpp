// The multilayer perceptron of lhmp::nn (Mlp.hpp).

#include "lhmp/nn/Mlp.hpp"

#include <string>

#include "lhmp/mod/Error.hpp"

namespace lhmp::nn {

template <class T>
Mlp<T>::Mlp(std::vector<int> widths, std::size_t offset) : widths_(std::move(widths)) {
  if (widths_.size() < 2)
    throw InvalidArgument("Mlp: " + std::to_string(widths_.size()) +
                          " widths; at least an input and an output width");
  for (const int w : widths_)
    if (w < 1) throw InvalidArgument("Mlp: width " + std::to_string(w) + "; every width ≥ 1");
  std::size_t off = offset;
  for (std::size_t l = 0; l + 1 < widths_.size(); ++l)
    layers_.push_back(placeLinear(off, widths_[l + 1], widths_[l]));
  params_ = off - offset;
}

template <class T>
void Mlp<T>::initialise(T* p, std::mt19937_64& rng) const {
  for (const auto& s : layers_) pytorchDefaultInit(p, s, rng);
}

template <class T>
auto Mlp<T>::forward(const T* p, const Matrix& x, Workspace& ws) const -> const Matrix& {
  const std::size_t L = layers_.size();
  ws.z.resize(L);
  ws.a.resize(L - 1);
  for (std::size_t l = 0; l < L; ++l) {
    linearForward(p, layers_[l], l == 0 ? x : ws.a[l - 1], ws.z[l]);
    if (l + 1 < L) ws.a[l] = relu(ws.z[l]);
  }
  return ws.z.back();
}

template <class T>
void Mlp<T>::backward(const T* p, const Matrix& x, Workspace& ws, const Matrix& d_out, T* grad,
                      Matrix* d_x) const {
  const std::size_t L = layers_.size();
  ws.d = d_out;
  for (std::size_t l = L; l-- > 0;) {
    const Matrix& in = l == 0 ? x : ws.a[l - 1];
    linearBackwardParams(layers_[l], ws.d, in, grad);
    if (l == 0 && !d_x) break;
    linearBackwardInput(p, layers_[l], ws.d, ws.d_prev);
    if (l == 0) {
      *d_x = ws.d_prev;
      break;
    }
    reluBackward(ws.d_prev, ws.z[l - 1]);
    std::swap(ws.d, ws.d_prev);
  }
}

template class Mlp<float>;
template class Mlp<double>;

}  // namespace lhmp::nn
