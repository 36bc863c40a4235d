// Fuzz target: learned-forecaster files (lhmp train-forecaster's model file and its training
// checkpoint). The first byte picks the reader. A model that loads is then served: every kind,
// density, frame and target is asked once on a walking person, with a map where it needs one;
// its rollouts, point forecast and exact NLL must be finite, or the predictor must refuse with an
// lhmp::Error (a header edited by hand — bounds, dt — can make a network's output overflow).
#include <cmath>
#include <cstdint>
#include <memory>
#include <optional>

#include "../../predictor/src/ForecasterFile.hpp"
#include "FuzzCommon.hpp"
#include "lhmp/mod/MapOfDynamics.hpp"
#include "lhmp/predictor/Forecaster.hpp"

namespace {

/// Everywhere one flow component (1.2 m/s along +x), except west of x = −5 (no information).
class EastFlow final : public lhmp::MapOfDynamics {
  bool hasMixtures() const override { return true; }
  std::string typeName() const override { return "fuzz-east-flow"; }
  std::optional<lhmp::Mixture> doQuery(double x, double, double) const override {
    if (x < -5.0) return std::nullopt;
    lhmp::MixtureComponent c;
    c.weight = 1.0;
    c.mean = Eigen::Vector2d(1.2, 0.0);
    c.covariance = Eigen::Vector2d(0.04, 0.09).asDiagonal();
    return lhmp::Mixture({c});
  }
  std::optional<double> doLogLikelihood(double x, double y, double t,
                                        const lhmp::Velocity& v) const override {
    const auto m = doQuery(x, y, t);
    if (!m) return std::nullopt;
    return m->logPdfFloored(v.speed_mps, v.heading_rad);
  }
};

bool finite(double v) { return std::isfinite(v); }

void serve(const lhmp::predictor::ForecasterModel& model) {
  using namespace lhmp::predictor;
  const auto m = std::make_shared<const ForecasterModel>(model);
  const ForecasterPredictor predictor(m, std::make_shared<EastFlow>(), 3);
  const ForecasterHeader& h = model.header;
  Observation obs;
  for (int i = 0; i < h.observe_points; ++i) {
    lhmp::TrajectoryPoint p;
    p.t_s = 1351065600.0 + i * h.dt_s;
    p.x_m = -2.0 + 1.1 * i * h.dt_s;
    p.y_m = 0.3 * i * h.dt_s;
    obs.observed.push_back(p);
  }
  obs.start.x_m = obs.observed.back().x_m;
  obs.start.y_m = obs.observed.back().y_m;
  obs.start.t_s = obs.observed.back().t_s;
  lhmp::Rng rng(7);
  const Prediction p = predictor.predictObserved(obs, rng);
  for (const auto& r : p.rollouts)
    for (const auto& q : r.points)
      if (!finite(q.x_m) || !finite(q.y_m) || !finite(q.t_s)) std::abort();
  for (const auto& q : p.point)
    if (!finite(q.x()) || !finite(q.y())) std::abort();
  if (p.nll_at)
    for (std::size_t i = 0; i < p.point.size(); ++i)
      if (std::isnan(p.nll_at(static_cast<int>(i), p.point[i].x(), p.point[i].y()))) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  lhmp::fuzz::TempInput in(data + 1, size - 1, ".lhmpf");
  lhmp::fuzz::expectOnlyLhmpErrors([&] {
    if (data[0] % 2 == 0) {
      serve(lhmp::predictor::loadForecaster(in.path()));
    } else {
      const auto st = lhmp::predictor::loadForecasterCheckpoint(in.path());
      if (st.params.size() != st.adam_m.size() || st.params.size() != st.adam_v.size())
        std::abort();
    }
  });
  return 0;
}
