// lhmp calibrate: the product's own procedure to set up the predictor for a new recording (issue
// #35, docs/predictor.md "Calibration"). From training recordings only: carve validation persons
// out of the given persons, train the map on the rest by `lhmp train`'s no-config rule (or build a
// CLiFF-map by `lhmp build`'s defaults), then choose on the validation windows, in this order:
//   1. the constant-velocity baseline's start velocity (columns or displacements) and window, by
//      its own point ADE;
//   2. its noise: σ from `lhmp cvm-noise` on the map-training persons, scaled by 0.5, 0.75, 1 or
//      1.5, by its own KDE-NLL;
//   3. the sampler's start velocity and window, by its point ADE;
//   4. the sampler's spread, by an objective with KDE-NLL, minADE and point ADE all in it (J
//      below): β with the start noise (stratified over the k rollouts), then the component
//      draw, the speed relaxation, stops, heading and position noise, the mixture with the noisy
//      constant velocity, the sampling rule, importance resampling of 2k candidates by their
//      path likelihood and the point prediction's weight temperature, each tried against the
//      best so far;
//   7. (unless --no-forecaster) the map-conditioned mixture forecaster, trained on the
//      map-training persons with the same map as lhmp train-forecaster trains it by default (the
//      L1 point head on; alone it is scored and served with its own point forecast,
//      evaluation.point_prediction model), and pools of its rollouts with the sampler's
//      (forecaster.pool_share 0.5, 0.25, 0.75), scored by the same J: the lowest J of the sampler
//      of steps 1-6, the forecaster and the pools is the config's predictor.type; then the
//      chosen forecaster's or pool's forecaster.spread_scale (0.85, 0.7, 0.55, each against the
//      best so far).
// Writes the config (predictor, evaluation, cvm with rollouts = predictor.num_rollouts; with the
// forecaster or a pool chosen also predictor.type and the forecaster section, the model refitted
// on every given person with their no-config map, written next to it as OUT.forecaster.lhmpf and
// OUT.map.nemo / OUT.map.lhmp) and prints every choice.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "Commands.hpp"
#include "CommonOptions.hpp"
#include "ForecasterCommand.hpp"
#include "Progress.hpp"
#include "lhmp/cliff/CliffConfig.hpp"
#include "lhmp/cliff/CliffMap.hpp"
#include "lhmp/io/MapIO.hpp"
#include "lhmp/io/TextFile.hpp"
#include "lhmp/mod/AtomicFile.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/Format.hpp"
#include "lhmp/mod/Parallel.hpp"
#include "lhmp/nemo/AutoConfig.hpp"
#include "lhmp/nemo/Coverage.hpp"
#include "lhmp/nemo/ModelFile.hpp"
#include "lhmp/nemo/Trainer.hpp"
#include "lhmp/predictor/Evaluation.hpp"
#include "lhmp/predictor/Forecaster.hpp"
#include "lhmp/predictor/PoolPredictor.hpp"
#include "lhmp/predictor/Predictor.hpp"
#include "lhmp/predictor/PredictorConfig.hpp"
#include "lhmp/predictor/Report.hpp"

