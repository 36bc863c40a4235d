// Online NeMo update cost (issue #17): wall time of one `lhmp update` step (nemo::update) on a real
// ATC hour, with the shipped update config and a full replay buffer. Prints one JSON object.
//   update_bench [--base-epochs N] [--repetitions R] [--threads T] [--hour H] [--config C]
// The base model is trained in-process by configs/atc/nemo.yaml on hour 9's train file with
// --base-epochs epochs (default 10: the update's cost depends on the data sizes and the network,
// not on how well the base was trained); its replay buffer is filled from hour 9 as
// `lhmp update --past-data` does. The timed step is the update with hour H's train file (default
// 13, the largest hour) plus the replay. One warm-up update,
// then the median of R (default 5) repetitions, each from the same base (the update is
// deterministic, so every repetition does identical work). Data: $LHMP_DATA_DIR (default
// datasets/) /atc/trajectories_20121024_1hz; exits 0 with {"skipped": ...} when it is absent.

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "lhmp/io/DataDir.hpp"
#include "lhmp/io/DataReaders.hpp"
#include "lhmp/mod/Parallel.hpp"
#include "lhmp/nemo/NemoYaml.hpp"
#include "lhmp/nemo/Trainer.hpp"
#include "lhmp/nemo/Update.hpp"

using namespace lhmp;
using Clock = std::chrono::steady_clock;

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

double peakRssMiB() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;  // ru_maxrss is KiB on Linux
}

std::vector<VelocitySample> hourSamples(const std::string& dir, int hour) {
  io::DataOptions o;
  o.bounds = Bounds{-60, 80, -40, 20};
  return io::loadDataset({dir + "/atc-1024-" + std::to_string(hour) + "_train.csv.gz"}, o).samples;
}

int intArg(int argc, char** argv, int& i) {
  if (i + 1 >= argc) {
    std::cerr << "update_bench: " << argv[i] << " needs a value\n";
    std::exit(2);
  }
  return std::atoi(argv[++i]);
}

}  // namespace

int main(int argc, char** argv) {
  int base_epochs = 10, repetitions = 5, threads = 0, hour = 13;
  std::string config_path = std::string(LHMP_SOURCE_DIR) + "/configs/atc/online_nemo.yaml";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--base-epochs")
      base_epochs = intArg(argc, argv, i);
    else if (a == "--repetitions")
      repetitions = intArg(argc, argv, i);
    else if (a == "--threads")
      threads = intArg(argc, argv, i);
    else if (a == "--hour")
      hour = intArg(argc, argv, i);
    else if (a == "--config" && i + 1 < argc)
      config_path = argv[++i];
    else {
      std::cerr << "usage: update_bench [--base-epochs N] [--repetitions R] [--threads T] "
                   "[--hour H] [--config C]\n";
      return 2;
    }
  }
  if (base_epochs < 1 || repetitions < 1 || threads < 0) {
    std::cerr << "update_bench: --base-epochs and --repetitions must be >= 1, --threads >= 0\n";
    return 2;
  }
  const std::string dir = io::dataDir() + "/atc/trajectories_20121024_1hz";
  if (!std::filesystem::exists(dir + "/atc-1024-9_train.csv.gz")) {
    std::cout << nlohmann::json{{"skipped", "no ATC recordings in " + dir}}.dump(2) << "\n";
    return 0;
  }
  try {
    const std::vector<VelocitySample> past = hourSamples(dir, 9);
    const std::vector<VelocitySample> fresh = hourSamples(dir, hour);

    nemo::NemoConfig base_config =
        nemo::loadNemoConfig(std::string(LHMP_SOURCE_DIR) + "/configs/atc/nemo.yaml");
    base_config.training.epochs = base_epochs;
    base_config.training.threads = threads;
    const auto tb = Clock::now();
    const nemo::TrainResult base = nemo::train(base_config, past);
    const double base_s = std::chrono::duration<double>(Clock::now() - tb).count();

    nemo::UpdateOptions opt = nemo::loadUpdateConfig(config_path);
    opt.threads = threads;
    nemo::ReplayBuffer replay;
    replay.capacity = opt.replay_size;
    replay.add(past, opt.seed);

    std::vector<double> wall;
    nemo::UpdateResult last;
    for (int r = 0; r <= repetitions; ++r) {  // r = 0: warm-up
      const auto t0 = Clock::now();
      last = nemo::update(base.model, replay, fresh, opt);
      const double s = std::chrono::duration<double>(Clock::now() - t0).count();
      if (r > 0) wall.push_back(s);
    }
    const double med = median(wall);
    const std::size_t trained = last.new_samples + last.replay_samples;
    nlohmann::json out = {
        {"benchmark", "nemo_update"},
        {"machine",
         {{"hardware_threads", std::thread::hardware_concurrency()},
          {"threads", resolveThreads(threads)}}},
        {"config", config_path},
        {"base",
         {{"hour", 9}, {"samples", past.size()}, {"epochs", base_epochs}, {"train_s", base_s}}},
        {"update",
         {{"hour", hour},
          {"new_samples", last.new_samples},
          {"replay_samples", last.replay_samples},
          {"epochs", opt.epochs},
          {"repetitions", repetitions},
          {"wall_s_median", med},
          {"wall_s_min", *std::min_element(wall.begin(), wall.end())},
          {"wall_s_max", *std::max_element(wall.begin(), wall.end())},
          {"samples_per_s", med > 0 ? static_cast<double>(trained) * opt.epochs / med : 0.0}}},
        {"peak_rss_mib", peakRssMiB()},
    };
    std::cout << out.dump(2) << "\n";
  } catch (const std::exception& e) {
    std::cerr << "update_bench: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
