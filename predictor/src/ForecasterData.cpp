// The learned forecaster's data: grid resampling, the peer window rule, inputs and training
// windows (Forecaster.hpp; docs/forecaster.md).

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "lhmp/mod/Angles.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/Validate.hpp"
#include "lhmp/predictor/Evaluation.hpp"
#include "lhmp/predictor/Forecaster.hpp"

namespace lhmp::predictor {

std::string toString(WindowRule r) { return r == WindowRule::kPeer ? "peer" : "product"; }

WindowRule parseWindowRule(const std::string& s) {
  if (s == "product") return WindowRule::kProduct;
  if (s == "peer") return WindowRule::kPeer;
  throw InvalidArgument("window_rule = '" + s + "'; must be one of: product, peer");
}

Trajectory resampleToGrid(const Trajectory& tr, double dt_s) {
  if (!(dt_s > 0.0)) throw InvalidArgument("resampleToGrid: dt_s must be > 0");
  Trajectory out;
  out.person_id = tr.person_id;
  out.source = tr.source;
  out.velocities_from_positions = true;
  if (tr.points.empty()) return out;
  const double t0 = tr.points.front().t_s, t1 = tr.points.back().t_s;
  std::size_t j = 0;  // points[j].t_s <= t < points[j + 1].t_s
  for (long k = 0;; ++k) {
    const double t = t0 + static_cast<double>(k) * dt_s;
    if (t > t1 + 1e-9) break;
    while (j + 1 < tr.points.size() && tr.points[j + 1].t_s <= t) ++j;
    TrajectoryPoint p;
    p.t_s = t;
    if (j + 1 >= tr.points.size()) {
      p.x_m = tr.points.back().x_m;
      p.y_m = tr.points.back().y_m;
    } else {
      const auto& a = tr.points[j];
      const auto& b = tr.points[j + 1];
      const double span = b.t_s - a.t_s;
      const double f = span > 0 ? (t - a.t_s) / span : 1.0;
      p.x_m = a.x_m + f * (b.x_m - a.x_m);
      p.y_m = a.y_m + f * (b.y_m - a.y_m);
    }
    out.points.push_back(p);
  }
  const std::size_t n = out.points.size();
  for (std::size_t i = 0; i < n && n > 1; ++i) {
    const std::size_t a = i == 0 ? 0 : i - 1, b = i + 1 < n ? i + 1 : n - 1;
    const double dx = out.points[b].x_m - out.points[a].x_m;
    const double dy = out.points[b].y_m - out.points[a].y_m;
    const double dt = out.points[b].t_s - out.points[a].t_s;
    out.points[i].speed_mps = std::hypot(dx, dy) / dt;
    out.points[i].heading_rad = wrapTo2Pi(std::atan2(dy, dx));
  }
  return out;
}

Bounds trajectoryExtent(const std::vector<Trajectory>& trajectories, const std::string& key,
                        const std::string& hint) {
  Bounds b{1e300, -1e300, 1e300, -1e300};
  for (const auto& t : trajectories)
    for (const auto& p : t.points) {
      b.x_min = std::min(b.x_min, p.x_m);
      b.x_max = std::max(b.x_max, p.x_m);
      b.y_min = std::min(b.y_min, p.y_m);
      b.y_max = std::max(b.y_max, p.y_m);
    }
  if (!(b.x_max > b.x_min) || !(b.y_max > b.y_min))
    throw InvalidArgument(key + ": the trajectories span no area; give " + hint);
  return b;
}

std::vector<double> defaultMapTimes(const ForecasterHeader& h) {
  const double H = h.dt_s * h.horizon_steps;
  return {0.0, H / 12, H / 6, H / 3, 2 * H / 3};
}

std::vector<Trajectory> peerWindows(const std::vector<Trajectory>& trajectories, double dt_s) {
  std::vector<Trajectory> out;
  out.reserve(trajectories.size());
  for (const auto& t : trajectories) out.push_back(resampleToGrid(t, dt_s));
  return out;
}

void checkForecasterFrame(const std::string& name, const std::string& key) {
  if (name != "world" && name != "heading")
    throw InvalidArgument(key + " = '" + name + "'; must be one of: world, heading");
}

void checkForecasterTarget(const std::string& name, const std::string& key) {
  if (name != "last" && name != "cv")
    throw InvalidArgument(key + " = '" + name + "'; must be one of: last, cv");
}

void checkForecasterPosition(const std::string& name, const std::string& key) {
  if (name != "absolute" && name != "none")
    throw InvalidArgument(key + " = '" + name + "'; must be one of: absolute, none");
}

Eigen::Vector2d forecasterCvStep(const ForecasterHeader& h, const TrajectoryPoint* obs) {
  if (!h.cv_target()) return Eigen::Vector2d::Zero();
  const TrajectoryPoint& a = obs[h.observe_points - 2];
  const TrajectoryPoint& b = obs[h.observe_points - 1];
  const double span = b.t_s - a.t_s;
  if (!(span > 0)) return Eigen::Vector2d::Zero();
  const double f = h.dt_s / span, dx = f * (b.x_m - a.x_m), dy = f * (b.y_m - a.y_m);
  const double phi = forecasterFrameAngle(h, obs);
  const double c = std::cos(phi), s = std::sin(phi);  // into the model's frame: R(−φ)
  return Eigen::Vector2d(c * dx + s * dy, -s * dx + c * dy);
}

double forecasterFrameAngle(const ForecasterHeader& h, const TrajectoryPoint* obs) {
  if (!h.heading_frame()) return 0.0;
  const int m = h.observe_points;
  const TrajectoryPoint& last = obs[m - 1];
  for (const TrajectoryPoint* from : {&obs[m - 2], &obs[0]}) {
    const double dx = last.x_m - from->x_m, dy = last.y_m - from->y_m;
    if (std::hypot(dx, dy) >= 1e-3) return std::atan2(dy, dx);
  }
  return 0.0;
}

void forecasterInput(const ForecasterHeader& h, const TrajectoryPoint* obs, float* out) {
  const int m = h.observe_points;
  const TrajectoryPoint& last = obs[m - 1];
  const double wx = h.bounds.x_max - h.bounds.x_min, wy = h.bounds.y_max - h.bounds.y_min;
  const bool pos = h.position_input();  // position none: the two inputs stay 0
  out[0] = pos ? static_cast<float>(2.0 * (last.x_m - h.bounds.x_min) / wx - 1.0) : 0.f;
  out[1] = pos ? static_cast<float>(2.0 * (last.y_m - h.bounds.y_min) / wy - 1.0) : 0.f;
  const double phi = forecasterFrameAngle(h, obs);
  const double c = std::cos(phi), s = std::sin(phi);  // R(−φ): (c x + s y, −s x + c y)
  for (int i = 1; i < m; ++i) {
    const double dx = obs[i].x_m - obs[i - 1].x_m, dy = obs[i].y_m - obs[i - 1].y_m;
    out[2 * i] = static_cast<float>(c * dx + s * dy);
    out[2 * i + 1] = static_cast<float>(-s * dx + c * dy);
  }
  const double day = std::fmod(last.t_s, 86400.0);
  const double a = 2.0 * 3.14159265358979323846 * (day < 0 ? day + 86400.0 : day) / 86400.0;
  out[2 * m] = static_cast<float>(std::sin(a));
  out[2 * m + 1] = static_cast<float>(std::cos(a));
}

int trainingEpochs(const ForecasterTraining& t, std::size_t windows) {
  if (t.min_steps <= 0 || windows == 0) return t.epochs;
  const std::size_t B = static_cast<std::size_t>(t.batch_size);
  const std::size_t batches = (windows + B - 1) / B;
  const std::size_t need = (static_cast<std::size_t>(t.min_steps) + batches - 1) / batches;
  return static_cast<int>(std::max<std::size_t>(static_cast<std::size_t>(t.epochs), need));
}

double learningRateAt(const ForecasterTraining& t, std::int64_t step, std::int64_t total) {
  if (t.lr_schedule != "cosine" || total <= 0) return t.learning_rate;
  const double u =
      static_cast<double>(std::max<std::int64_t>(0, step - 1)) / static_cast<double>(total);
  return t.learning_rate * 0.5 * (1.0 + std::cos(3.14159265358979323846 * std::min(1.0, u)));
}

void checkLrSchedule(const std::string& name, const std::string& what) {
  if (name != "constant" && name != "cosine")
    throw InvalidArgument(what + " = '" + name + "'; must be one of: constant, cosine");
}

void ForecasterTraining::validate() const {
  validate::check("forecaster.hidden_width", hidden_width, Rule::closed(1, 1 << 14));
  validate::check("forecaster.hidden_layers", hidden_layers, Rule::closed(0, 16));
  validate::check("forecaster.epochs", epochs, Rule::closed(1, 1 << 20));
  validate::check("forecaster.batch_size", batch_size, Rule::closed(1, 1 << 20));
  validate::check("forecaster.learning_rate", learning_rate, Rule::positive());
  validate::check("forecaster.beta1", beta1, Rule::closedOpen(0, 1));
  validate::check("forecaster.beta2", beta2, Rule::closedOpen(0, 1));
  validate::check("forecaster.epsilon", epsilon, Rule::positive());
  validate::check("forecaster.window_stride_steps", window_stride_steps, Rule::closed(1, 1 << 20));
  validate::check("forecaster.min_steps", min_steps, Rule::closed(0, 1 << 24));
  checkLrSchedule(lr_schedule, "forecaster.lr_schedule");
  validate::check("forecaster.weight_decay", weight_decay, Rule::closed(0, 1e3));
  validate::check("forecaster.point_head_weight", point_head_weight, Rule::closed(1e-6, 1e6));
  validate::check("forecaster.threads", threads, Rule::closed(0, 1024));
}

namespace {

// The number of points resampleToGrid gives a trajectory (the same loop, without building them).
std::size_t gridPoints(const Trajectory& tr, double dt_s) {
  if (tr.points.empty()) return 0;
  const double t0 = tr.points.front().t_s, t1 = tr.points.back().t_s;
  std::size_t k = 0;
  while (!(t0 + static_cast<double>(k) * dt_s > t1 + 1e-9)) ++k;
  return k;
}

}  // namespace

ForecasterWindows forecasterWindows(const ForecasterHeader& h,
                                    const std::vector<Trajectory>& trajectories, int stride,
                                    const ForecasterMaps* maps) {
  ForecasterWindows w;
  const int m = h.observe_points, H = h.horizon_steps;
  const std::size_t in = static_cast<std::size_t>(h.input_dim());
  const std::size_t tw = static_cast<std::size_t>(h.output_dim_targets());
  const int base = 2 + 2 * (m - 1) + 2;
  // First the count, so that the buffers are allocated once (no regrowth of tens of MB).
  std::size_t total = 0;
  for (const auto& tr : trajectories) {
    const long n = static_cast<long>(gridPoints(tr, h.dt_s));
    if (n > m) total += static_cast<std::size_t>((n - m - 1) / stride + 1);
  }
  w.inputs.assign(total * in, 0.f);
  w.targets.assign(total * tw, 0.f);
  w.mask.assign(total * tw, 0.f);
  w.person_ids.reserve(total);
  for (const auto& tr : trajectories) {
    const Trajectory g = resampleToGrid(tr, h.dt_s);
    const int n = static_cast<int>(g.points.size());
    // Cross-fitting: a window's map features come from the fold map that never saw its person.
    const MapOfDynamics* map = nullptr;
    if (maps && h.mixture() && !h.map_zero) {
      const int fold = static_cast<int>(((tr.person_id % 2) + 2) % 2);
      map = maps->fold[fold] ? maps->fold[fold].get() : maps->map.get();
    }
    for (int s = 0; s + m < n; s += stride) {  // m observed points and ≥ 1 future point
      if (w.n >= total) throw std::logic_error("forecasterWindows: window count mismatch");
      float* x = w.inputs.data() + w.n * in;
      forecasterInput(h, g.points.data() + s, x);
      if (h.mixture()) mapFeatures(h, map, g.points.data() + s, x + base);
      const TrajectoryPoint& last = g.points[s + m - 1];
      const double phi = forecasterFrameAngle(h, g.points.data() + s);
      const double c = std::cos(phi), sn = std::sin(phi);
      const Eigen::Vector2d cv = forecasterCvStep(h, g.points.data() + s);  // 0 unless target cv
      float* tg = w.targets.data() + w.n * tw;
      float* mk = w.mask.data() + w.n * tw;
      for (int i = 1; i <= H; ++i) {
        const int k = s + m - 1 + i;
        if (k >= n) break;  // unreached: target and mask stay 0
        const double dx = g.points[k].x_m - last.x_m, dy = g.points[k].y_m - last.y_m;
        tg[2 * i - 2] = static_cast<float>(c * dx + sn * dy - i * cv.x());
        tg[2 * i - 1] = static_cast<float>(-sn * dx + c * dy - i * cv.y());
        mk[2 * i - 2] = 1.f;
        mk[2 * i - 1] = 1.f;
      }
      w.person_ids.push_back(tr.person_id);
      ++w.n;
    }
  }
  if (w.n != total) throw std::logic_error("forecasterWindows: window count mismatch");
  return w;
}

}  // namespace lhmp::predictor
