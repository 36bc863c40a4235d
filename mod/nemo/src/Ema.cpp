// Parameter averaging of the trainer (training.ema_decay; Trainer.hpp): the weight of a step and
// one averaging step.

#include <Eigen/Core>
#include <algorithm>

#include "lhmp/nemo/Trainer.hpp"

namespace lhmp::nemo {

double emaWeight(double decay, std::int64_t step) {
  const double t = static_cast<double>(std::max<std::int64_t>(step, 1));
  return 1.0 - std::min(decay, (t - 1.0) / t);
}

void emaUpdate(float* average, const float* params, std::size_t n, double decay,
               std::int64_t step) {
  const Eigen::Map<const Eigen::ArrayXf> p(params, static_cast<Eigen::Index>(n));
  Eigen::Map<Eigen::ArrayXf> avg(average, static_cast<Eigen::Index>(n));
  if (step <= 1) {
    avg = p;  // exactly, whatever the buffer held
    return;
  }
  avg += static_cast<float>(emaWeight(decay, step)) * (p - avg);
}

}  // namespace lhmp::nemo
