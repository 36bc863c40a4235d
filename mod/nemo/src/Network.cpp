// The NeMo network: the parameter layout, the initialisation order and the composite of its three
// parts (NetworkParts.hpp).

#include "lhmp/nemo/Network.hpp"

#include <string>

#include "lhmp/mod/Error.hpp"

namespace lhmp::nemo {
namespace {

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

[[noreturn]] void badBatch(const std::string& what) {
  throw InvalidArgument("Network::forward: batch." + what);
}

}  // namespace

ParamLayout::ParamLayout(const NetworkConfig& cfg) {
  std::size_t off = 0;
  grid = off;
  grid_size = static_cast<std::size_t>(cfg.grid_height) * cfg.grid_width * cfg.grid_features;
  off += grid_size;
  switch (cfg.time_encoding) {
    case TimeEncoding::kSiren:
    case TimeEncoding::kNone:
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
  input_dim =
      cfg.concatenatesTime() ? 3 + time_feature_dim + cfg.grid_features : 2 + cfg.grid_features;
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
Network<T>::Network(const NetworkConfig& cfg)
    : cfg_(cfg),
      layout_((cfg.validate(), cfg)),
      grid_(cfg_, layout_),
      time_(cfg_, layout_),
      mlp_(cfg_, layout_) {}

template <class T>
void Network<T>::initialise(T* p, std::mt19937_64& rng) const {
  // The draws follow the buffer order (ParamLayout); one normal distribution serves both grids.
  std::normal_distribution<double> normal(0.0, 1.0);
  grid_.initialise(p, rng, normal);
  time_.initialiseTable(p, rng, normal);
  mlp_.initialiseSpatial(p, rng);
  time_.initialiseSiren(p, rng);
  mlp_.initialiseFilmAndHead(p, rng);
}

template <class T>
void Network<T>::checkBatch(const T* p, const Batch& bt) const {
  if (p == nullptr) throw InvalidArgument("Network::forward: params is null");
  if (bt.n < 0) badBatch("n = " + std::to_string(bt.n) + "; must be >= 0");
  if (bt.n == 0) return;
  if (bt.x_hat == nullptr || bt.y_hat == nullptr) badBatch("x_hat/y_hat is null with n > 0");
  if (bt.tau == nullptr) badBatch("tau is null with n > 0");
  if (bt.n_times < 1) badBatch("n_times = " + std::to_string(bt.n_times) + "; must be >= 1");
  if (bt.time_index == nullptr) {
    if (bt.n_times != bt.n)
      badBatch("n_times = " + std::to_string(bt.n_times) +
               "; must equal n = " + std::to_string(bt.n) + " without a time_index");
    return;
  }
  if (bt.dropout_masks != nullptr) badBatch("dropout_masks need one time column per sample");
  for (int i = 0; i < bt.n; ++i)
    if (bt.time_index[i] < 0 || bt.time_index[i] >= bt.n_times)
      badBatch("time_index[" + std::to_string(i) + "] = " + std::to_string(bt.time_index[i]) +
               "; must be in [0, n_times = " + std::to_string(bt.n_times) + ")");
}

template <class T>
void Network<T>::forward(const T* p, const Batch& bt, Workspace& ws) const {
  checkBatch(p, bt);
  const int n = bt.n;
  const T* masks = bt.dropout_masks;
  ws.x0.resize(layout_.input_dim, n);
  for (int i = 0; i < n; ++i) {
    ws.x0(0, i) = bt.x_hat[i];
    ws.x0(1, i) = bt.y_hat[i];
  }
  grid_.forward(p, bt.x_hat, bt.y_hat, n, layout_.input_dim - cfg_.grid_features, ws.x0, ws.grid);
  if (cfg_.concatenatesTime()) time_.forwardConcat(p, bt.tau, bt.time_index, n, ws.x0, ws.time);
  mlp_.forwardSpatial(p, ws.x0, masks, ws.mlp);
  if (cfg_.usesFilm()) {
    const auto& features = time_.forwardSiren(p, bt.tau, bt.n_times, masks, n, ws.time);
    mlp_.modulate(p, features, bt.n_times, bt.time_index, masks, ws.mlp);
  }
  mlp_.forwardHead(p, ws.mlp, ws.out);
}

template <class T>
void Network<T>::backward(const T* p, const Batch& bt, Workspace& ws, const T* d_out,
                          T* grad) const {
  const int n = bt.n;
  if (bt.time_index != nullptr || bt.n_times != n)
    throw InvalidArgument("Network::backward: needs one time column per sample");
  if (p == nullptr || d_out == nullptr || grad == nullptr)
    throw InvalidArgument("Network::backward: params, d_out and grad must not be null");
  if (ws.out.cols() != n)
    throw InvalidArgument("Network::backward: the workspace holds the forward() of " +
                          std::to_string(ws.out.cols()) + " samples, not " + std::to_string(n));
  const T* masks = bt.dropout_masks;
  const bool film = cfg_.usesFilm();
  const Matrix* features = film ? (cfg_.layer_norm ? &ws.time.eo : &ws.time.e) : nullptr;
  Matrix& d_features = mlp_.backwardHeadAndFilm(p, d_out, n, features, masks, ws.mlp, grad);
  if (film) time_.backwardSiren(p, bt.tau, n, masks, d_features, ws.time, grad);
  mlp_.backwardSpatial(p, ws.x0, n, masks, ws.mlp, grad, ws.d_x0);
  grid_.backward(ws.grid, ws.d_x0, layout_.input_dim - cfg_.grid_features, n, grad);
  time_.backwardConcat(ws.time, ws.d_x0, n, grad);
}

template class Network<float>;
template class Network<double>;

}  // namespace lhmp::nemo
