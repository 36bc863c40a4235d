#include "lhmp/predictor/Evaluation.hpp"

// The constant-velocity noise estimate (Evaluation.hpp): how far the start state's heading and
// speed are from the ones that end at the true position.

#include <cmath>
#include <vector>

#include "EvaluationDetail.hpp"
#include "lhmp/mod/Angles.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/Format.hpp"

namespace lhmp::predictor {

using detail::medianOf;

namespace {

CvmNoiseHorizon noiseStats(double horizon_s, const std::vector<double>& dtheta,
                           const std::vector<double>& dspeed) {
  CvmNoiseHorizon h;
  h.horizon_s = horizon_s;
  h.n = dspeed.size();
  h.n_heading = dtheta.size();
  double s2 = 0.0;
  std::vector<double> abs_theta;
  for (const double d : dtheta) {
    s2 += d * d;
    abs_theta.push_back(std::abs(d));
  }
  if (!dtheta.empty()) {
    h.heading_rms_rad = std::sqrt(s2 / dtheta.size());
    h.heading_mad_sigma_rad = 1.4826 * medianOf(abs_theta);
  }
  if (!dspeed.empty()) {
    double sum = 0.0, sq = 0.0;
    for (const double d : dspeed) {
      sum += d;
      sq += d * d;
    }
    h.speed_bias_mps = sum / dspeed.size();
    h.speed_rms_mps = std::sqrt(sq / dspeed.size());
    const double med = medianOf(dspeed);
    std::vector<double> dev;
    for (const double d : dspeed) dev.push_back(std::abs(d - med));
    h.speed_mad_sigma_mps = 1.4826 * medianOf(dev);
  }
  return h;
}

}  // namespace

CvmNoiseEstimate estimateCvmNoise(const std::vector<Trajectory>& trajectories,
                                  const EvaluationOptions& options,
                                  const PredictorOptions& predictor, double min_displacement_m) {
  options.validate(predictor);
  CvmNoiseEstimate out;
  const std::size_t obs = static_cast<std::size_t>(options.observe_points);
  const std::size_t nh = options.horizons_s.size();
  std::vector<std::vector<double>> dth(nh), dsp(nh);
  std::vector<double> all_th, all_sp;
  for (const auto& tr : predictionStarts(trajectories, options)) {
    if (tr.points.size() < obs + 1 || isIdle(tr, options)) continue;
    ++out.trajectories;
    const std::vector<TrajectoryPoint> observed = observedWindow(tr, obs);
    const StartState st = estimateStartState(observed, predictor);
    const std::vector<TrajectoryPoint> future(tr.points.begin() + (obs - 1), tr.points.end());
    for (std::size_t h = 0; h < nh; ++h) {
      const double H = options.horizons_s[h];
      if (future.back().t_s < st.t_s + H - options.horizon_tolerance_s) continue;
      const auto g = interpolatePosition(future, st.t_s + H, options.horizon_tolerance_s);
      if (!g) continue;
      const Eigen::Vector2d d = *g - Eigen::Vector2d(st.x_m, st.y_m);
      const double ds = d.norm() / H - st.speed_mps;
      dsp[h].push_back(ds);
      all_sp.push_back(ds);
      if (d.norm() >= min_displacement_m) {
        const double dt = wrapToPi(std::atan2(d.y(), d.x()) - st.heading_rad);
        dth[h].push_back(dt);
        all_th.push_back(dt);
      }
    }
  }
  // A σ of 0 from no sample would be a ready-to-use, wrong noise config.
  if (all_sp.empty())
    throw InvalidArgument(
        "cvm-noise: no window's truth reaches a horizon (" + std::to_string(trajectories.size()) +
        " trajectories, " + std::to_string(out.trajectories) +
        " long enough and not idle, evaluation.horizons_s from " +
        formatNumber(options.horizons_s.front()) + " s): no sample to estimate the noise from");
  if (all_th.empty())
    throw InvalidArgument("cvm-noise: no displacement reaches the minimum displacement " +
                          formatNumber(min_displacement_m) +
                          " m (--min-displacement): no sample to estimate the heading noise from");
  for (std::size_t h = 0; h < nh; ++h)
    out.horizons.push_back(noiseStats(options.horizons_s[h], dth[h], dsp[h]));
  out.pooled = noiseStats(0.0, all_th, all_sp);
  return out;
}

}  // namespace lhmp::predictor
