// Training and prediction time of the learned MLP forecaster (issue 40, docs/forecaster.md): the
// ATC train split (all *_train files) at the settings, then `predict` on the whole ATC
// test split. Prints one JSON object.
//
//   forecaster_bench [--epochs N] [--threads T] [--reps N] [--data-dir DIR]
//
// Training: one run (minutes at the full 40 epochs; no warm-up: the first epoch is reported
// apart, the median epoch beside the total). Prediction: one warm-up, then N timed runs (default
// 5) of evaluatePredictor over the test split (data loading excluded); the median and min.

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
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

}  // namespace

int main(int argc, char** argv) {
  int epochs = 40, threads = 2, reps = 5;
  std::string data_dir = io::dataDir();
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--epochs")
      epochs = std::stoi(argv[i + 1]);
    else if (a == "--threads")
      threads = std::stoi(argv[i + 1]);
    else if (a == "--reps")
      reps = std::stoi(argv[i + 1]);
    else if (a == "--data-dir")
      data_dir = argv[i + 1];
    else {
      std::cerr << "unknown option " << a << "\n";
      return 2;
    }
  }
  const fs::path dir = fs::path(data_dir) / "atc" / "trajectories_20121024_1hz";
  if (!fs::exists(dir)) {
    std::cerr << "forecaster_bench: no ATC recordings at " << dir << " (scripts/get-data)\n";
    return 1;
  }
  const Dataset train = io::loadDataset(files(dir, "_train.csv.gz"), io::DataOptions{});
  const Dataset test = io::loadDataset(files(dir, "_test.csv.gz"), io::DataOptions{});
  predictor::ForecasterHeader h;
  h.bounds = Bounds{-60, 80, -40, 20};
  predictor::ForecasterTraining t;
  t.epochs = epochs;
  t.threads = threads;
  std::vector<double> epoch_s;
  double last = 0;
  const auto t0 = std::chrono::steady_clock::now();
  const auto model = std::make_shared<predictor::ForecasterModel>(
      predictor::trainForecaster(h, train.trajectories, t, {}, [&](int, int, double, double s) {
        epoch_s.push_back(s - last);
        last = s;
      }));
  const double train_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const predictor::ForecasterPredictor pred(model);
  predictor::EvaluationOptions eo;
  std::vector<double> runs;
  std::size_t n = 0;
  for (int r = 0; r <= reps; ++r) {
    const auto run = predictor::evaluatePredictor(pred, test.trajectories, eo, 42, threads);
    n = run.trajectories.size();
    if (r > 0) runs.push_back(run.seconds);  // run 0: warm-up
  }
  nlohmann::json j{{"bench", "forecaster_bench"},
                   {"cpu", cpuModel()},
                   {"threads", threads},
                   {"train_trajectories", train.trajectories.size()},
                   {"epochs", epochs},
                   {"train_s", train_s},
                   {"first_epoch_s", epoch_s.empty() ? 0.0 : epoch_s.front()},
                   {"median_epoch_s", epoch_s.empty() ? 0.0 : median(epoch_s)},
                   {"predict_trajectories", n},
                   {"predict_median_s", median(runs)},
                   {"predict_min_s", *std::min_element(runs.begin(), runs.end())},
                   {"predict_reps", reps}};
  std::cout << j.dump(1) << "\n";
  return 0;
}
