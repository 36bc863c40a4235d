// lhmp cvm-noise: estimates the noise of the constant-velocity predictor (config section `cvm`)
// from recordings: the heading and speed a constant-velocity rollout would have needed to end at
// the true position, per horizon and pooled (docs/predictor.md).

#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>

#include "Commands.hpp"
#include "CommonOptions.hpp"
#include "lhmp/predictor/Evaluation.hpp"
#include "lhmp/predictor/PredictorConfig.hpp"

namespace lhmp::app {
namespace {

struct CvmNoiseArgs {
  DataArgs data;
  std::string config_path;
  std::string json_path;
  double min_displacement_m = 0.5;
};

nlohmann::json toJson(const predictor::CvmNoiseHorizon& h) {
  return {{"horizon_s", h.horizon_s},
          {"n", h.n},
          {"n_heading", h.n_heading},
          {"heading_rms_rad", h.heading_rms_rad},
          {"heading_mad_sigma_rad", h.heading_mad_sigma_rad},
          {"speed_rms_mps", h.speed_rms_mps},
          {"speed_mad_sigma_mps", h.speed_mad_sigma_mps},
          {"speed_bias_mps", h.speed_bias_mps}};
}

void run(const CvmNoiseArgs& a) {
  const auto cfg = predictor::loadPredictConfig(a.config_path);
  const Dataset data = a.data.load();
  // The constant-velocity predictor's start state: its own window if the cvm section sets one.
  const auto est = predictor::estimateCvmNoise(data.trajectories, cfg.evaluation,
                                               cfg.cvm.apply(cfg.predictor), a.min_displacement_m);
  std::cout << std::fixed << std::setprecision(4);
  std::cout << "cvm-noise: " << est.trajectories << " trajectories of " << data.trajectories.size()
            << "\nhorizon_s      n   heading RMS / MAD-σ [rad]   speed RMS / MAD-σ [m/s]   "
               "speed bias\n";
  auto row = [](const predictor::CvmNoiseHorizon& h, const std::string& label) {
    std::cout << std::setw(9) << label << std::setw(7) << h.n << "   " << h.heading_rms_rad << " / "
              << h.heading_mad_sigma_rad << "          " << h.speed_rms_mps << " / "
              << h.speed_mad_sigma_mps << "         " << h.speed_bias_mps << "\n";
  };
  nlohmann::json hs = nlohmann::json::array();
  for (const auto& h : est.horizons) {
    std::ostringstream label;
    label << std::setprecision(3) << std::defaultfloat << h.horizon_s;
    row(h, label.str());
    hs.push_back(toJson(h));
  }
  row(est.pooled, "pooled");
  std::cout << "config (pooled RMS):\ncvm:\n  heading_sigma_rad: " << est.pooled.heading_rms_rad
            << "\n  speed_sigma_mps: " << est.pooled.speed_rms_mps << "\n";
  if (!a.json_path.empty()) {
    nlohmann::json j;
    j["data"] = a.data.files;
    j["persons"] = a.data.persons;
    j["config_file"] = a.config_path;
    j["trajectories"] = est.trajectories;
    j["min_displacement_m"] = a.min_displacement_m;
    j["horizons"] = hs;
    j["pooled"] = toJson(est.pooled);
    j["suggested"] = {{"heading_sigma_rad", est.pooled.heading_rms_rad},
                      {"speed_sigma_mps", est.pooled.speed_rms_mps}};
    writeJson(a.json_path, j);
    std::cout << "wrote " << a.json_path << "\n";
  }
}

}  // namespace

void addCvmNoiseCommand(CLI::App& app) {
  auto args = std::make_shared<CvmNoiseArgs>();
  auto* cmd = app.add_subcommand(
      "cvm-noise", "Estimate the heading and speed noise of --predictor cvm from recordings");
  cmd->footer(
      "Example:\n  lhmp cvm-noise --data datasets/atc/trajectories_20121024_1hz/*_train.csv.gz \\\n"
      "    --config configs/atc/lhmp.yaml --json out/cvm_noise.json");
  args->data.add(*cmd);
  cmd->add_option("--config", args->config_path,
                  "Predictor YAML config: observation window, horizons, idle filter")
      ->required();
  outputFile(
      cmd->add_option("--json", args->json_path, "Per-horizon and pooled estimates as JSON"));
  addChecked(*cmd, "--min-displacement", args->min_displacement_m,
             "Heading errors only where the true displacement is at least this [m] "
             "(default 0.5)",
             Rule::nonNegative());
  cmd->callback([args] { run(*args); });
}

}  // namespace lhmp::app
