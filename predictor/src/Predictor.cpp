#include "lhmp/predictor/Predictor.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <utility>

#include "lhmp/mod/Angles.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/Format.hpp"
#include "lhmp/mod/Validate.hpp"
#include "lhmp/predictor/OptionRules.hpp"

namespace lhmp::predictor {
namespace {

std::string num(double v) { return formatNumber(v); }

// θ_new: circular weighted mean of θ_s (weight λ) and θ_c (weight 1 − λ).
double blendHeading(double theta_s, double theta_c, double lambda) {
  const double s = lambda * std::sin(theta_s) + (1.0 - lambda) * std::sin(theta_c);
  const double c = lambda * std::cos(theta_s) + (1.0 - lambda) * std::cos(theta_c);
  // Exactly opposite headings with λ = ½ have no mean; keep the current heading then.
  if (s == 0.0 && c == 0.0) return theta_c;
  return wrapTo2Pi(std::atan2(s, c));
}

}  // namespace

// --- MoDPredictor
// ---------------------------------------------------------------------------------

namespace {
// k stratified uniforms on (0, 1): (π_i + u_i) / k with π a random permutation of 0..k−1
// (Fisher–Yates) and u_i uniform; a u of exactly 0 (probability 2^−53) is taken as ½ so that the
// quantile stays finite.
std::vector<double> stratifiedUniforms(int k, Rng& rng) {
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::vector<int> perm(k);
  for (int i = 0; i < k; ++i) perm[i] = i;
  for (int i = k - 1; i > 0; --i) {
    const int j = std::min(i, static_cast<int>(uni(rng) * (i + 1)));
    std::swap(perm[i], perm[j]);
  }
  std::vector<double> u(k);
  for (int i = 0; i < k; ++i) {
    double v = uni(rng);
    if (!(v > 0.0)) v = 0.5;
    u[i] = (perm[i] + v) / k;
  }
  return u;
}

// Location weights of location_choice = pooled: ∝ the motion ratio p, equal if no p is positive.
std::vector<double> poolWeights(const std::vector<CandidateLocation>& candidates) {
  std::vector<double> w(candidates.size());
  double total = 0.0;
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    const double p = candidates[i].motion_ratio;
    w[i] = std::isfinite(p) && p > 0.0 ? p : 0.0;
    total += w[i];
  }
  if (!(total > 0.0)) std::fill(w.begin(), w.end(), 1.0);
  return w;
}
}  // namespace

void checkMinCoverage(const MapOfDynamics& map, const PredictorOptions& options,
                      const std::string& map_name) {
  if (!(options.min_coverage > 0.0) || map.hasIntensity()) return;
  throw InvalidArgument(validate::message(
      "predictor.min_coverage", num(options.min_coverage),
      "needs a map with coverage (an intensity), and the map " + map_name + " (" + map.typeName() +
          ") has none (STeF, a NeMo model imported from torch or trained before coverage existed, "
          "a CLiFF-map without motion ratios): set it to 0, or use a NeMo model trained by this "
          "lhmp train or a CLiFF-map with p (docs/predictor.md, \"Coverage\")"));
}

