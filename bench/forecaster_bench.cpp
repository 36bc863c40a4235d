// Training and prediction time of the learned forecasters (issue 40, docs/forecaster.md): the ATC
// train split (all *_train files) at the settings, then `predict` on the whole ATC test
// split; or one ETH/UCY scene (`--scene NAME`: all_data/NAME.txt, sgan format, persons not
// divisible by 10 for training and the others for prediction, dt 0.4 s, 8 observed points, 12 s,
// the training data's extent as bounds, as `lhmp train-forecaster` derives them without a config).
// Prints one JSON object.
//
//   forecaster_bench [--kind mlp|mixture] [--epochs N] [--threads T] [--reps N]
//                    [--train-reps N] [--warmup-epochs N] [--scene NAME] [--data-dir DIR]
//                    [--modes K]
//
// --kind mixture trains the mixture of K modes (--modes, default 6: lhmp train-forecaster's
// default since 2026-12-24, evening; 3 before) with its map inputs set to zero (the network,
// the loss and the optimiser of the map-conditioned kind; a map's queries only add to the window
// building, reported apart) and the L1 point head, as `lhmp train-forecaster` trains the mixture
// by default (the JSON's point_head says so).
//
// The machine is shared, so every phase reports its wall time and the process's CPU time (all
// threads; CLOCK_PROCESS_CPUTIME_ID), and the 1-minute load average is read before and after.
// Training: a warm-up run of --warmup-epochs epochs (default 1; discarded), then --train-reps
// timed runs (default 1) of --epochs epochs: the median total, the median epoch (wall and CPU),
// the window building apart. Prediction: one warm-up, then --reps timed runs (default 5) of
// evaluatePredictor (data loading excluded): the median and min.

#include <time.h>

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
#include "lhmp/predictor/Evaluation.hpp"
#include "lhmp/predictor/Forecaster.hpp"

namespace fs = std::filesystem;
using namespace lhmp;

namespace {

using bench::cpuModel;
using bench::cpuNow;
using bench::median;

std::vector<std::string> files(const fs::path& dir, const std::string& suffix) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().string().size() > suffix.size() &&
        e.path().string().compare(e.path().string().size() - suffix.size(), suffix.size(),
                                  suffix) == 0)
      out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

double wallNow() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// The 1-minute load average (-1 where /proc/loadavg is missing).
double loadAverage() {
  std::ifstream in("/proc/loadavg");
  double l = -1;
  in >> l;
  return l;
}

struct TrainRun {
  double wall_s = 0, cpu_s = 0;
  std::vector<double> epoch_wall, epoch_cpu;
  predictor::ForecasterModel model;
};

