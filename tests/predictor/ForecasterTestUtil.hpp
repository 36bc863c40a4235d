#pragma once
// Shared by the forecaster tests: the network's raw output for one observed window, to check what
// ForecasterPredictor serves against decodeMixture of the same numbers; a tiny model's settings.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "lhmp/nn/Mlp.hpp"
#include "lhmp/predictor/Forecaster.hpp"

namespace lhmp::predictor::testing {

/// The MLP's output (output_dim × 1) for the window `o` of a forecaster without map inputs (the
/// map-free MLP, or a mixture with none to read): forecasterInput, then the network.
inline Eigen::MatrixXf rawForecast(const ForecasterModel& model, const Observation& o) {
  const ForecasterHeader& h = model.header;
  std::vector<float> x(h.input_dim());
  forecasterInput(h, o.observed.data(), x.data());
  const nn::Mlp<float> net(h.widths);
  nn::Mlp<float>::Workspace ws;
  const Eigen::MatrixXf in = Eigen::Map<const Eigen::MatrixXf>(x.data(), h.input_dim(), 1);
  return net.forward(model.params.data(), in, ws);
}

/// A tiny model of `kind` on header h's grid: 4 steps; the mixture with 2 modes, map times 0 and 2
/// s, zero map inputs and a point head.
inline ForecasterHeader tinyHeader(ForecasterHeader h, const std::string& kind) {
  h.kind = kind;
  h.horizon_steps = 4;
  if (kind == "mixture") {
    h.modes = 2;
    h.map_times_s = {0, 2};
    h.map_zero = true;
    h.point_head = true;
  }
  return h;
}

/// A tiny training: 8 hidden units, 3 epochs of mini-batches of `batch`, one thread.
inline ForecasterTraining tinyTraining(int batch, int window_stride = 3) {
  ForecasterTraining t;
  t.hidden_width = 8;
  t.epochs = 3;
  t.batch_size = batch;
  t.threads = 1;
  t.window_stride_steps = window_stride;
  return t;
}

}  // namespace lhmp::predictor::testing