MoDPredictor::MoDPredictor(std::shared_ptr<const MapOfDynamics> map, PredictorOptions options,
                           FreeSpaceFn is_free)
    : map_(std::move(map)), options_(options), is_free_(std::move(is_free)) {
  if (!map_) throw InvalidArgument("MoDPredictor: the map is null");
  options_.validate();
  checkMinCoverage(*map_, options_, "given");
  discrete_lookup_ =
      options_.location_choice == LocationChoice::kLargestMotionRatio || options_.sqrt_radius;
  // Pooling needs discrete locations; a continuous map (NeMo) answers at the point itself.
  if (options_.location_choice == LocationChoice::kPooled && map_->hasDiscreteLocations())
    discrete_lookup_ = true;
  if (discrete_lookup_ && !map_->hasDiscreteLocations())
    throw InvalidArgument(
        "predictor.location_choice = " + toString(options_.location_choice) +
        ", sqrt_radius = " + (options_.sqrt_radius ? "true" : "false") +
        "; a discrete lookup needs a discrete map (or a sequence of them), got '" +
        map_->typeName() + "'");
  mixtures_ = map_->hasMixtures();
  if (const int n = options_.mixtureCvmRollouts(); n > 0) {
    CvmOptions c;
    c.heading_sigma_rad = options_.mixture_heading_sigma_rad;
    c.speed_sigma_mps = options_.mixture_speed_sigma_mps;
    c.rollouts = n;
    PredictorOptions po = options_;
    po.mixture_cvm_share = 0.0;
    mixture_cvm_ = std::make_shared<ConstantVelocityPredictor>(po, is_free_, c);
  }
  if (options_.component_draw != ComponentDraw::kWeights && !mixtures_)
    throw InvalidArgument("predictor.component_draw = " + toString(options_.component_draw) +
                          " needs a map that answers with mixtures, got '" + map_->typeName() +
                          "'");
  if (options_.component_draw == ComponentDraw::kPersistent && map_->hasDiscreteLocations())
    throw InvalidArgument(
        "predictor.component_draw = persistent needs a continuous mixture map whose component j "
        "is one output of the model everywhere (NeMo); the map '" +
        map_->typeName() +
        "' numbers its components per location: use current_velocity (docs/predictor.md)");
}

Velocity MoDPredictor::drawFrom(const Mixture& m, const Velocity& current, int& mode,
                                Rng& rng) const {
  if (options_.component_draw == ComponentDraw::kWeights) return m.sample(rng);
  if (options_.component_draw == ComponentDraw::kCurrentVelocity)
    return m.sampleGiven(current.speed_mps, current.heading_rad, rng);
  // kPersistent: the first draw picks j from the posterior (one uniform, as sampleGiven), later
  // draws keep it.
  if (mode < 0 || static_cast<std::size_t>(mode) >= m.size()) {
    const std::vector<double> r = m.responsibilities(current.speed_mps, current.heading_rad);
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    const double u = uni(rng);
    std::size_t j = 0;
    for (double acc = r[0]; j + 1 < r.size() && !(u < acc); acc += r[++j]) {
    }
    mode = static_cast<int>(j);
  }
  return m.sampleFrom(static_cast<std::size_t>(mode), rng);
}

MoDPredictor::Draw MoDPredictor::drawDiscrete(const MapOfDynamics& map, double x_m, double y_m,
                                              double t_s, const Velocity& current, Rng& rng) const {
  auto candidates = map.candidateLocations(x_m, y_m, t_s, lookupRadius());
  Draw d;
  if (candidates.empty()) return d;
  if (options_.location_choice == LocationChoice::kPooled) {
    // With component_draw = current_velocity the location, like the component, is chosen by its
    // posterior given the current velocity.
    std::vector<double> w = poolWeights(candidates);
    const std::vector<double>* pick = &w;
    std::vector<double> posterior;
    if (options_.component_draw == ComponentDraw::kCurrentVelocity) {
      posterior.resize(candidates.size());
      double s = 0.0;
      for (std::size_t i = 0; i < candidates.size(); ++i) {
        posterior[i] = w[i] * candidates[i].mixture->pdf(current.speed_mps, current.heading_rad);
        s += posterior[i];
      }
      if (s > 0.0 && std::isfinite(s)) pick = &posterior;
    }
    const std::vector<double>& p = *pick;
    double sum = 0.0;
    for (double v : p) sum += v;
    std::uniform_real_distribution<double> uni(0.0, sum);
    const double u = uni(rng);
    std::size_t j = 0;
    for (double acc = p[0]; j + 1 < p.size() && acc <= u; acc += p[++j]) {
    }
    d.found = true;
    int no_mode = -1;  // persistent is refused on discrete maps
    d.v = drawFrom(*candidates[j].mixture, current, no_mode, rng);
    d.log_density = pooledLogDensity(candidates, w, d.v.speed_mps, d.v.heading_rad);
    // The executed velocity is scored at the same place and time: keep the pool for it.
    d.pool = std::move(candidates);
    d.pool_weights = std::move(w);
    return d;
  }
  const CandidateLocation* best = &candidates.front();
  if (options_.location_choice == LocationChoice::kLargestMotionRatio) {
    double best_p = -INFINITY;
    for (const auto& c : candidates) {
      if (std::isfinite(c.motion_ratio) && c.motion_ratio > best_p) {
        best_p = c.motion_ratio;
        best = &c;
      }
    }
  } else {
    double best_d2 = INFINITY;
    for (const auto& c : candidates) {
      const double dx = c.x_m - x_m, dy = c.y_m - y_m;
      const double d2 = dx * dx + dy * dy;
      if (d2 < best_d2) {
        best_d2 = d2;
        best = &c;
      }
    }
  }
  const Mixture& m = *best->mixture;
  d.found = true;
  int no_mode = -1;
  d.v = drawFrom(m, current, no_mode, rng);
  d.log_density = m.logPdfFloored(d.v.speed_mps, d.v.heading_rad);
  d.mixture = &m;
  return d;
}

