// Planner benchmark (issues #6, #15): on the ATC map, per MoD and state space, time to first
// solution and objective cost after a fixed iteration budget (first pair), and for one planner
// answering every pair of configs/atc/plan_pairs.yaml: the cost table's build time (once per time
// window) apart from the per-query search time. A small main printing JSON; one warm-up run, then
// medians over seeds. Usage:
//   planner_bench [--map PATH --map-format F]... [--iterations N] [--seeds K] [--space
//   r2|reeds_shepp|both] [--pairs N]
// Defaults: the authors' full-day CLiFF-map, 3000 iterations, 3 seeds, both spaces, all pairs.

#include <ompl/util/Console.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "lhmp/io/DataDir.hpp"
#include "lhmp/io/MapIO.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/occupancy/OccupancyMap.hpp"
#include "lhmp/planner/Planner.hpp"
#ifdef LHMP_BENCH_HAS_NEMO
#include "lhmp/nemo/NemoMap.hpp"
#endif
#ifdef LHMP_BENCH_HAS_STEF
#include "lhmp/stef/StefMap.hpp"
#endif

using namespace lhmp;

namespace {
double median(std::vector<double> v) {
  if (v.empty()) return -1.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}
}  // namespace

int main(int argc, char** argv) {
  try {
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
#ifdef LHMP_BENCH_HAS_NEMO
    nemo::registerMapFormats();
#endif
#ifdef LHMP_BENCH_HAS_STEF
    stef::registerMapFormats();
#endif
    const std::string src = LHMP_SOURCE_DIR;
    std::vector<std::pair<std::string, std::string>> maps;
    unsigned iterations = 3000;
    int seeds = 3;
    std::string spaces = "both";
    std::size_t n_pairs = 0;  // 0: all
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      const auto next = [&]() -> std::string {
        if (i + 1 >= argc) throw InvalidArgument(a + " needs a value");
        return argv[++i];
      };
      if (a == "--map")
        maps.push_back({next(), ""});
      else if (a == "--map-format") {
        if (maps.empty()) throw InvalidArgument("--map-format must follow --map");
        maps.back().second = next();
      } else if (a == "--iterations")
        iterations = static_cast<unsigned>(std::stoul(next()));
      else if (a == "--seeds")
        seeds = std::stoi(next());
      else if (a == "--space")
        spaces = next();
      else if (a == "--pairs")
        n_pairs = static_cast<std::size_t>(std::stoul(next()));
      else
        throw InvalidArgument("unknown argument " + a);
    }
    if (maps.empty())
      maps.push_back(
          {io::dataDir() + "/atc/mods/cliff_map_20121024_full_day.csv", "cliff-matlab-csv"});
    const auto occ = occupancy::OccupancyMap::load(src + "/configs/atc/map.yaml");
    planner::PlannerOptions base = planner::loadPlannerOptions(src + "/configs/atc/plan.yaml");
    base.iterations = iterations;
    base.time_limit_s = 0.0;
    const auto pairs = planner::loadPlanPairs(src + "/configs/atc/plan_pairs.yaml");
    const planner::PlanRequest req = pairs.front().request;  // west_to_east, the longest
    if (n_pairs == 0 || n_pairs > pairs.size()) n_pairs = pairs.size();

    nlohmann::json out = {
        {"benchmark", "planner_bench"},   {"pair", pairs.front().name},
        {"iterations", iterations},       {"seeds", seeds},
        {"pairs_per_planner", n_pairs},   {"hardware_threads", std::thread::hardware_concurrency()},
        {"runs", nlohmann::json::array()}};
    std::vector<planner::StateSpaceKind> kinds;
    if (spaces == "both" || spaces == "r2") kinds.push_back(planner::StateSpaceKind::kR2);
    if (spaces == "both" || spaces == "reeds_shepp")
      kinds.push_back(planner::StateSpaceKind::kReedsShepp);
    for (const auto& [path, format] : maps) {
      const auto t0 = std::chrono::steady_clock::now();
      const auto mod = io::loadMap(path, format);
      const double load_s =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      for (const auto kind : kinds)
        for (double w_c : {base.effectiveWc(), 0.0}) {
          planner::PlannerOptions o = base;
          o.state_space = kind;
          o.w_c = w_c;
          {  // warm-up (page-in, caches)
            planner::PlannerOptions w = o;
            w.iterations = 200;
            planner::FlowPlanner(occ, mod, w).plan(req);
          }
          std::vector<double> first_t, first_it, first_c, final_c, total_t, len, modc;
          std::vector<double> table_t, search_t, guide_t;
          int solved = 0;
          for (int s = 0; s < seeds; ++s) {
            planner::PlannerOptions so = o;
            so.seed = 42 + s;
            // One planner per seed answers every pair: the table of a time window is built by
            // the first query at that time and reused by the others.
            const planner::FlowPlanner fp(occ, mod, so);
            for (std::size_t q = 0; q < n_pairs; ++q) {
              const auto r = fp.plan(pairs[q].request);
              if (r.cost_grid_s > 0.0) table_t.push_back(r.cost_grid_s);
              search_t.push_back(r.search_s);
              guide_t.push_back(r.guide_s);
              if (q != 0) continue;  // the classic numbers: the first pair only
              if (r.first_solution_time_s >= 0) {
                first_t.push_back(r.first_solution_time_s);
                first_it.push_back(r.first_solution_iteration);
                first_c.push_back(r.first_solution_cost);
              }
              if (r.solved) {
                ++solved;
                final_c.push_back(r.total_cost);
                len.push_back(r.length_m);
                modc.push_back(r.mod_cost);
              }
              total_t.push_back(r.time_s);
            }
            std::cerr << "." << std::flush;
          }
          out["runs"].push_back(
              {{"map", path},
               {"map_load_s", load_s},
               {"state_space", kind == planner::StateSpaceKind::kR2 ? "r2" : "reeds_shepp"},
               {"cost", planner::toString(o.cost)},
               {"sampler", planner::toString(o.sampler)},
               {"w_c", w_c},
               {"solved", solved},
               {"median_first_solution_s", median(first_t)},
               {"median_first_solution_iteration", median(first_it)},
               {"median_first_solution_cost", median(first_c)},
               {"median_final_cost", median(final_c)},
               {"median_length_m", median(len)},
               {"median_mod_cost", median(modc)},
               {"median_total_time_s", median(total_t)},
               {"tables_built", table_t.size()},
               {"median_table_build_s", median(table_t)},
               {"queries", search_t.size()},
               {"median_query_search_s", median(search_t)},
               {"median_query_guide_s", median(guide_t)}});
        }
    }
    std::cerr << "\n";
    std::cout << out.dump(2) << std::endl;
  } catch (const std::exception& e) {
    std::cerr << "planner_bench: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
