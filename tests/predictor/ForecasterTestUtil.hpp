#pragma once
// Shared by the forecaster tests: the network's raw output for one observed window, to check what
// ForecasterPredictor serves against decodeMixture of the same numbers.
#include <Eigen/Core>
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

}  // namespace lhmp::predictor::testing