double MoDPredictor::pooledLogDensity(const std::vector<CandidateLocation>& candidates,
                                      const std::vector<double>& weights, double speed_mps,
                                      double heading_rad) const {
  double num = 0.0, den = 0.0;
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    num += weights[i] * candidates[i].mixture->pdf(speed_mps, heading_rad);
    den += weights[i];
  }
  const double density = den > 0.0 ? num / den : 0.0;
  return std::log(std::max(density, DensityFloors::kMinDensity));
}

double MoDPredictor::executedLogDensity(const Draw& d, double x_m, double y_m, double t_s,
                                        double speed_mps, double heading_rad) const {
  if (d.mixture) return d.mixture->logPdfFloored(speed_mps, heading_rad);
  if (!d.pool.empty()) return pooledLogDensity(d.pool, d.pool_weights, speed_mps, heading_rad);
  const auto ll = map_->logLikelihood(x_m, y_m, t_s, Velocity{speed_mps, heading_rad});
  return ll ? *ll : -DensityFloors::kMaxNll;
}

bool MoDPredictor::lowCoverage(double x_m, double y_m, double t_s) const {
  const auto c = map_->intensity(x_m, y_m, t_s);
  return c && *c < options_.min_coverage;
}

MoDPredictor::Draw MoDPredictor::draw(double x_m, double y_m, double t_s, const Velocity& current,
                                      Rng& rng) const {
  if (discrete_lookup_) return drawDiscrete(*map_, x_m, y_m, t_s, current, rng);
  Draw d;
  const auto v = map_->sample(x_m, y_m, t_s, rng);
  if (!v) return d;
  d.found = true;
  d.v = *v;
  Velocity scored = *v;
  if (!std::isfinite(scored.speed_mps)) scored.speed_mps = current.speed_mps;
  const auto ll = map_->logLikelihood(x_m, y_m, t_s, scored);
  // A backend that samples but cannot score the same point breaks the interface; treat it as floor.
  d.log_density = ll ? *ll : -DensityFloors::kMaxNll;
  return d;
}

namespace {
// A start state a caller of the library filled by hand: NaN rolled out as NaN points (CVM) or
// was refused by the map's query naming the next step, not the start.
void requireFiniteStart(const StartState& s, const char* who) {
  if (!(std::isfinite(s.t_s) && std::isfinite(s.x_m) && std::isfinite(s.y_m) &&
        std::isfinite(s.speed_mps) && std::isfinite(s.heading_rad) && s.speed_mps >= 0.0))
    throw InvalidArgument(std::string(who) + ": start state (t " + std::to_string(s.t_s) + ", x " +
                          std::to_string(s.x_m) + ", y " + std::to_string(s.y_m) + ", speed " +
                          std::to_string(s.speed_mps) + ", heading " +
                          std::to_string(s.heading_rad) +
                          "); every value must be finite and the speed >= 0");
}
}  // namespace