namespace lhmp::app {
namespace {

using Clock = std::chrono::steady_clock;

struct CalibrateArgs {
  DataArgs data;
  RunArgs run;
  std::string map_type = "nemo";
  std::string out;
  std::string json_path;
  int validation_modulus = 7;
  int min_trajectories_once = 300;
  bool no_forecaster = false;
};

std::string clockText(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  const long t = std::lround(s);
  std::ostringstream o;
  o << t / 60 << ":" << std::setw(2) << std::setfill('0') << t % 60;
  return o.str();
}

std::string num(double v) { return formatNumber(v); }

// Means over the horizons of one run's scores.
struct Scores {
  double ade = 0.0, min_ade = 0.0, nll = 0.0, cov50 = 0.0, cov90 = 0.0;
  std::size_t n = 0;  // windows at the first horizon
  std::vector<double> ade_h, min_ade_h, nll_h;
};

Scores scoresOf(const predictor::EvaluationRun& run) {
  Scores s;
  std::size_t used = 0;
  for (const auto& h : run.horizons) {
    s.ade_h.push_back(h.ade_mean);
    s.min_ade_h.push_back(h.ade_min_k);
    s.nll_h.push_back(h.kde_nll_mean);
    if (h.n == 0) continue;
    s.ade += h.ade_mean;
    s.min_ade += h.ade_min_k;
    s.nll += h.kde_nll_mean;
    s.cov50 += h.kde_coverage_50;
    s.cov90 += h.kde_coverage_90;
    ++used;
  }
  if (used > 0) {
    s.ade /= used;
    s.min_ade /= used;
    s.nll /= used;
    s.cov50 /= used;
    s.cov90 /= used;
  }
  s.n = run.horizons.empty() ? 0 : run.horizons.front().n;
  return s;
}

// J = mean_h ADE / ADE_cvm + mean_h minADE / minADE_noisy + 0.1 · mean_h (NLL − NLL_noisy): a
// point ADE 10 % below the deterministic constant velocity's, a minADE 10 % below the noisy one's
// and 1 nat of KDE-NLL below the noisy one's weigh the same.
double objective(const Scores& s, const Scores& cvm, const Scores& noisy) {
  double j = 0.0;
  std::size_t n = 0;
  for (std::size_t h = 0; h < s.ade_h.size(); ++h) {
    if (!(cvm.ade_h[h] > 0.0) || !(noisy.min_ade_h[h] > 0.0)) continue;
    j += s.ade_h[h] / cvm.ade_h[h] + s.min_ade_h[h] / noisy.min_ade_h[h] +
         0.1 * (s.nll_h[h] - noisy.nll_h[h]);
    ++n;
  }
  return n ? j / n : INFINITY;
}

std::string scoreLine(const Scores& s) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(3) << "ADE " << s.ade << " m, minADE " << s.min_ade
    << " m, KDE-NLL " << s.nll << ", in 50/90 % " << s.cov50 << " / " << s.cov90;
  return o.str();
}

void run(const CalibrateArgs& a) {
  const auto t_start = Clock::now();
  if (a.map_type != "nemo" && a.map_type != "cliff")
    throw InvalidArgument("--map-type = '" + a.map_type + "'; known: nemo, cliff");
  createOutputFolder("--out", a.out);
  Dataset data = a.data.load();
  if (data.trajectories.empty()) throw InvalidArgument("calibrate: the data hold no trajectory");
  std::vector<std::string> log;  // every choice, printed as it is made and written to the YAML
  const auto say = [&log](const std::string& line) {
    std::cout << "calibrate: " << line << "\n" << std::flush;
    log.push_back(line);
  };

  // The protocol from the recording's rate.
  predictor::DerivedProtocol proto = predictor::deriveProtocol(data.trajectories);
  for (const auto& c : proto.choices) say(c);
  std::vector<Trajectory> trajectories =
      proto.resample_step_s > 0.0
          ? predictor::resampleTrajectories(data.trajectories, proto.resample_step_s)
          : data.trajectories;
  predictor::PredictConfig cfg = proto.config;

  // Validation persons out of the given (training) persons only.
  const int vm = a.validation_modulus;
  const auto validates = [vm](std::int64_t id) { return id % vm == 0; };
  std::vector<Trajectory> val, rest;
  for (const auto& t : trajectories) (validates(t.person_id) ? val : rest).push_back(t);
  std::vector<VelocitySample> rest_samples;
  for (const auto& s : data.samples)
    if (!validates(s.person_id)) rest_samples.push_back(s);
  if (val.empty() || rest.empty() || rest_samples.empty())
    throw InvalidArgument("--validation-modulus = " + std::to_string(vm) + "; leaves " +
                          std::to_string(val.size()) + " validation and " +
                          std::to_string(rest.size()) +
                          " map-training trajectories; both need at least one");
  say("validation persons: id % " + std::to_string(vm) + " == 0 of the given persons (" +
      std::to_string(val.size()) + " trajectories); the map and the noise estimate use the other " +
      std::to_string(rest.size()) + " (" + std::to_string(rest_samples.size()) + " samples)");

  // Validation windows: one per trajectory where there are enough, else one every 4 s.
  predictor::EvaluationOptions eval = cfg.evaluation;
  const bool once = static_cast<int>(val.size()) >= a.min_trajectories_once;
  eval.start_stride_s = once ? 0.0 : 4.0;
  say(once ? "validation windows: one per trajectory (at least " +
                 std::to_string(a.min_trajectories_once) + " trajectories)"
           : "validation windows: one every 4 s along each trajectory (fewer than " +
                 std::to_string(a.min_trajectories_once) + " trajectories)");

  // The map on the rest (and, after step 7 chose the forecaster or a pool, on every given
  // person: the map lhmp train or lhmp build would build from them without a config).
  const auto buildMap = [&](const std::vector<VelocitySample>& samples, const std::string& path,
                            const std::string& what) {
    if (a.map_type == "nemo") {
      const nemo::AutoConfig ac = nemo::autoConfig(samples);
      nemo::NemoConfig nc = ac.config;
      for (const auto& line : ac.choices) say(what + " (lhmp train, no config): " + line);
      nc.training.threads = a.run.threads;
      nc.training.seed = a.run.seed;
      nc.validate();
      nemo::TrainRunOptions ro;
      ro.checkpoint_path = path + ".ckpt";
      ProgressReporter epochs("calibrate: " + what + " epochs", "epochs");
      ro.on_epoch = [&](const nemo::EpochRecord& e, double) {
        epochs(static_cast<std::size_t>(e.epoch),
               static_cast<std::size_t>(std::max(nc.training.epochs, e.epoch)));
      };
      const nemo::SampleSource source = [&](const io::SampleChunkFn& fn) {
        fn(samples.data(), samples.size());
      };
      nemo::TrainResult r = nemo::trainStreaming(nc, source, ro);
      epochs.finish();
      r.model.coverage = nemo::countCoverage(r.model.network, r.model.normalization, samples);
      nemo::saveModel(path, r.model);
      std::error_code ec;  // the checkpoints of training (one per ensemble member) are not kept
      std::filesystem::remove(ro.checkpoint_path, ec);
      for (int m = 1; m <= nc.training.ensemble_members; ++m)
        std::filesystem::remove(ro.checkpoint_path + ".member" + std::to_string(m), ec);
    } else {
      cliff::CliffBuildConfig cc;
      cc.validate();
      say(what + " (lhmp build --type cliff, no config): one static CLiFF-map, grid " +
          num(cc.cliff.grid_step_m) + " m, radius " + num(cc.cliff.radius_m) + " m");
      ProgressReporter p("calibrate: CLiFF locations", "locations");
      const auto locs =
          cliff::buildCliffMap(samples, cc.cliff, a.run.threads, nullptr, std::ref(p));
      io::writeLhmpDiscrete(path, locs);
    }
  };
  const std::string map_path =
      a.out + (a.map_type == "nemo" ? ".validation.nemo" : ".validation.lhmp");
  buildMap(rest_samples, map_path, "map");
  say("validation map written to " + map_path);
  const auto map = io::loadMap(map_path, "", io::MapLoadOptions{});

  const auto evaluate = [&](const predictor::Predictor& p) {
    return scoresOf(predictor::evaluatePredictor(p, val, eval, a.run.seed, a.run.threads));
  };
  const auto cvmRun = [&](const predictor::CvmOptions& c) {
    const predictor::ConstantVelocityPredictor p(c.apply(cfg.predictor), {}, c);
    return evaluate(p);
  };

  // 1. The baseline's start velocity, by its own point ADE.
  const std::vector<double> windows = {0.3, 0.75, 1.5, 3.0};
  const std::vector<predictor::StartVelocity> sources = {predictor::StartVelocity::kColumns,
                                                         predictor::StartVelocity::kDisplacements};
  predictor::CvmOptions cvm;
  double best = INFINITY;
  Scores cvm_scores;
  for (const auto sv : sources)
    for (const double w : windows) {
      predictor::CvmOptions c;
      c.velocity_sigma_steps = w;
      c.start_velocity = sv == predictor::StartVelocity::kColumns
                             ? predictor::CvmStartVelocity::kColumns
                             : predictor::CvmStartVelocity::kDisplacements;
      const Scores s = cvmRun(c);
      say("  cvm start velocity " + predictor::toString(sv) + ", window " + num(w) +
          " steps: " + scoreLine(s));
      if (s.ade < best) {
        best = s.ade;
        cvm = c;
        cvm_scores = s;
      }
    }
  say("cvm.start_velocity = " + predictor::toString(cvm.start_velocity) +
      ", cvm.velocity_sigma_steps = " + num(cvm.velocity_sigma_steps) +
      ": the lowest validation point ADE of the deterministic constant velocity (" +
      num(std::round(best * 1000) / 1000) + " m, mean over the horizons)");

  // 2. Its noise: σ from the map-training persons, the scale by its own KDE-NLL.
  const auto est = predictor::estimateCvmNoise(rest, eval, cvm.apply(cfg.predictor));
  say("cvm-noise on the map-training persons: heading RMS " + num(est.pooled.heading_rms_rad) +
      " rad, speed RMS " + num(est.pooled.speed_rms_mps) + " m/s (pooled over " +
      std::to_string(est.trajectories) + " windows and the horizons)");
  const int k = cfg.predictor.num_rollouts;
  predictor::CvmOptions noisy = cvm;
  noisy.rollouts = k;
  best = INFINITY;
  double best_scale = 1.0;
  Scores noisy_scores;
  for (const double scale : {0.5, 0.75, 1.0, 1.5}) {
    predictor::CvmOptions c = cvm;
    c.rollouts = k;
    c.heading_sigma_rad = scale * est.pooled.heading_rms_rad;
    c.speed_sigma_mps = scale * est.pooled.speed_rms_mps;
    const Scores s = cvmRun(c);
    say("  cvm noise scale " + num(scale) + ": " + scoreLine(s));
    if (s.nll < best) {
      best = s.nll;
      best_scale = scale;
      noisy = c;
      noisy_scores = s;
    }
  }
  say("cvm.heading_sigma_rad = " + num(noisy.heading_sigma_rad) +
      ", cvm.speed_sigma_mps = " + num(noisy.speed_sigma_mps) + " (" + num(best_scale) +
      " x cvm-noise): the lowest validation KDE-NLL of the noisy constant velocity; cvm.rollouts "
      "= " +
      std::to_string(k) + " = predictor.num_rollouts");

  // 3. The sampler's start velocity, by its point ADE (defaults otherwise: β = 2).
  cfg.predictor.beta = 2.0;
  const auto modRun = [&](const predictor::PredictorOptions& o) {
    const predictor::MoDPredictor p(map, o);
    return evaluate(p);
  };
  predictor::PredictorOptions po = cfg.predictor;
  best = INFINITY;
  for (const auto sv : sources)
    for (const double w : {0.5, 1.5, 3.0}) {
      predictor::PredictorOptions o = cfg.predictor;
      o.start_velocity = sv;
      o.velocity_sigma_steps = w;
      const Scores s = modRun(o);
      say("  predictor start velocity " + predictor::toString(sv) + ", window " + num(w) +
          " steps: " + scoreLine(s));
      if (s.ade < best) {
        best = s.ade;
        po = o;
      }
    }
  say("predictor.start_velocity = " + predictor::toString(po.start_velocity) +
      ", predictor.velocity_sigma_steps = " + num(po.velocity_sigma_steps) +
      ": the lowest validation point ADE of the sampler");

  // 4. The rollouts' spread, by J, in stages, each value tried against the best so far. The
  //    draws at the start are stratified (a Latin hypercube over the k rollouts) and the point
  //    prediction's density weights are off (τ = 0) while the spread is chosen: with speed noise
  //    the map's density favours its typical speed over the person's own (τ = 1 is tried last).
  say("objective J = mean over the horizons of ADE / ADE(deterministic cvm) + minADE / "
      "minADE(noisy cvm) + 0.1 x (KDE-NLL - KDE-NLL(noisy cvm)) on the validation windows");
  predictor::EvaluationOptions eval_mod = eval;
  eval_mod.weight_temperature = 0.0;
  const auto scoredWith = [&](const predictor::PredictorOptions& o,
                              const predictor::EvaluationOptions& e, const std::string& label) {
    const predictor::MoDPredictor p(map, o);
    const Scores s = scoresOf(predictor::evaluatePredictor(p, val, e, a.run.seed, a.run.threads));
    const double j = objective(s, cvm_scores, noisy_scores);
    std::ostringstream js;
    js << std::fixed << std::setprecision(4) << j;
    say("  " + label + ": " + scoreLine(s) + ", J " + js.str());
    return j;
  };
  const auto scored = [&](const predictor::PredictorOptions& o, const std::string& label) {
    return scoredWith(o, eval_mod, label);
  };
  best = INFINITY;
  predictor::PredictorOptions chosen = po;
  chosen.start_noise_sampling = predictor::NoiseSampling::kStratified;
  double chosen_noise = 0.0;
  for (const double beta : {1.0, 2.0, 4.0})
    for (const double noise : {0.0, 0.5, 1.0}) {
      predictor::PredictorOptions o = po;
      o.start_noise_sampling = predictor::NoiseSampling::kStratified;
      o.beta = beta;
      o.start_heading_sigma_rad = noise * noisy.heading_sigma_rad;
      o.start_speed_sigma_mps = noise * noisy.speed_sigma_mps;
      const double j =
          scored(o, "beta " + num(beta) + ", start noise " + num(noise) + " x the cvm sigma");
      if (j < best) {
        best = j;
        chosen = o;
        chosen_noise = noise;
      }
    }
  say("predictor.beta = " + num(chosen.beta) +
      ", predictor.start_heading_sigma_rad = " + num(chosen.start_heading_sigma_rad) +
      ", predictor.start_speed_sigma_mps = " + num(chosen.start_speed_sigma_mps) + " (" +
      num(chosen_noise) +
      " x the noisy constant velocity's), start_noise_sampling = " + "stratified: the lowest J");
  // One value of a key against the best so far; kept if its J is lower.
  const auto tryValue = [&](const predictor::PredictorOptions& o, const std::string& label) {
    const double j = scored(o, label);
    if (j < best) {
      best = j;
      chosen = o;
      return true;
    }
    return false;
  };
  const double h_max = *std::max_element(eval.horizons_s.begin(), eval.horizons_s.end());
  {
    predictor::PredictorOptions o = chosen;
    o.component_draw = predictor::ComponentDraw::kCurrentVelocity;
    tryValue(o, "component_draw current_velocity");
    say("predictor.component_draw = " + predictor::toString(chosen.component_draw) +
        ": the lower J of weights and current_velocity");
  }
  {
    predictor::PredictorOptions o = chosen;
    o.speed_relaxation_time_s = h_max / 2.0;
    o.speed_blending = false;
    tryValue(o, "speed_relaxation_time_s " + num(o.speed_relaxation_time_s) +
                    " (half the longest horizon)");
    say("predictor.speed_relaxation_time_s = " + num(chosen.speed_relaxation_time_s) +
        ": the lower J (0 is the value above)");
  }
  {
    const predictor::PredictorOptions before = chosen;
    for (const double f : {0.25, 1.0}) {
      predictor::PredictorOptions o = before;
      o.stop_rate_per_s = f / h_max;
      tryValue(o, "stop_rate_per_s " + num(o.stop_rate_per_s) + " (" + num(f) +
                      " / the longest horizon)");
    }
    say("predictor.stop_rate_per_s = " + num(chosen.stop_rate_per_s) +
        ": the lowest J (0 is the value above)");
  }
  {
    const predictor::PredictorOptions before = chosen;
    for (const double f : {0.5, 1.0}) {
      predictor::PredictorOptions o = before;
      o.heading_noise_rad_per_sqrt_s = f * noisy.heading_sigma_rad / std::sqrt(h_max);
      tryValue(o, "heading_noise_rad_per_sqrt_s " + num(o.heading_noise_rad_per_sqrt_s) + " (" +
                      num(f) + " x the cvm heading sigma / sqrt(the longest horizon))");
    }
    say("predictor.heading_noise_rad_per_sqrt_s = " + num(chosen.heading_noise_rad_per_sqrt_s) +
        ": the lowest J (0 is the value above)");
  }
  {
    const predictor::PredictorOptions before = chosen;
    for (const double f : {0.25, 0.5}) {
      predictor::PredictorOptions o = before;
      o.position_noise_m_per_sqrt_s = f * noisy.speed_sigma_mps * std::sqrt(cfg.predictor.dt_s);
      if (!(o.position_noise_m_per_sqrt_s > 0.0)) continue;
      tryValue(o, "position_noise_m_per_sqrt_s " + num(o.position_noise_m_per_sqrt_s) + " (" +
                      num(f) + " x the cvm speed sigma x sqrt(dt))");
    }
    say("predictor.position_noise_m_per_sqrt_s = " + num(chosen.position_noise_m_per_sqrt_s) +
        ": the lowest J (0 is the value above)");
  }
  const predictor::PredictorOptions before_mixture = chosen;
  for (const double share : {0.25, 0.5, 0.75}) {
    predictor::PredictorOptions o = before_mixture;
    o.mixture_cvm_share = share;
    o.mixture_heading_sigma_rad = noisy.heading_sigma_rad;
    o.mixture_speed_sigma_mps = noisy.speed_sigma_mps;
    tryValue(o, "mixture_cvm_share " + num(share));
  }
  say("predictor.mixture_cvm_share = " + num(chosen.mixture_cvm_share) +
      (chosen.mixture_cvm_share > 0.0 ? " (its sigma the noisy constant velocity's)" : "") +
      ": the lowest J (0 is the value above)");
  {
    predictor::PredictorOptions o = chosen;
    o.start_noise_sampling = predictor::NoiseSampling::kRandom;
    tryValue(o, "start_noise_sampling random");
    say("predictor.start_noise_sampling = " + predictor::toString(chosen.start_noise_sampling) +
        ": the lower J of stratified and random");
  }
  {
    // Importance resampling: k of 2k candidates by their path likelihood under the map (a factor
    // of 2 keeps lhmp predict within twice its time).
    const predictor::PredictorOptions before = chosen;
    for (const double tau : {0.25, 0.5, 1.0}) {
      predictor::PredictorOptions o = before;
      o.resample_factor = 2;
      o.resample_temperature = tau;
      tryValue(o, "resample_factor 2, resample_temperature " + num(tau));
    }
    say("predictor.resample_factor = " + std::to_string(chosen.resample_factor) +
        ", predictor.resample_temperature = " + num(chosen.resample_temperature) +
        ": the lowest J (factor 1, no resampling, is the value above)");
  }
  double temperature = 0.0;
  {
    predictor::EvaluationOptions e = eval_mod;
    e.weight_temperature = 1.0;
    const double j = scoredWith(chosen, e, "evaluation.weight_temperature 1");
    if (j < best) {
      best = j;
      temperature = 1.0;
    }
    say("evaluation.weight_temperature = " + num(temperature) +
        ": the lower J of 0 (equal weights) and 1 (the density weights)");
  }
  cfg.evaluation.weight_temperature = temperature;
  cfg.predictor = chosen;
  cfg.cvm = noisy;
  cfg.evaluation.start_stride_s = 0.0;
  cfg.validate();

  // 7. The learned forecaster and the pools against the sampler, by the same J.
  const std::string model_path = a.out + ".forecaster.lhmpf";
  // The final outputs (the refitted forecaster, the config that names it, the JSON): all or none.
  // It begins after the last file that is read back (the maps) and the last checkpoint.
  std::optional<OutputBatch> finals;
  if (!a.no_forecaster) try {
      const auto t7 = Clock::now();
      // What lhmp train-forecaster --data ... --map M trains by default (setMixtureDefaults:
      // 6 modes, the default map times, the Gaussian density, the L1 point head; the training's
      // defaults: mode anchors, window stride 3), on the config's grid.
      predictor::ForecasterHeader h;
      predictor::forecasterGridFromConfig(cfg, h);
      h.bounds = !a.data.bounds.empty() ? Bounds{a.data.bounds[0], a.data.bounds[1],
                                                 a.data.bounds[2], a.data.bounds[3]}
                                        : predictor::trajectoryExtent(rest, "--data", "--bounds");
      setMixtureDefaults(h);  // ForecasterCommand.cpp
      h.map_type = map->typeName();
      h.map_hash = predictor::fileContentHash(map_path);
      predictor::ForecasterMaps maps;
      maps.map = map;
      predictor::ForecasterTraining t;
      t.seed = a.run.seed;
      t.threads = a.run.threads;
      t.validate();
      say("7. the map-conditioned mixture forecaster (lhmp train-forecaster's defaults: " +
          std::to_string(h.modes) + " modes, " + h.density + " density" +
          (h.point_head ? ", an L1 point head" : "") + ", MLP 2 x " +
          std::to_string(t.hidden_width) + ", " + std::to_string(t.epochs) + " epochs, seed " +
          std::to_string(t.seed) +
          ") on the map-training persons with the validation map (features in-sample, as "
          "lhmp train-forecaster without --fold-maps), then scored on the validation windows "
          "with the same k and J, alone and pooled with the sampler");
      const auto trainWith = [&](const predictor::ForecasterHeader& hh,
                                 const std::vector<Trajectory>& on, predictor::ForecasterMaps* mm) {
        ProgressReporter epochs("calibrate: forecaster epochs", "epochs");
        auto r = predictor::trainForecaster(
            hh, on, t, {},
            [&epochs](int e, int n, double loss, double secs) {
              std::ostringstream m;
              m << "calibrate: forecaster epoch " << e << "/" << n << ", loss " << std::fixed
                << std::setprecision(4) << loss << " nats/step, " << clockText(secs)
                << " elapsed, ETA " << clockText(secs / e * (n - e));
              epochs.step(static_cast<std::size_t>(e), static_cast<std::size_t>(n), m.str());
            },
            mm);
        epochs.finish();
        return r;
      };
      const auto trained = trainWith(h, rest, &maps);
      const auto model = std::make_shared<const predictor::ForecasterModel>(trained);
      std::ostringstream sj;
      sj << std::fixed << std::setprecision(4) << best;
      say("  sampler (steps 1-6): J " + sj.str());
      const auto jText = [](double j) {
        std::ostringstream o;
        o << std::fixed << std::setprecision(4) << j;
        return o.str();
      };
      // Scored as lhmp predict serves it: the config's adjustments of ForecasterCommand.cpp.
      const auto scoreServed = [&](predictor::PredictConfig c, bool pool,
                                   const std::string& label) {
        c.evaluation.start_stride_s = eval.start_stride_s;
        const std::unique_ptr<predictor::Predictor> p =
            pool ? makePoolPredictor(model, c, map) : makeForecasterPredictor(model, c, map);
        const Scores s = scoresOf(
            predictor::evaluatePredictor(*p, val, c.evaluation, a.run.seed, a.run.threads));
        const double j = objective(s, cvm_scores, noisy_scores);
        say("  " + label + ": " + scoreLine(s) + ", J " + jText(j));
        return j;
      };
      // The forecaster alone serves its own point forecast (the point head: point_prediction
      // model), not the sampler's rule; the written config names it, so that lhmp predict serves
      // what is scored here.
      predictor::PredictConfig out_cfg = cfg;
      out_cfg.type = predictor::PredictorType::kForecaster;
      out_cfg.evaluation.point_prediction = predictor::PointPrediction::kModel;
      const double j_forecaster =
          scoreServed(out_cfg, false, "forecaster (evaluation.point_prediction model)");
      std::string chosen_label = "the sampler";
      double j_best = best;
      predictor::PredictConfig best_cfg = cfg;
      if (j_forecaster < j_best) {
        j_best = j_forecaster;
        best_cfg = out_cfg;
        chosen_label = "the forecaster";
      }
      // Each pool with the forecaster's point prediction (pool_point model) and with the sampler's
      // rule over the pooled rollouts (pool_point rollouts: evaluation.point_prediction).
      for (const double share : {0.5, 0.25, 0.75})
        for (const auto point : {predictor::PoolPoint::kModel, predictor::PoolPoint::kRollouts}) {
          predictor::PredictConfig c = cfg;
          c.type = predictor::PredictorType::kPool;
          c.forecaster.pool_share = share;
          c.forecaster.pool_point = point;
          const int kf = predictor::poolFirstRollouts(share, k);
          if (kf < 1 || kf > k - 1) continue;
          const std::string label = "pool, forecaster.pool_share " + num(share) +
                                    ", forecaster.pool_point " + predictor::toString(point);
          const double j = scoreServed(c, true,
                                       label + " (" + std::to_string(kf) + " forecaster + " +
                                           std::to_string(k - kf) + " sampler rollouts)");
          if (j < j_best) {
            j_best = j;
            best_cfg = c;
            chosen_label = "the " + label;
          }
        }
      // Then the spread of the chosen forecaster or pool: forecaster.spread_scale 0.85, 0.7 and
      // 0.55 (a temperature on the mixture's served spreads), each tried against the best so far
      // and kept only if its J is lower (the forecaster's density is fitted by its NLL on the
      // map-training persons, which a KDE of k draws need not score best).
      if (best_cfg.type != predictor::PredictorType::kMod) {
        const bool pool = best_cfg.type == predictor::PredictorType::kPool;
        const std::string base = chosen_label;
        for (const double scale : {0.85, 0.7, 0.55}) {
          predictor::PredictConfig c = best_cfg;
          c.forecaster.spread_scale = scale;
          const std::string label = base + ", forecaster.spread_scale " + num(scale);
          const double j = scoreServed(c, pool, label.substr(base.rfind("the ", 0) == 0 ? 4 : 0));
          if (j < j_best) {
            j_best = j;
            best_cfg = c;
            chosen_label = label;
          }
        }
      }
      const double secs7 = std::chrono::duration<double>(Clock::now() - t7).count();
      if (best_cfg.type == predictor::PredictorType::kMod) {
        say("predictor.type = mod: the sampler's J " + jText(best) + " is the lowest (forecaster " +
            jText(j_forecaster) + "); no model file written (" + num(std::round(secs7)) + " s)");
      } else {
        // The written model is refitted on every given person with the map lhmp train (or lhmp
        // build) builds from them without a config, the map lhmp predict is then given: its
        // features at training are those of that map (in-sample, as lhmp train-forecaster
        // without --fold-maps), not of the validation map, which another training of the same
        // map type answers differently. The choices above are the validation model's.
        const std::string full_path = a.out + (a.map_type == "nemo" ? ".map.nemo" : ".map.lhmp");
        say("refit: the map on all given persons, then the forecaster on all given persons with "
            "it (lhmp train-forecaster --data ... --map " +
            std::filesystem::path(full_path).filename().string() + " with these defaults)");
        buildMap(data.samples, full_path, "refit map");
        say("refit map written to " + full_path);
        const auto full_map = io::loadMap(full_path, "", io::MapLoadOptions{});
        predictor::ForecasterHeader hf = h;
        if (a.data.bounds.empty())
          hf.bounds = predictor::trajectoryExtent(trajectories, "--data", "--bounds");
        hf.map_type = full_map->typeName();
        hf.map_hash = predictor::fileContentHash(full_path);
        predictor::ForecasterMaps full_maps;
        full_maps.map = full_map;
        const auto refit = trainWith(hf, trajectories, &full_maps);
        finals.emplace();
        predictor::saveForecaster(refit, model_path);  // renamed with the config
        best_cfg.forecaster.model = std::filesystem::path(model_path).filename().string();
        best_cfg.forecaster.map_check = predictor::ForecasterMapCheck::kType;
        cfg = best_cfg;
        cfg.validate();
        say("predictor.type = " + predictor::toString(cfg.type) + ": " + chosen_label +
            " has the lowest J (" + jText(j_best) + " against the sampler's " + jText(best) +
            "); forecaster.model = " + cfg.forecaster.model +
            " (written next to this config, refitted with " +
            std::filesystem::path(full_path).filename().string() +
            "), forecaster.map_check = type (lhmp predict is given the user's map of the same "
            "type)" +
            (cfg.type == predictor::PredictorType::kPool
                 ? ", forecaster.pool_share = " + num(cfg.forecaster.pool_share) +
                       ", forecaster.pool_point = " + predictor::toString(cfg.forecaster.pool_point)
                 : std::string()) +
            (cfg.forecaster.spread_scale != 1.0
                 ? ", forecaster.spread_scale = " + num(cfg.forecaster.spread_scale)
                 : std::string()) +
            " (" + num(std::round(std::chrono::duration<double>(Clock::now() - t7).count())) +
            " s, with the refit)");
      }
    } catch (const predictor::MapAnswersNothing& e) {
      // A map that answers along no training window (a heading-only map, a map of another place):
      // the forecaster would read nothing from it, so it is no candidate; the sampler stays.
      say(std::string("7. no forecaster candidate: ") + e.what() +
          "; the sampler of steps 1-6 stays");
    }

  std::string yaml = "# lhmp calibrate --map-type " + a.map_type + " on";
  for (const auto& f : a.data.files) yaml += " " + f;
  yaml += " (--persons " + a.data.persons +
          ")\n# Every choice, on validation persons of these "
          "training persons only:\n";
  for (const auto& line : log) yaml += "#   " + line + "\n";
  yaml +=
      "# --predictor cvm with this config is the calibrated noisy constant velocity; with\n"
      "# cvm.rollouts: 1 and both sigma 0 the deterministic one.\n";
  if (cfg.type == predictor::PredictorType::kForecaster)
    yaml +=
        "# evaluation.point_prediction: model is the forecaster's own point forecast (its point\n"
        "# head); --predictor cvm or mod with this config takes the mean of its rollouts "
        "instead.\n";
  yaml += predictor::toYaml(cfg);
  if (!finals) finals.emplace();
  io::writeFileAtomically(a.out, yaml);
  if (!a.json_path.empty()) {
    nlohmann::json j;
    j["choices"] = log;
    j["config"] = nlohmann::json::parse(predictor::configJson(cfg));
    j["seconds"] = std::chrono::duration<double>(Clock::now() - t_start).count();
    writeJson(a.json_path, j);
  }
  finals->commit();
  std::cout << "calibrate: wrote " << a.out << " in "
            << std::chrono::duration<double>(Clock::now() - t_start).count() << " s\n";
}

}  // namespace

