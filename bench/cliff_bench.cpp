// Build times of the classical maps of dynamics on the full ATC train split (issue #4): 11 hourly
// CLiFF-maps, the Online CLiFF-map sequence and the STeF-map, each with 1 and 2 threads (median of
// --reps runs after one warm-up), plus a single-threaded breakdown of the CLiFF fit (gathering,
// mean shift, EM). Prints JSON. Usage: cliff_bench [--reps N] [DATA_DIR]

#include <algorithm>
#include <chrono>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "lhmp/cliff/CliffMap.hpp"
#include "lhmp/io/DataDir.hpp"
#include "lhmp/io/DataReaders.hpp"
#include "lhmp/mod/Angles.hpp"
#include "lhmp/stef/StefMap.hpp"

using Clock = std::chrono::steady_clock;

namespace {

double processCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Median wall and process-CPU seconds of `reps` runs after one warm-up. On a shared machine the
// CPU seconds are the steadier number; wall ≈ CPU / threads when the cores are free.
template <class F>
nlohmann::json measure(int reps, F&& f) {
  f();  // warm-up
  std::vector<double> wall, cpu;
  for (int r = 0; r < reps; ++r) {
    const auto t0 = Clock::now();
    const double c0 = processCpuSeconds();
    f();
    cpu.push_back(processCpuSeconds() - c0);
    wall.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
  }
  std::sort(wall.begin(), wall.end());
  std::sort(cpu.begin(), cpu.end());
  return {{"wall_s", wall[wall.size() / 2]}, {"cpu_s", cpu[cpu.size() / 2]}};
}

}  // namespace

int main(int argc, char** argv) {
  int reps = 3;
  std::string dir = lhmp::io::dataDir() + "/atc/trajectories_20121024_1hz";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--reps" && i + 1 < argc)
      reps = std::max(1, std::stoi(argv[++i]));
    else
      dir = a;
  }
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().string().find("_train.csv.gz") != std::string::npos)
      files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  if (files.empty()) {
    std::cerr << "no *_train.csv.gz files in " << dir << "\n";
    return 1;
  }
  const lhmp::Dataset data = lhmp::io::loadDataset(files, {});
  nlohmann::json out{{"samples", data.samples.size()},
                     {"files", files.size()},
                     {"hardware_threads", std::thread::hardware_concurrency()},
                     {"reps", reps}};
  lhmp::cliff::SequenceOptions hourly;
  hourly.utc_offset_h = 9.0;
  for (int threads : {1, 2}) {
    nlohmann::json r;
    r["cliff_hourly"] =
        measure(reps, [&] { lhmp::cliff::buildCliffSequence(data.samples, {}, hourly, threads); });
    r["online_cliff"] = measure(
        reps, [&] { lhmp::cliff::buildOnlineCliffSequence(data.samples, {}, hourly, threads); });
    r["stef"] = measure(reps, [&] { lhmp::stef::buildStefMap(data.samples, {}, threads); });
    out["threads_" + std::to_string(threads)] = r;
  }
  // Where the hourly CLiFF time goes (one thread, one pass).
  double gather = 0, bandwidth = 0, mean_shift = 0, em = 0;
  std::size_t fits = 0, points = 0;
  const auto intervals = lhmp::cliff::splitIntoIntervals(data.samples, hourly);
  lhmp::cliff::CliffFitOptions fo;
  for (const auto& iv : intervals) {
    auto t0 = Clock::now();
    const auto g = lhmp::cliff::gatherOnGrid(data.samples, &iv.samples, 1.0, 1.0);
    gather += std::chrono::duration<double>(Clock::now() - t0).count();
    for (const auto& m : g.members) {
      if (m.size() < 3) continue;
      std::vector<lhmp::cliff::VelocityPoint> p;
      for (auto i : m)
        p.emplace_back(data.samples[i].speed_mps, lhmp::wrapTo2Pi(data.samples[i].heading_rad));
      ++fits;
      points += p.size();
      t0 = Clock::now();
      const auto h = lhmp::cliff::silvermanBandwidth(p);
      auto t1 = Clock::now();
      const auto cl = lhmp::cliff::meanShift(p, h, fo);
      auto t2 = Clock::now();
      std::vector<lhmp::MixtureComponent> init;
      for (const auto& c : cl) {
        lhmp::MixtureComponent mc;
        mc.weight = static_cast<double>(c.members.size());
        mc.mean = c.mode;
        mc.covariance = Eigen::Matrix2d::Identity() * 0.01;
        init.push_back(mc);
      }
      lhmp::cliff::emRefine(p, init, fo);
      auto t3 = Clock::now();
      bandwidth += std::chrono::duration<double>(t1 - t0).count();
      mean_shift += std::chrono::duration<double>(t2 - t1).count();
      em += std::chrono::duration<double>(t3 - t2).count();
    }
  }
  out["cliff_hourly_breakdown_1thread"] = {{"locations_fitted", fits},   {"points", points},
                                           {"gather_s", gather},         {"bandwidth_s", bandwidth},
                                           {"mean_shift_s", mean_shift}, {"em_s", em}};
  std::cout << out.dump(2) << std::endl;
  return 0;
}