Prediction MoDPredictor::predict(const StartState& start, Rng& rng) const {
  requireFiniteStart(start, "MoDPredictor::predict");
  const int k = options_.num_rollouts - options_.mixtureCvmRollouts();
  Prediction out;
  if (options_.resample_factor > 1) {
    // Importance resampling: k of factor · k candidates, without replacement, with probability
    // ∝ exp(τ ℓ̄) (Gumbel top-k: the k largest τ ℓ̄_r + G_r, G_r standard Gumbel).
    Prediction cand = rollOut(start, options_.resample_factor * k, rng);
    const std::size_t n = cand.rollouts.size();
    std::vector<double> ell(n, NAN);
    double sum = 0.0;
    int counted = 0;
    for (std::size_t r = 0; r < n; ++r) {
      double s = 0.0;
      int m = 0;
      for (const auto& p : cand.rollouts[r].points)
        if (std::isfinite(p.executed_log_density)) {
          s += p.executed_log_density;
          ++m;
        }
      if (m > 0) {
        ell[r] = s / m;
        sum += ell[r];
        ++counted;
      }
    }
    const double fill = counted > 0 ? sum / counted : 0.0;
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    std::vector<std::pair<double, std::size_t>> keys(n);
    for (std::size_t r = 0; r < n; ++r) {
      double u = uni(rng);
      if (!(u > 0.0)) u = 0.5;
      const double l = std::isfinite(ell[r]) ? ell[r] : fill;
      keys[r] = {options_.resample_temperature * l - std::log(-std::log(u)), r};
    }
    std::partial_sort(keys.begin(), keys.begin() + k, keys.end(),
                      [](const auto& a, const auto& b) { return a.first > b.first; });
    std::vector<std::size_t> keep(k);
    for (int i = 0; i < k; ++i) keep[i] = keys[i].second;
    std::sort(keep.begin(), keep.end());
    out.start = cand.start;
    out.rollouts.reserve(k);
    for (const std::size_t r : keep) out.rollouts.push_back(std::move(cand.rollouts[r]));
  } else {
    out = rollOut(start, k, rng);
  }
  if (mixture_cvm_) {
    Prediction c = mixture_cvm_->predict(start, rng);
    for (auto& r : c.rollouts) out.rollouts.push_back(std::move(r));
  }
  return out;
}

