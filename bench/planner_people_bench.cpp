// Latency of a prediction-aware query (issue #36, docs/benchmarks.md "Prediction-aware planning"):
// the time from the people's recordings at T to the planned path, as `lhmp plan --people` spends
// it per query: selecting who is present at T, predicting each of N of them (k = 20 rollouts,
// horizon people.horizon_s, configs/atc/lhmp.yaml's predictor on the same map), building the
// space-time field and planning with the shipped configs/atc/plan.yaml (astar_refine). The MoD
// cost table of the time window is built before the timed queries and reported apart
// (cost_table_s), as planner_bench does; a robot replanning at T keeps it.
//
// For N in --people-counts (5, 10, 20), planning times --times (JST hours, default 11:00, 13:00,
// 15:00, 17:00, 19:00 on 2012-10-24) and every pair of configs/atc/plan_pairs.yaml and
// plan_pairs_holdout.yaml: the N present persons (at least observe_points points at or before
// T, the last within 1 s) nearest to the pair's start (a time with fewer present is skipped for
// that N). One warm-up query first; --repeats R timed runs per case. Reports per N the median and
// 90th percentile of the query with prediction and of its parts (select, predict, field build,
// guide A*, refinement), the flow-only query at the same cases, the same in CPU time of the
// process ("cpu": on shared cores a query's wall time also waits for other processes), and the
// machine (CPU, threads, load average at start and end). Prints JSON (and writes it atomically to
// --json FILE).
//   planner_people_bench [--map PATH --map-format F] [--people FILE...] [--people-counts 5,10,20]
//                        [--times 11,13,15,17,19] [--repeats 1] [--json FILE]
// Defaults: the authors' full-day CLiFF-map, every ATC recording of the day (train and test
// persons: the most people present).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "BenchUtil.hpp"
#include "lhmp/io/DataDir.hpp"
#include "lhmp/io/DataReaders.hpp"
#include "lhmp/io/MapIO.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/occupancy/OccupancyMap.hpp"
#include "lhmp/people/People.hpp"
#include "lhmp/planner/Planner.hpp"
#include "lhmp/predictor/PredictorConfig.hpp"

using namespace lhmp;

namespace {
using bench::cpuNow;
using bench::quantile;

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}
std::string loadavg() {
  std::ifstream in("/proc/loadavg");
  std::string s;
  std::getline(in, s);
  return s;
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string x;
  while (std::getline(ss, x, ',')) out.push_back(x);
  return out;
}

nlohmann::json stats(const std::vector<double>& v) {
  return {{"median_s", v.empty() ? -1.0 : bench::median(v)},
          {"p90_s", quantile(v, 0.9)},
          {"n", v.size()}};
}

}  // namespace

