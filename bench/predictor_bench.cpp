// Rollout throughput of the MoD-sampling predictor (issue #5): the whole ATC test split (all
// *_test files), k rollouts of 60 s each, timed with 1 and 2 threads. Prints one JSON object.
//
//   predictor_bench [--map PATH] [--map-format F] [--reps N] [--k K] [--config YAML]
//                   [--data-dir DIR]
//
// --config: the predictor and evaluation options of a predictor YAML (configs/atc/lhmp.yaml: its
// rollout shaping, speed decay and point prediction); --k then overrides its num_rollouts.
// Without it: the default options with constant-velocity continuation (the issue-5 protocol).
//
// Defaults: the authors' full-day CLiFF-map and atc/trajectories_20121024_1hz at the data location
// (lhmp::io::dataDir(): $LHMP_DATA_DIR, else datasets/; scripts/get-data installs them).
// One warm-up run, then N timed runs (default 5); reports the median and min wall time of the
// prediction loop (data and map loading excluded) and rollouts/s.

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "BenchUtil.hpp"
#include "lhmp/io/DataDir.hpp"
#include "lhmp/io/DataReaders.hpp"
#include "lhmp/io/MapIO.hpp"
#include "lhmp/predictor/Evaluation.hpp"
#include "lhmp/predictor/Predictor.hpp"
#include "lhmp/predictor/PredictorConfig.hpp"
#ifdef LHMP_BENCH_HAS_NEMO
#include "lhmp/nemo/NemoMap.hpp"
#endif

namespace fs = std::filesystem;
using namespace lhmp;

namespace {

using bench::cpuModel;
using bench::median;

}  // namespace

int main(int argc, char** argv) {
  const std::string shared = io::dataDir();
  std::string map_path = shared + "/atc/mods/cliff_map_20121024_full_day.csv";
  std::string map_format;
  std::string data_dir = shared + "/atc/trajectories_20121024_1hz";
  int reps = 5, k = 0;
  std::string config_path;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << a << " needs a value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--map")
      map_path = next();
    else if (a == "--map-format")
      map_format = next();
    else if (a == "--reps")
      reps = std::stoi(next());
    else if (a == "--k")
      k = std::stoi(next());
    else if (a == "--config")
      config_path = next();
    else if (a == "--data-dir")
      data_dir = next();
    else {
      std::cerr << "unknown argument " << a << "\n";
      return 2;
    }
  }
  try {
#ifdef LHMP_BENCH_HAS_NEMO
    nemo::registerMapFormats();
#endif
    std::vector<std::string> files;
    for (const auto& e : fs::directory_iterator(data_dir)) {
      const auto name = e.path().filename().string();
      if (name.find("_test.csv") != std::string::npos) files.push_back(e.path().string());
    }
    std::sort(files.begin(), files.end());
    if (files.empty()) {
      std::cerr << "no *_test.csv* files in " << data_dir << "\n";
      return 1;
    }
    const Dataset data = io::loadDataset(files, io::DataOptions{});
    const auto map = io::loadMap(map_path, map_format);
    predictor::PredictorOptions po;  // the issue-5 protocol
    po.num_rollouts = 5;
    po.no_information = predictor::NoInformation::kConstantVelocity;
    predictor::EvaluationOptions eo;
    if (!config_path.empty()) {
      const auto cfg = predictor::loadPredictConfig(config_path);
      po = cfg.predictor;
      eo = cfg.evaluation;
    }
    if (k > 0) po.num_rollouts = k;
    k = po.num_rollouts;
    predictor::MoDPredictor pred(map, po);

    nlohmann::json out;
    out["benchmark"] = "predictor_rollouts";
    out["map"] = map_path;
    out["map_type"] = map->typeName();
    out["test_files"] = files.size();
    out["trajectories"] = data.trajectories.size();
    out["k"] = k;
    out["config"] = config_path.empty() ? "defaults (issue 5)" : config_path;
    out["point_prediction"] = predictor::toString(eo.point_prediction);
    out["horizon_s"] = po.horizon_s;
    out["dt_s"] = po.dt_s;
    out["reps"] = reps;
    out["cpu"] = cpuModel();
    out["hardware_threads"] = std::thread::hardware_concurrency();
    // The group start velocity (configs/atc/lhmp.yaml) looks at the test files' people.
    const predictor::NeighbourIndex neighbours(data.trajectories);
    const predictor::NeighbourIndex* nb = po.group_radius_m > 0.0 ? &neighbours : nullptr;
    out["group_start"] = nb != nullptr;
    nlohmann::json runs = nlohmann::json::array();
    for (const int threads : {1, 2}) {
      predictor::evaluatePredictor(pred, data.trajectories, eo, 42, threads, false, {},
                                   nb);  // warm-up
      std::vector<double> secs;
      std::size_t rollouts = 0, points = 0;
      for (int r = 0; r < reps; ++r) {
        const auto res =
            predictor::evaluatePredictor(pred, data.trajectories, eo, 42, threads, false, {}, nb);
        secs.push_back(res.seconds);
        rollouts = res.rollouts;
        points = res.rollout_points;
      }
      const double med = median(secs);
      runs.push_back({{"threads", threads},
                      {"median_s", med},
                      {"min_s", *std::min_element(secs.begin(), secs.end())},
                      {"rollouts", rollouts},
                      {"rollout_points", points},
                      {"rollouts_per_s", rollouts / med},
                      {"steps_per_s", points / med}});
    }
    out["runs"] = runs;
    std::cout << out.dump(2) << "\n";
  } catch (const std::exception& e) {
    std::cerr << "predictor_bench: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