Prediction MoDPredictor::rollOut(const StartState& start, int k, Rng& rng) const {
  const int steps = options_.numSteps();
  const double dt = options_.dt_s;
  struct State {
    double x, y, speed, heading;
    bool active = true;
  };
  Prediction out;
  out.start = start;
  out.rollouts.resize(k);
  std::vector<State> st(k, State{start.x_m, start.y_m, start.speed_mps, start.heading_rad});
  for (auto& r : out.rollouts) r.points.reserve(steps);
  // Per-rollout start noise; nothing is drawn when it is off (the random stream stays the same).
  const bool stratified = options_.start_noise_sampling == NoiseSampling::kStratified;
  const double sh = options_.start_heading_sigma_rad, ss = options_.start_speed_sigma_mps;
  if (!stratified && (sh > 0.0 || ss > 0.0)) {
    std::normal_distribution<double> normal(0.0, 1.0);
    for (auto& s : st) {
      if (sh > 0.0) s.heading = wrapTo2Pi(s.heading + sh * normal(rng));
      if (ss > 0.0) s.speed = std::max(0.0, s.speed + ss * normal(rng));
    }
  } else if (stratified) {
    if (sh > 0.0) {
      const auto u = stratifiedUniforms(k, rng);
      for (int r = 0; r < k; ++r)
        st[r].heading = wrapTo2Pi(st[r].heading + sh * normalQuantile(u[r]));
    }
    if (ss > 0.0) {
      const auto u = stratifiedUniforms(k, rng);
      for (int r = 0; r < k; ++r)
        st[r].speed = std::max(0.0, st[r].speed + ss * normalQuantile(u[r]));
    }
  }
  // Per-rollout stop times, T ~ Exp(rate) from the start (none drawn when off).
  std::vector<double> stop_at(k, INFINITY);
  if (options_.stop_rate_per_s > 0.0) {
    const double rate = options_.stop_rate_per_s;
    if (stratified) {
      const auto u = stratifiedUniforms(k, rng);
      for (int r = 0; r < k; ++r) stop_at[r] = -std::log1p(-u[r]) / rate;
    } else {
      std::exponential_distribution<double> exponential(rate);
      for (int r = 0; r < k; ++r) stop_at[r] = exponential(rng);
    }
  }
  const double heading_noise = options_.heading_noise_rad_per_sqrt_s * std::sqrt(dt);
  const double speed_noise = options_.speed_noise_mps_per_sqrt_s * std::sqrt(dt);
  std::vector<int> mode(k, -1);  // component_draw = persistent: each rollout's component
  std::normal_distribution<double> step_normal(0.0, 1.0);
  // Position noise of a step (none drawn when off); a displacement into an obstacle is not taken.
  const double position_noise = options_.position_noise_m_per_sqrt_s * std::sqrt(dt);
  auto blockedAt = [&](double x, double y, double nx, double ny) {
    return is_free_ && is_free_(x, y) && !is_free_(nx, ny);
  };
  auto jitter = [&](State& s) {
    if (!(position_noise > 0.0)) return;
    const double nx = s.x + position_noise * step_normal(rng);
    const double ny = s.y + position_noise * step_normal(rng);
    if (!blockedAt(s.x, s.y, nx, ny)) {
      s.x = nx;
      s.y = ny;
    }
  };
  const double relax = options_.speed_relaxation_time_s > 0.0
                           ? 1.0 - std::exp(-dt / options_.speed_relaxation_time_s)
                           : 0.0;
  // Per-rollout speed decay factor, from the rollout's start speed (after the start noise).
  std::vector<double> decay(k, 1.0);
  if (options_.speed_decay_time_s > 0.0)
    for (int r = 0; r < k; ++r) {
      const double T =
          options_.speed_decay_time_s * std::pow(st[r].speed / 1.0, options_.speed_decay_exponent);
      decay[r] = T > 0.0 ? std::exp(-dt / T) : 0.0;
    }

  // Mixture backends with the map's own lookup: one batched query per step for all rollouts, then
  // sample and score from the same mixture (what sample()/logLikelihood() do by default).
  const bool batched = mixtures_ && !discrete_lookup_;
  std::vector<QueryPoint> batch;
  std::vector<int> who;
  std::vector<std::optional<Mixture>> answers;

  auto blocked = [&](const State& s, double nx, double ny) {
    return is_free_ && is_free_(s.x, s.y) && !is_free_(nx, ny);
  };

  for (int step = 0; step < steps; ++step) {
    const double t_now = start.t_s + step * dt;
    const double t_next = start.t_s + (step + 1) * dt;
    const double beta = options_.beta_ramp_s > 0.0
                            ? options_.beta * std::min(1.0, (step + 1) * dt / options_.beta_ramp_s)
                            : options_.beta;
    if (batched) {
      batch.clear();
      who.clear();
      for (int r = 0; r < k; ++r)
        if (st[r].active && !(step * dt >= stop_at[r])) {
          batch.push_back({st[r].x, st[r].y, t_now});
          who.push_back(r);
        }
      answers.clear();  // every rollout may be standing (stop_rate_per_s)
      if (!batch.empty()) answers = map_->queryBatch(batch);
    }
    std::size_t bi = 0;
    bool any = false;
    for (int r = 0; r < k; ++r) {
      State& s = st[r];
      if (!s.active) continue;
      any = true;
      if (step * dt >= stop_at[r]) {
        // Stopped: it stands where it is for this step and every later one.
        s.speed = 0.0;
        jitter(s);
        Rollout::Point p;
        p.t_s = t_next;
        p.x_m = s.x;
        p.y_m = s.y;
        out.rollouts[r].points.push_back(p);
        continue;
      }
      s.speed *= decay[r];
      const std::optional<Mixture>* mix = batched ? &answers[bi++] : nullptr;
      auto drawOnce = [&]() -> Draw {
        const Velocity current{s.speed, s.heading};
        if (!batched) return draw(s.x, s.y, t_now, current, rng);
        Draw d;
        if (!*mix) return d;
        d.found = true;
        d.v = drawFrom(**mix, current, mode[r], rng);
        d.log_density = (*mix)->logPdfFloored(d.v.speed_mps, d.v.heading_rad);
        d.mixture = &**mix;
        return d;
      };
      Rollout::Point p;
      p.t_s = t_next;
      // Too little observed motion here: no information (checked before drawing, so that with
      // min_coverage 0 the random stream is the one without the option).
      const bool uncovered = options_.min_coverage > 0.0 && lowCoverage(s.x, s.y, t_now);
      Draw d = uncovered ? Draw{} : drawOnce();
      if (!d.found) {
        if (options_.no_information == NoInformation::kStop) {
          s.active = false;
          out.rollouts[r].stopped = true;
          // The step that led here landed where the map has no information: drop it, so the
          // rollout ends at its last position with information (the CLiFF-LHMP code's rule).
          if (options_.stop_at_last_informed && !out.rollouts[r].points.empty())
            out.rollouts[r].points.pop_back();
          continue;
        }
        const double heading = heading_noise > 0.0
                                   ? wrapTo2Pi(s.heading + heading_noise * step_normal(rng))
                                   : s.heading;
        const double speed =
            speed_noise > 0.0 ? std::max(0.0, s.speed + speed_noise * step_normal(rng)) : s.speed;
        const double nx = s.x + speed * std::cos(heading) * dt;
        const double ny = s.y + speed * std::sin(heading) * dt;
        if (!blocked(s, nx, ny)) {
          s.x = nx;
          s.y = ny;
          s.heading = heading;
          s.speed = speed;
        }
      } else {
        bool moved = false;
        // One heading perturbation per step, kept through the occupancy redraws.
        const double perturb = heading_noise > 0.0 ? heading_noise * step_normal(rng) : 0.0;
        // One speed perturbation per step, likewise (after the decay and the relaxation).
        const double dspeed = speed_noise > 0.0 ? speed_noise * step_normal(rng) : 0.0;
        for (int attempt = 0;; ++attempt) {
          const double dtheta = std::abs(wrapToPi(d.v.heading_rad - s.heading));
          const double lambda = std::exp(-beta * dtheta * dtheta);
          const double blended = blendHeading(d.v.heading_rad, s.heading, lambda);
          const double heading = perturb != 0.0 ? wrapTo2Pi(blended + perturb) : blended;
          double speed = s.speed;
          // A normal speed component can draw a negative speed; a speed is never below 0.
          if (options_.speed_blending && std::isfinite(d.v.speed_mps))
            speed = std::max(0.0, lambda * d.v.speed_mps + (1.0 - lambda) * s.speed);
          else if (relax > 0.0 && std::isfinite(d.v.speed_mps))
            speed = std::max(0.0, s.speed + relax * (d.v.speed_mps - s.speed));
          if (dspeed != 0.0) speed = std::max(0.0, speed + dspeed);
          const double nx = s.x + speed * std::cos(heading) * dt;
          const double ny = s.y + speed * std::sin(heading) * dt;
          if (!blocked(s, nx, ny)) {
            p.log_density = d.log_density;
            p.executed_log_density = executedLogDensity(d, s.x, s.y, t_now, speed, heading);
            s.x = nx;
            s.y = ny;
            s.heading = heading;
            s.speed = speed;
            moved = true;
            break;
          }
          if (attempt >= options_.max_occupancy_redraws) break;
          d = drawOnce();
          if (!d.found) break;  // cannot happen for a fixed query point; be safe
        }
        (void)moved;  // a blocked step keeps heading and position and records no density
      }
      jitter(s);
      p.x_m = s.x;
      p.y_m = s.y;
      out.rollouts[r].points.push_back(p);
    }
    if (!any) break;
  }
  return out;
}

