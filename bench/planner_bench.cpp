// Planner benchmark (issues #6, #15): on the ATC map, per MoD and state space, time to first
// solution and objective cost after a fixed iteration budget (first pair), and for one planner
// answering every pair of configs/atc/plan_pairs.yaml: the cost table's build time (once per time
// window) apart from the per-query search time. A small main printing JSON; one warm-up run, then
// medians over seeds. Usage:
//   planner_bench [--map PATH --map-format F]... [--iterations N] [--seeds K] [--space
//   r2|reeds_shepp|both] [--pairs N]
// Defaults: the authors' full-day CLiFF-map, 3000 iterations, 3 seeds, both spaces, all pairs.
//
// --compare (issue #36): the planners side by side on every pair of configs/atc/plan_pairs.yaml
// and plan_pairs_holdout.yaml, per map, with the shipped configs/atc/plan.yaml otherwise: per
// planner the median and 90th-percentile query time (everything but the cost table, which is
// built once per time window before the queries and reported as cost_table_s), each pair's
// FlowObjective total_cost relative to RRT* at 20 000 iterations (the reference, kept in
// --reference-cache so that it runs once), and on the holdout pairs the against-flow checks
// against the same planner's shortest path (w_c = 0). Usage:
//   planner_bench --compare [--map PATH --map-format F]... [--repeats R]
//   [--reference-cache FILE] [--no-reference-runs] [--planners a,b,...] [--bit-time S]
// (--no-reference-runs: pairs without a cached reference get cost_vs_rrtstar20000 = -1)

#include <ompl/util/Console.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "BenchUtil.hpp"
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
using bench::quantile;
double median(std::vector<double> v) {
  if (v.empty()) return -1.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double mean(const std::vector<double>& v) {
  if (v.empty()) return -1.0;
  double s = 0.0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

std::string firstLine(const std::string& path, const std::string& key) {
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line))
    if (line.rfind(key, 0) == 0) {
      const auto c = line.find(':');
      return c == std::string::npos ? line : line.substr(c + 2);
    }
  return "";
}

struct Variant {
  std::string name;
  planner::PlannerOptions options;
  int repeats;    // timed runs per pair (deterministic planners: same path each time)
  bool shortest;  // also plan w_c = 0 with it (the against-flow checks)
};