TrainRun train(const predictor::ForecasterHeader& h, const std::vector<Trajectory>& tr,
               const predictor::ForecasterTraining& t, const predictor::ForecasterMaps* maps) {
  TrainRun r;
  const double w0 = wallNow(), c0 = cpuNow();
  double lw = 0, lc = 0;
  bool first = true;
  r.model = predictor::trainForecaster(
      h, tr, t, {},
      [&](int, int, double, double) {
        const double w = wallNow(), c = cpuNow();
        if (!first) {  // the first epoch also builds the windows: kept apart below
          r.epoch_wall.push_back(w - lw);
          r.epoch_cpu.push_back(c - lc);
        }
        first = false;
        lw = w;
        lc = c;
      },
      maps);
  r.wall_s = wallNow() - w0;
  r.cpu_s = cpuNow() - c0;
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  int epochs = 40, threads = 2, reps = 5, train_reps = 1, warmup_epochs = 1, modes = 6;
  std::string data_dir = io::dataDir(), kind = "mlp", scene;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--epochs")
      epochs = std::stoi(argv[i + 1]);
    else if (a == "--threads")
      threads = std::stoi(argv[i + 1]);
    else if (a == "--reps")
      reps = std::stoi(argv[i + 1]);
    else if (a == "--train-reps")
      train_reps = std::stoi(argv[i + 1]);
    else if (a == "--warmup-epochs")
      warmup_epochs = std::stoi(argv[i + 1]);
    else if (a == "--kind")
      kind = argv[i + 1];
    else if (a == "--modes")
      modes = std::stoi(argv[i + 1]);
    else if (a == "--scene")
      scene = argv[i + 1];
    else if (a == "--data-dir")
      data_dir = argv[i + 1];
    else {
      std::cerr << "unknown option " << a << "\n";
      return 2;
    }
  }
  if ((argc - 1) % 2 != 0) {
    std::cerr << "forecaster_bench: every option takes a value\n";
    return 2;
  }
  if (modes < 1 || modes > 64) {
    std::cerr << "forecaster_bench: --modes " << modes << "; must be in [1, 64]\n";
    return 2;
  }
  if (kind != "mlp" && kind != "mixture") {
    std::cerr << "forecaster_bench: --kind " << kind << "; known: mlp, mixture\n";
    return 2;
  }
  if (epochs < 2 || reps < 1 || train_reps < 1 || warmup_epochs < 0) {
    std::cerr << "forecaster_bench: --epochs >= 2, --reps >= 1, --train-reps >= 1, "
                 "--warmup-epochs >= 0\n";
    return 2;
  }
  const double load_start = loadAverage();
  predictor::ForecasterHeader h;
  h.kind = kind;
  Dataset train_set, test_set;
  std::string dataset;
  if (scene.empty()) {
    const fs::path dir = fs::path(data_dir) / "atc" / "trajectories_20121024_1hz";
    if (!fs::exists(dir)) {
      std::cerr << "forecaster_bench: no ATC recordings at " << dir << " (scripts/get-data)\n";
      return 1;
    }
    train_set = io::loadDataset(files(dir, "_train.csv.gz"), io::DataOptions{});
    test_set = io::loadDataset(files(dir, "_test.csv.gz"), io::DataOptions{});
    h.bounds = Bounds{-60, 80, -40, 20};
    dataset = "atc train split / test split";
  } else {
    const fs::path file =
        fs::path(data_dir) / "eth_ucy" / "sgan_format" / "all_data" / (scene + ".txt");
    if (!fs::exists(file)) {
      std::cerr << "forecaster_bench: no ETH/UCY scene at " << file << " (scripts/get-data)\n";
      return 1;
    }
    io::DataOptions o;
    o.format = io::DataFormat::kSgan;
    o.persons = io::PersonSelection::kTrain;
    train_set = io::loadDataset({file.string()}, o);
    o.persons = io::PersonSelection::kTest;
    test_set = io::loadDataset({file.string()}, o);
    h.dt_s = 0.4;
    h.observe_points = 8;
    h.horizon_steps = 30;
    Bounds b{1e300, -1e300, 1e300, -1e300};
    for (const auto& t : train_set.trajectories)
      for (const auto& p : t.points) {
        b.x_min = std::min(b.x_min, p.x_m);
        b.x_max = std::max(b.x_max, p.x_m);
        b.y_min = std::min(b.y_min, p.y_m);
        b.y_max = std::max(b.y_max, p.y_m);
      }
    h.bounds = b;
    dataset = "eth_ucy " + scene + " --persons train / test";
  }
  if (h.mixture()) {
    h.modes = modes;
    const double H = h.dt_s * h.horizon_steps;
    h.map_times_s = {0.0, H / 12, H / 6, H / 3, 2 * H / 3};
    h.map_zero = true;
    h.point_head = true;  // lhmp train-forecaster's default (setMixtureDefaults)
  }
  predictor::ForecasterTraining t;
  t.threads = threads;

  // Window building alone (what the first epoch adds).
  double windows_s = 0, windows_cpu_s = 0;
  std::size_t windows = 0;
  {
    const double w0 = wallNow(), c0 = cpuNow();
    windows = predictor::forecasterWindows(h, train_set.trajectories, t.window_stride_steps).n;
    windows_s = wallNow() - w0;
    windows_cpu_s = cpuNow() - c0;
  }
  if (warmup_epochs > 0) {
    predictor::ForecasterTraining w = t;
    w.epochs = warmup_epochs;
    (void)train(h, train_set.trajectories, w, nullptr);
  }
  t.epochs = epochs;
  std::vector<double> train_s, train_cpu_s, epoch_wall, epoch_cpu;
  std::shared_ptr<predictor::ForecasterModel> model;
  for (int r = 0; r < train_reps; ++r) {
    TrainRun run = train(h, train_set.trajectories, t, nullptr);
    train_s.push_back(run.wall_s);
    train_cpu_s.push_back(run.cpu_s);
    epoch_wall.insert(epoch_wall.end(), run.epoch_wall.begin(), run.epoch_wall.end());
    epoch_cpu.insert(epoch_cpu.end(), run.epoch_cpu.begin(), run.epoch_cpu.end());
    model = std::make_shared<predictor::ForecasterModel>(std::move(run.model));
  }
  const predictor::ForecasterPredictor pred(model, nullptr, h.mixture() ? 20 : 1);
  predictor::EvaluationOptions eo;
  eo.observe_points = h.observe_points;
  if (!scene.empty()) eo.horizons_s = {4.8, 12.0};
  std::vector<double> runs, runs_cpu;
  std::size_t n = 0;
  for (int r = 0; r <= reps; ++r) {
    const double c0 = cpuNow();
    const auto run = predictor::evaluatePredictor(pred, test_set.trajectories, eo, 42, threads);
    n = run.trajectories.size();
    if (r > 0) {  // run 0: warm-up
      runs.push_back(run.seconds);
      runs_cpu.push_back(cpuNow() - c0);
    }
  }
  nlohmann::json j{{"bench", "forecaster_bench"},
                   {"cpu", cpuModel()},
                   {"hardware_threads", std::thread::hardware_concurrency()},
                   {"load_average_start", load_start},
                   {"load_average_end", loadAverage()},
                   {"dataset", dataset},
                   {"kind", kind},
                   {"point_head", h.point_head},
                   {"modes", h.modes},
                   {"threads", threads},
                   {"train_trajectories", train_set.trajectories.size()},
                   {"train_windows", windows},
                   {"windows_s", windows_s},
                   {"windows_cpu_s", windows_cpu_s},
                   {"epochs", epochs},
                   {"warmup_epochs", warmup_epochs},
                   {"train_reps", train_reps},
                   {"train_s", median(train_s)},
                   {"train_cpu_s", median(train_cpu_s)},
                   {"first_epoch_s", 0.0},
                   {"median_epoch_s", median(epoch_wall)},
                   {"median_epoch_cpu_s", median(epoch_cpu)},
                   {"predict_trajectories", n},
                   {"predict_median_s", median(runs)},
                   {"predict_min_s", *std::min_element(runs.begin(), runs.end())},
                   {"predict_median_cpu_s", median(runs_cpu)},
                   {"predict_reps", reps}};
  // first_epoch_s (kept for the earlier JSON): the timed runs' total less their other epochs.
  j["first_epoch_s"] = median(train_s) - median(epoch_wall) * (epochs - 1);
  std::cout << j.dump(1) << "\n";
  return 0;
}