// --- ConstantVelocityPredictor
// --------------------------------------------------------------------

void CvmOptions::validate() const {
  validate::check("cvm.heading_sigma_rad", heading_sigma_rad, rules::headingSigmaRad());
  validate::check("cvm.speed_sigma_mps", speed_sigma_mps, rules::speedSigmaMps());
  validate::check("cvm.rollouts", rollouts, rules::cvmRollouts());
  validate::check("cvm.velocity_sigma_steps", velocity_sigma_steps, rules::cvmVelocitySigmaSteps());
  validate::check("cvm.speed_decay_time_s", speed_decay_time_s, rules::speedDecayTimeS());
  validate::check("cvm.speed_decay_exponent", speed_decay_exponent, rules::speedDecayExponent());
}

PredictorOptions CvmOptions::apply(PredictorOptions predictor) const {
  if (velocity_sigma_steps > 0.0) predictor.velocity_sigma_steps = velocity_sigma_steps;
  if (start_velocity == CvmStartVelocity::kColumns)
    predictor.start_velocity = StartVelocity::kColumns;
  else if (start_velocity == CvmStartVelocity::kDisplacements)
    predictor.start_velocity = StartVelocity::kDisplacements;
  predictor.group_radius_m = 0.0;  // the baseline walks on from its own velocity
  return predictor;
}