void addCalibrateCommand(CLI::App& app) {
  auto args = std::make_shared<CalibrateArgs>();
  auto* cmd = app.add_subcommand(
      "calibrate",
      "Choose the predictor's settings and the noisy constant velocity's on validation persons "
      "of training recordings; write a predictor config");
  cmd->footer(
      "Example:\n  lhmp calibrate --data $LHMP_DATA_DIR/eth_ucy/sgan_format/train/"
      "students003_train.txt \\\n    --data-format sgan --map-type nemo --out out/P_nemo.yaml\n"
      "Then: lhmp predict --map M.nemo --data TEST --config out/P_nemo.yaml --json out.json");
  args->data.add(*cmd);
  args->run.add(*cmd);
  cmd->add_option("--map-type", args->map_type,
                  "nemo (default): lhmp train's no-config rule | cliff: lhmp build --type cliff");
  outputFile(cmd->add_option("--out", args->out,
                             "The predictor config (YAML; its folder is created if missing)"),
             true)
      ->required();
  outputFile(cmd->add_option("--json", args->json_path, "Every choice and the config as JSON"));
  cmd->add_flag("--no-forecaster", args->no_forecaster,
                "Skip step 7 (training the learned forecaster and choosing between the sampler, "
                "the forecaster and pools of both): the config of the sampler alone");
  addChecked(*cmd, "--validation-modulus", args->validation_modulus,
             "Validation persons: id divisible by this, among the given persons (default 7)",
             Rule::atLeast(2));
  cmd->callback([args] { run(*args); });
}

}  // namespace lhmp::app