int runCompare(const std::vector<std::pair<std::string, std::string>>& maps, int repeats,
               const std::string& cache_path, const std::string& only, double bit_time_s,
               bool reference_runs) {
  const std::string src = LHMP_SOURCE_DIR;
  const auto occ = occupancy::OccupancyMap::load(src + "/configs/atc/map.yaml");
  const planner::PlannerOptions shipped =
      planner::loadPlannerOptions(src + "/configs/atc/plan.yaml");
  auto pairs = planner::loadPlanPairs(src + "/configs/atc/plan_pairs.yaml");
  const std::size_t n_tuning = pairs.size();
  for (auto& p : planner::loadPlanPairs(src + "/configs/atc/plan_pairs_holdout.yaml"))
    pairs.push_back(p);

  const auto rrt = [&](unsigned iterations) {
    planner::PlannerOptions o = shipped;
    o.planner = planner::PlannerKind::kRrtStar;
    o.sampler = planner::SamplerKind::kGuidePath;
    o.iterations = iterations;
    o.time_limit_s = 0.0;
    return o;
  };
  std::vector<Variant> variants;
  {
    planner::PlannerOptions o = shipped;
    o.planner = planner::PlannerKind::kAstarRefine;
    variants.push_back({"astar_refine", o, repeats, true});
    o.refine_rounds = 0;
    variants.push_back({"astar_dp_only", o, repeats, true});
    for (auto kind : {planner::PlannerKind::kBitStar, planner::PlannerKind::kAbitStar}) {
      planner::PlannerOptions b = shipped;
      b.planner = kind;
      b.iterations = 0;
      b.time_limit_s = bit_time_s;
      variants.push_back({planner::toString(kind), b, 1, false});
    }
    variants.push_back({"rrtstar_5000", rrt(5000), 1, false});
  }
  if (!only.empty()) {
    std::vector<Variant> kept;
    for (auto& v : variants)
      if (("," + only + ",").find("," + v.name + ",") != std::string::npos) kept.push_back(v);
    variants = kept;
  }
  nlohmann::json cache = nlohmann::json::object();
  if (!cache_path.empty() && std::filesystem::exists(cache_path)) {
    std::ifstream in(cache_path);
    cache = nlohmann::json::parse(in);
  }
  std::ifstream loadavg("/proc/loadavg");
  std::string load_start;
  std::getline(loadavg, load_start);
  nlohmann::json out = {{"benchmark", "planner_bench --compare"},
                        {"machine",
                         {{"cpu", firstLine("/proc/cpuinfo", "model name")},
                          {"hardware_threads", std::thread::hardware_concurrency()},
                          {"loadavg_start", load_start}}},
                        {"pairs", nlohmann::json::array()},
                        {"reference", "rrtstar, sampler guide_path, 20000 iterations, seed 42"},
                        {"maps", nlohmann::json::array()}};
  for (std::size_t i = 0; i < pairs.size(); ++i)
    out["pairs"].push_back({{"name", pairs[i].name}, {"holdout", i >= n_tuning}});

  for (const auto& [path, format] : maps) {
    const auto mod = io::loadMap(path, format);
    nlohmann::json mj = {{"map", path}, {"planners", nlohmann::json::array()}};
    // The reference: RRT* at 20 000 iterations, once per map and pair (cached).
    std::vector<double> ref(pairs.size(), -1.0);
    {
      const std::string key = path + "|rrtstar|20000|seed" + std::to_string(shipped.seed);
      const planner::FlowPlanner fp(occ, mod, rrt(20000));
      for (std::size_t i = 0; i < pairs.size(); ++i) {
        if (cache.contains(key) && cache[key].contains(pairs[i].name)) {
          ref[i] = cache[key][pairs[i].name]["total_cost"].get<double>();
          continue;
        }
        if (!reference_runs) continue;
        std::cerr << "reference " << pairs[i].name << " ..." << std::flush;
        const auto r = fp.plan(pairs[i].request);
        ref[i] = r.solved ? r.total_cost : -1.0;
        cache[key][pairs[i].name] = {{"total_cost", ref[i]},
                                     {"length_m", r.length_m},
                                     {"against_flow_fraction", r.against_flow_fraction},
                                     {"query_s", r.time_s - r.cost_grid_s}};
        std::cerr << " " << r.time_s << " s\n";
        if (!cache_path.empty()) {
          std::ofstream o(cache_path + ".tmp");
          o << cache.dump(2) << "\n";
          o.close();
          std::filesystem::rename(cache_path + ".tmp", cache_path);
        }
      }
      mj["reference_total_cost"] = ref;
      const std::string key_s = key;
      std::vector<double> ref_t;
      for (const auto& p : pairs)
        if (cache.contains(key_s) && cache[key_s].contains(p.name))
          ref_t.push_back(cache[key_s][p.name]["query_s"].get<double>());
      mj["reference_pairs"] = ref_t.size();
      mj["reference_median_query_s"] = median(ref_t);
    }
    for (const auto& v : variants) {
      std::cerr << v.name << " ..." << std::flush;
      const planner::FlowPlanner fp(occ, mod, v.options);
      // Tables of every time window first: queries then exclude them.
      std::vector<double> table_s;
      for (const auto& p : pairs) {
        double b = 0.0;
        fp.costTable(p.request.time_s, p.request.start.x_m, p.request.start.y_m, &b);
        if (b > 0.0) table_s.push_back(b);
      }
      {  // warm-up
        planner::PlannerOptions w = v.options;
        if (w.planner == planner::PlannerKind::kRrtStar) w.iterations = 200;
        planner::FlowPlanner(occ, mod, w).plan(pairs.front().request);
      }
      std::vector<double> query_s, ratio, ratio_holdout;
      int solved_n = 0;
      nlohmann::json per_pair = nlohmann::json::array();
      std::vector<double> reduction, length_ratio;
      int lower = 0, holdout_n = 0;
      for (std::size_t i = 0; i < pairs.size(); ++i) {
        planner::PlanResult r;
        std::vector<double> ts;
        for (int k = 0; k < v.repeats; ++k) {
          r = fp.plan(pairs[i].request);
          ts.push_back(r.time_s - r.cost_grid_s);
          query_s.push_back(ts.back());
        }
        solved_n += r.solved;
        const double rel = r.solved && ref[i] > 0.0 ? r.total_cost / ref[i] : -1.0;
        if (rel > 0.0) ratio.push_back(rel);
        if (rel > 0.0 && i >= n_tuning) ratio_holdout.push_back(rel);
        nlohmann::json e = {{"name", pairs[i].name},
                            {"solved", r.solved},
                            {"median_query_s", median(ts)},
                            {"total_cost", r.total_cost},
                            {"cost_vs_rrtstar20000", rel},
                            {"length_m", r.length_m},
                            {"against_flow_fraction", r.against_flow_fraction}};
        if (v.shortest) {
          planner::PlanRequest q = pairs[i].request;
          q.w_c = 0.0;
          const auto s = fp.plan(q);
          e["shortest_against_flow_fraction"] = s.against_flow_fraction;
          e["shortest_length_m"] = s.length_m;
          if (i >= n_tuning && s.solved && r.solved) {
            ++holdout_n;
            if (r.against_flow_fraction < s.against_flow_fraction) ++lower;
            if (s.against_flow_fraction > 0.0)
              reduction.push_back(1.0 - r.against_flow_fraction / s.against_flow_fraction);
            length_ratio.push_back(r.length_m / s.length_m);
          }
        }
        per_pair.push_back(e);
        std::cerr << "." << std::flush;
      }
      std::cerr << "\n";
      nlohmann::json pj = {{"planner", v.name},
                           {"config", planner::toYaml(v.options)},
                           {"cost_table_s", median(table_s)},
                           {"tables_built", table_s.size()},
                           {"queries", query_s.size()},
                           {"median_query_s", median(query_s)},
                           {"p90_query_s", quantile(query_s, 0.9)},
                           {"mean_cost_vs_rrtstar20000", mean(ratio)},
                           {"max_cost_vs_rrtstar20000",
                            ratio.empty() ? -1.0 : *std::max_element(ratio.begin(), ratio.end())},
                           {"mean_cost_vs_rrtstar20000_holdout", mean(ratio_holdout)},
                           {"solved", solved_n},
                           {"pairs_with_reference", ratio.size()},
                           {"per_pair", per_pair}};
      if (v.shortest) {
        pj["holdout_against_flow_lower"] = std::to_string(lower) + "/" + std::to_string(holdout_n);
        pj["holdout_mean_reduction"] = mean(reduction);
        pj["holdout_mean_length_ratio"] = mean(length_ratio);
      }
      mj["planners"].push_back(pj);
    }
    // Speed-up of each planner against rrtstar_5000 in this run.
    double rrt_median = -1.0;
    for (const auto& pj : mj["planners"])
      if (pj["planner"] == "rrtstar_5000") rrt_median = pj["median_query_s"].get<double>();
    if (rrt_median > 0.0)
      for (auto& pj : mj["planners"])
        pj["speedup_vs_rrtstar_5000"] = rrt_median / pj["median_query_s"].get<double>();
    out["maps"].push_back(mj);
  }
  std::ifstream loadavg2("/proc/loadavg");
  std::string load_end;
  std::getline(loadavg2, load_end);
  out["machine"]["loadavg_end"] = load_end;
  std::cout << out.dump(2) << std::endl;
  return 0;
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
    bool compare = false;
    int repeats = 3;
    std::string cache_path, only;
    double bit_time_s = 0.25;
    bool reference_runs = true;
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
      else if (a == "--compare")
        compare = true;
      else if (a == "--repeats")
        repeats = std::stoi(next());
      else if (a == "--reference-cache")
        cache_path = next();
      else if (a == "--planners")
        only = next();
      else if (a == "--no-reference-runs")
        reference_runs = false;
      else if (a == "--bit-time")
        bit_time_s = std::stod(next());
      else
        throw InvalidArgument("unknown argument " + a);
    }
    if (maps.empty())
      maps.push_back(
          {io::dataDir() + "/atc/mods/cliff_map_20121024_full_day.csv", "cliff-matlab-csv"});
    if (compare) return runCompare(maps, repeats, cache_path, only, bit_time_s, reference_runs);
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