ConstantVelocityPredictor::ConstantVelocityPredictor(PredictorOptions options, FreeSpaceFn is_free,
                                                     CvmOptions cvm)
    : options_(options), is_free_(std::move(is_free)), cvm_(cvm) {
  options_.validate();
  cvm_.validate();
}

Prediction ConstantVelocityPredictor::predict(const StartState& start, Rng& rng) const {
  requireFiniteStart(start, "ConstantVelocityPredictor::predict");
  const int steps = options_.numSteps();
  Prediction out;
  out.start = start;
  out.rollouts.resize(cvm_.rollouts);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (auto& rollout : out.rollouts) {
    auto& pts = rollout.points;
    pts.reserve(steps);
    double heading = start.heading_rad, speed = start.speed_mps;
    // No draw without noise: the deterministic floor uses no random numbers.
    if (cvm_.heading_sigma_rad > 0.0) heading += cvm_.heading_sigma_rad * normal(rng);
    if (cvm_.speed_sigma_mps > 0.0)
      speed = std::max(0.0, speed + cvm_.speed_sigma_mps * normal(rng));
    const double vx = speed * std::cos(heading);
    const double vy = speed * std::sin(heading);
    // Speed decay as the MoD predictor's: the step ending at i Δt moves at exp(−i Δt / T) of the
    // start speed; the distance factor Σ_j e^(−j Δt / T) Δt replaces τ.
    double decay = 1.0;
    if (cvm_.speed_decay_time_s > 0.0) {
      const double T = cvm_.speed_decay_time_s * std::pow(speed, cvm_.speed_decay_exponent);
      decay = T > 0.0 ? std::exp(-options_.dt_s / T) : 0.0;
    }
    // Without walls the position is computed from the start (exact); with walls it is integrated so
    // that a blocked step can hold the position.
    double x = start.x_m, y = start.y_m, factor = 1.0, travelled = 0.0;
    for (int i = 1; i <= steps; ++i) {
      const double tau = i * options_.dt_s;
      factor *= decay;
      travelled += factor * options_.dt_s;
      const double along = cvm_.speed_decay_time_s > 0.0 ? travelled : tau;
      Rollout::Point p;
      p.t_s = start.t_s + tau;
      if (!is_free_) {
        p.x_m = start.x_m + vx * along;
        p.y_m = start.y_m + vy * along;
      } else {
        const double step = cvm_.speed_decay_time_s > 0.0 ? factor * options_.dt_s : options_.dt_s;
        const double nx = x + vx * step, ny = y + vy * step;
        if (!(is_free_(x, y) && !is_free_(nx, ny))) {
          x = nx;
          y = ny;
        }
        p.x_m = x;
        p.y_m = y;
      }
      pts.push_back(p);
    }
  }
  return out;
}

}  // namespace lhmp::predictor