int main(int argc, char** argv) try {
  const std::string src = LHMP_SOURCE_DIR;
  const std::string data = io::dataDir();
  std::string map_path = data + "/atc/mods/cliff_map_20121024_full_day.csv";
  std::string map_format = "cliff-matlab-csv";
  std::vector<std::string> people_files;
  std::vector<int> counts = {5, 10, 20};
  std::vector<double> hours = {11, 13, 15, 17, 19};
  int repeats = 1;
  std::string json_path;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto next = [&]() -> std::string {
      if (i + 1 >= argc) throw InvalidArgument(a + " needs a value");
      return argv[++i];
    };
    if (a == "--map") {
      map_path = next();
    } else if (a == "--map-format") {
      map_format = next();
    } else if (a == "--people") {
      while (i + 1 < argc && std::strncmp(argv[i + 1], "--", 2) != 0)
        people_files.push_back(argv[++i]);
    } else if (a == "--people-counts") {
      counts.clear();
      for (const auto& s : split(next())) counts.push_back(std::stoi(s));
    } else if (a == "--times") {
      hours.clear();
      for (const auto& s : split(next())) hours.push_back(std::stod(s));
    } else if (a == "--repeats") {
      repeats = std::stoi(next());
    } else if (a == "--json") {
      json_path = next();
    } else {
      throw InvalidArgument("unknown argument " + a +
                            " (--map, --map-format, --people, --people-counts, --times, --repeats, "
                            "--json)");
    }
  }
  if (repeats < 1) throw InvalidArgument("--repeats must be >= 1");
  if (people_files.empty()) {
    for (const auto& e :
         std::filesystem::directory_iterator(data + "/atc/trajectories_20121024_1hz"))
      if (e.path().string().size() > 7 &&
          e.path().string().compare(e.path().string().size() - 7, 7, ".csv.gz") == 0)
        people_files.push_back(e.path().string());
    std::sort(people_files.begin(), people_files.end());
  }
  const std::string load_start = loadavg();
  const auto occ = occupancy::OccupancyMap::load(src + "/configs/atc/map.yaml");
  const planner::PlannerOptions opt = planner::loadPlannerOptions(src + "/configs/atc/plan.yaml");
  const auto mod = io::loadMap(map_path, map_format);
  const auto cfg = predictor::loadPredictConfig(src + "/configs/atc/lhmp.yaml");
  const int observe = cfg.evaluation.observe_points;
  const occupancy::OccupancyMap* raw = &occ;
  const predictor::MoDPredictor pred(mod, people::makePredictorOptions(cfg.predictor, opt.people),
                                     [raw](double x, double y) { return raw->isFree(x, y); });
  io::DataOptions dopt;
  const auto t_load = Clock::now();
  const auto trajectories = io::loadDataset(people_files, dopt).trajectories;
  const double load_s = since(t_load);
  auto pairs = planner::loadPlanPairs(src + "/configs/atc/plan_pairs.yaml");
  for (auto& p : planner::loadPlanPairs(src + "/configs/atc/plan_pairs_holdout.yaml"))
    pairs.push_back(p);
  const planner::FlowPlanner fp(occ, mod, opt);
  constexpr double kJst10h = 1351040400.0;  // 2012-10-24 10:00 JST

  // The cost tables of every time window first (reported apart), then one warm-up query.
  std::vector<double> table_s;
  for (double h : hours)
    for (const auto& p : pairs) {
      double b = 0.0;
      fp.costTable(kJst10h + 3600.0 * (h - 10.0), p.request.start.x_m, p.request.start.y_m, &b);
      if (b > 0.0) table_s.push_back(b);
    }
  {
    const double t = kJst10h + 3600.0 * (hours.front() - 10.0);
    const auto present = people::peopleAt(trajectories, t, observe);
    auto req = pairs.front().request;
    req.time_s = t;
    req.people = people::predictPeople(pred, present.observed, t, opt.people, observe).field;
    fp.plan(req);
  }

  nlohmann::json out = {{"benchmark", "planner_people_bench"},
                        {"machine",
                         {{"cpu", bench::cpuModel()},
                          {"hardware_threads", std::thread::hardware_concurrency()},
                          {"loadavg_start", load_start}}},
                        {"map", map_path},
                        {"people_files", people_files.size()},
                        {"load_people_s", load_s},
                        {"planner", planner::toString(opt.planner)},
                        {"people",
                         {{"weight", opt.people.weight},
                          {"radius_m", opt.people.radius_m},
                          {"horizon_s", opt.people.horizon_s},
                          {"rollouts", 20}}},
                        {"repeats", repeats},
                        {"counts", nlohmann::json::array()}};
  for (int n : counts) {
    std::vector<double> total, select, predict, field, guide, refine, flow_only, present_n;
    std::vector<double> total_cpu, predict_cpu, plan_cpu, flow_only_cpu;
    int cases = 0, skipped_times = 0;
    for (double h : hours) {
      const double t = kJst10h + 3600.0 * (h - 10.0);
      if (static_cast<int>(people::peopleAt(trajectories, t, observe).observed.size()) < n) {
        ++skipped_times;
        continue;
      }
      for (const auto& p : pairs) {
        auto req = p.request;
        req.time_s = t;
        for (int k = 0; k < repeats; ++k) {
          const auto t0 = Clock::now();
          const double c0 = cpuNow();
          auto present = people::peopleAt(trajectories, t, observe);
          // The N nearest to the robot (the ones a robot would predict first).
          std::vector<std::size_t> idx(present.observed.size());
          for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = i;
          const auto d2 = [&](std::size_t i) {
            const auto& q = present.observed[i].points.back();
            return std::hypot(q.x_m - req.start.x_m, q.y_m - req.start.y_m);
          };
          std::stable_sort(idx.begin(), idx.end(),
                           [&](std::size_t a, std::size_t b2) { return d2(a) < d2(b2); });
          std::vector<Trajectory> chosen;
          for (int i = 0; i < n; ++i) chosen.push_back(present.observed[idx[i]]);
          const double sel = since(t0);
          const auto t1 = Clock::now();
          const double c1 = cpuNow();
          const auto pp = people::predictPeople(pred, chosen, t, opt.people, observe);
          const double pr = since(t1), pr_cpu = cpuNow() - c1;
          // The field's build alone, from the same rollouts (predictPeople's last step).
          const auto t2 = Clock::now();
          {
            std::vector<planner::TrackCost::Track> tracks;
            for (const auto& pred_i : pp.predictions)
              for (const auto& r : pred_i.rollouts) {
                planner::TrackCost::Track tr;
                tr.weight = 1.0 / static_cast<double>(pred_i.rollouts.size());
                tr.points.push_back({pred_i.start.t_s, pred_i.start.x_m, pred_i.start.y_m});
                for (const auto& q : r.points)
                  if (q.t_s <= t + opt.people.horizon_s) tr.points.push_back({q.t_s, q.x_m, q.y_m});
                tracks.push_back(std::move(tr));
              }
            const planner::TrackCost f(std::move(tracks), opt.people.radius_m,
                                       t + opt.people.horizon_s);
            (void)f.size();
          }
          const double fb = since(t2);
          req.people = pp.field;
          const auto t3 = Clock::now();
          const double c3 = cpuNow();
          const auto r = fp.plan(req);
          const double plan_s = since(t3), c4 = cpuNow();
          // Everything but the field's second build (a measurement only).
          total_cpu.push_back((c1 - c0) + pr_cpu + (c4 - c3));
          predict_cpu.push_back(pr_cpu);
          plan_cpu.push_back(c4 - c3);
          total.push_back(sel + pr + plan_s);
          select.push_back(sel);
          predict.push_back(pr);
          field.push_back(fb);
          guide.push_back(r.guide_s);
          refine.push_back(r.search_s);
          present_n.push_back(static_cast<double>(present.observed.size()));
          auto fo = req;
          fo.people = nullptr;
          const double c5 = cpuNow();
          flow_only.push_back(fp.plan(fo).time_s);
          flow_only_cpu.push_back(cpuNow() - c5);
        }
        ++cases;
      }
      std::cerr << "N = " << n << ", T = " << h << ":00 JST: " << cases << " cases\n";
    }
    out["counts"].push_back(
        {{"people", n},
         {"cases", cases},
         {"times_skipped_too_few_present", skipped_times},
         {"median_present_at_T", present_n.empty() ? -1.0 : bench::median(present_n)},
         {"query_with_prediction", stats(total)},
         {"select", stats(select)},
         {"predict_and_field", stats(predict)},
         {"field_build_alone", stats(field)},
         {"guide_astar", stats(guide)},
         {"refine", stats(refine)},
         {"flow_only_query", stats(flow_only)},
         {"cpu",
          {{"query_with_prediction", stats(total_cpu)},
           {"predict_and_field", stats(predict_cpu)},
           {"plan", stats(plan_cpu)},
           {"flow_only_query", stats(flow_only_cpu)}}}});
  }
  out["cost_table_s"] = stats(table_s);
  out["machine"]["loadavg_end"] = loadavg();
  const std::string text = out.dump(2) + "\n";
  std::cout << text;
  if (!json_path.empty()) {
    std::ofstream o(json_path + ".tmp");
    o << text;
    o.close();
    if (!o) throw IoError("cannot write " + json_path + ".tmp");
    std::filesystem::rename(json_path + ".tmp", json_path);
  }
  return 0;
} catch (const std::exception& e) {
  std::cerr << "planner_people_bench: " << e.what() << "\n";
  return 1;
}
