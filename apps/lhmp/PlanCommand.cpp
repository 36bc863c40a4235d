// lhmp plan: flow-aware path planning on an occupancy map with a map of dynamics (issue #6,
// docs/planner.md). One query (--start/--goal) or a pairs file (--pairs) with an
// optional plain-shortest-path baseline (--baseline-w-c 0) drawn side by side.

#include <ompl/util/Console.h>

#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "Commands.hpp"
#include "CommonOptions.hpp"
#include "Progress.hpp"
#include "lhmp/io/TextFile.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/occupancy/OccupancyMap.hpp"
#include "lhmp/planner/Planner.hpp"
#include "lhmp/viz/PlanFigure.hpp"

namespace lhmp::app {
namespace {

namespace fs = std::filesystem;

struct PlanArgs {
  MapArgs map;
  std::string occupancy_path;
  std::vector<double> start, goal;
  std::optional<double> time_s;
  std::string config_path;
  std::string json_path, csv_path, png_path;
  std::string pairs_path, out_dir;
  std::optional<double> w_c, baseline_w_c;
  std::optional<std::uint32_t> seed;
  std::optional<unsigned> iterations;
  std::optional<int> threads;
  double png_px_per_m = 10.0;
  double png_arrow_spacing_m = 2.0;
  bool verbose = false;
};

planner::Pose2 poseArg(const std::vector<double>& v, const char* name) {
  if (v.size() != 2 && v.size() != 3)
    throw InvalidArgument(std::string("--") + name + " takes X Y [YAW]");
  return {v[0], v[1], v.size() == 3 ? v[2] : 0.0};
}

nlohmann::json resultJson(const planner::PlanResult& r) {
  // The keys of issue #6, then those of issue #15.
  return {{"solved", r.solved},
          {"length_m", r.length_m},
          {"mod_cost", r.mod_cost},
          {"total_cost", r.total_cost},
          {"against_flow_fraction", r.against_flow_fraction},
          {"time_s", r.time_s},
          {"iterations", r.iterations},
          {"mod_cost_timed", r.mod_cost_timed},
          {"against_flow_fraction_weighted", r.against_flow_fraction_weighted},
          {"cost_table_s", r.cost_grid_s},
          {"guide_s", r.guide_s},
          {"search_s", r.search_s}};
}

std::string pathCsv(const planner::PlanResult& r) {
  std::ostringstream os;
  os << "x_m,y_m,yaw_rad\n";
  for (const auto& p : r.path)
    os << io::formatDouble(p.x_m) << "," << io::formatDouble(p.y_m) << ","
       << io::formatDouble(p.yaw_rad) << "\n";
  return os.str();
}

std::vector<viz::PathPiece> pieces(const planner::PlanResult& r) {
  std::vector<viz::PathPiece> out;
  out.reserve(r.pieces.size());
  for (const auto& p : r.pieces) out.push_back({p.x0, p.y0, p.x1, p.y1, p.against});
  if (out.empty())  // no map of dynamics: the path states, "no information"
    for (std::size_t i = 0; i + 1 < r.path.size(); ++i)
      out.push_back({r.path[i].x_m, r.path[i].y_m, r.path[i + 1].x_m, r.path[i + 1].y_m, -1});
  return out;
}

void drawPng(const std::string& path, const occupancy::OccupancyMap& occ,
             const planner::FlowPlanner& fp, const planner::PlanRequest& req,
             std::vector<viz::PlanFigurePath> paths, const std::string& title, const PlanArgs& a) {
  viz::PlanFigure f;
  f.occupancy = &occ;
  f.map = fp.flowCost() ? &fp.flowCost()->map() : nullptr;
  f.time_s = req.time_s;
  f.paths = std::move(paths);
  f.start_x_m = req.start.x_m, f.start_y_m = req.start.y_m;
  f.goal_x_m = req.goal.x_m, f.goal_y_m = req.goal.y_m;
  f.title = title;
  f.px_per_m = a.png_px_per_m;
  f.arrow_spacing_m = a.png_arrow_spacing_m;
  viz::drawPlanFigure(f, path);
}

std::string label(const planner::PlannerOptions& o) {
  std::ostringstream os;
  os << planner::toString(o.cost) << " w_c=" << o.effectiveWc();
  return os.str();
}

void runPlan(const PlanArgs& a) {
  if (!a.verbose) ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
  planner::PlannerOptions opt = planner::loadPlannerOptions(a.config_path);
  if (a.w_c) opt.w_c = *a.w_c;
  if (a.seed) opt.seed = *a.seed;
  if (a.iterations) opt.iterations = *a.iterations;
  if (a.threads) opt.threads = *a.threads;
  opt.validate();
  const auto occ = occupancy::OccupancyMap::load(a.occupancy_path);
  const auto mod = a.map.load();
  const planner::FlowPlanner fp(occ, mod, opt);
  const std::string effective =
      planner::toYaml(opt) + "# map: " + a.map.path + "\n# occupancy: " + a.occupancy_path + "\n";

  if (!a.pairs_path.empty()) {
    if (a.out_dir.empty()) throw InvalidArgument("--pairs needs --out-dir");
    if (!a.start.empty() || !a.goal.empty())
      throw InvalidArgument("--pairs and --start/--goal are exclusive");
    fs::create_directories(a.out_dir);
    const auto pairs = planner::loadPlanPairs(a.pairs_path);
    nlohmann::json summary = {{"config", a.config_path}, {"map", a.map.path}, {"pairs", {}}};
    for (std::size_t i = 0; i < pairs.size(); ++i) {
      const auto& p = pairs[i];
      info() << "[" << i + 1 << "/" << pairs.size() << "] " << p.name << " ..." << std::flush;
      const planner::PlanResult r = fp.plan(p.request);  // one planner: tables kept per time
      nlohmann::json entry = {
          {"name", p.name},
          {"start", {p.request.start.x_m, p.request.start.y_m, p.request.start.yaw_rad}},
          {"goal", {p.request.goal.x_m, p.request.goal.y_m, p.request.goal.yaw_rad}},
          {"time", p.request.time_s},
          {"aware", resultJson(r)}};
      entry["aware"]["all_states_free"] = r.all_states_free;
      entry["aware"]["guide_length_m"] = r.guide_length_m;
      entry["aware"]["cost_curve"] = r.cost_curve;  // [[iteration, best cost], ...]
      io::writeFileAtomically((fs::path(a.out_dir) / (p.name + "_aware.csv")).string(), pathCsv(r));
      std::vector<viz::PlanFigurePath> drawn;
      planner::PlanResult b;
      if (a.baseline_w_c) {
        planner::PlanRequest breq = p.request;
        breq.w_c = *a.baseline_w_c;
        b = fp.plan(breq);
        entry["baseline"] = resultJson(b);
        entry["baseline"]["all_states_free"] = b.all_states_free;
        io::writeFileAtomically((fs::path(a.out_dir) / (p.name + "_baseline.csv")).string(),
                                pathCsv(b));
        drawn.push_back(
            viz::shortestPathStyle("baseline w_c=" + io::formatDouble(*a.baseline_w_c), pieces(b)));
      }
      drawn.push_back(viz::awarePathStyle("aware " + label(opt), pieces(r)));
      drawPng((fs::path(a.out_dir) / (p.name + ".png")).string(), occ, fp, p.request, drawn,
              p.name + ": t=" + io::formatDouble(p.request.time_s), a);
      info() << " aware " << (r.solved ? "solved" : "NOT solved") << " " << std::setprecision(4)
             << r.length_m << " m, mod " << r.mod_cost << ", against " << r.against_flow_fraction;
      if (a.baseline_w_c)
        info() << " | baseline " << b.length_m << " m, mod " << b.mod_cost << ", against "
               << b.against_flow_fraction;
      info() << " (" << r.time_s + b.time_s << " s)\n";
      summary["pairs"].push_back(entry);
    }
    writeJson((fs::path(a.out_dir) / "summary.json").string(), summary.dump(2));
    io::writeFileAtomically((fs::path(a.out_dir) / "plan.effective.yaml").string(), effective);
    return;
  }

  if (a.start.empty() || a.goal.empty()) throw InvalidArgument("--start and --goal are required");
  if (a.json_path.empty()) throw InvalidArgument("--json is required");
  planner::PlanRequest req;
  req.start = poseArg(a.start, "start");
  req.goal = poseArg(a.goal, "goal");
  req.time_s = a.time_s.value_or(0.0);
  const planner::PlanResult r = fp.plan(req);
  writeJson(a.json_path, resultJson(r).dump(2));
  const fs::path jp(a.json_path);
  io::writeFileAtomically((jp.parent_path() / (jp.stem().string() + ".effective.yaml")).string(),
                          effective);
  if (!a.csv_path.empty()) io::writeFileAtomically(a.csv_path, pathCsv(r));
  if (!a.png_path.empty())
    drawPng(a.png_path, occ, fp, req, {viz::awarePathStyle(label(opt), pieces(r))},
            "lhmp plan: t=" + io::formatDouble(req.time_s), a);
  std::cerr << (r.solved ? "solved" : "not solved (" + r.status + ")") << ": " << r.length_m
            << " m, mod_cost " << r.mod_cost << ", against_flow_fraction "
            << r.against_flow_fraction << ", " << r.iterations << " iterations in " << r.time_s
            << " s\n";
}

}  // namespace

void addPlanCommand(CLI::App& app) {
  auto a = std::make_shared<PlanArgs>();
  auto* cmd = app.add_subcommand(
      "plan",
      "Flow-aware path planning (RRT* with a MoD cost) on an occupancy map.\n"
      "Example:\n  lhmp plan --map $LHMP_DATA_DIR/atc/mods/cliff_map_20121024_full_day.csv "
      "--map-format cliff-matlab-csv --occupancy configs/atc/map.yaml --start -23 1 0 --goal 41 "
      "-17 0 --time 1351065600 --config configs/atc/plan.yaml --json out/plan.json --png "
      "out/plan.png");
  a->map.add(*cmd, true);
  cmd->add_option("--occupancy", a->occupancy_path, "Occupancy map (ROS map_server YAML)")
      ->required();
  addChecked(*cmd, "--start", a->start, "Start X Y [YAW] (m, m, rad)", Rule::finite())
      ->expected(2, 3);
  addChecked(*cmd, "--goal", a->goal, "Goal X Y [YAW] (m, m, rad)", Rule::finite())->expected(2, 3);
  addChecked(*cmd, "--time", a->time_s,
             "Time T in the map's time base (epoch s for ATC, e.g. 1351065600 = 17:00 JST)",
             Rule::finite());
  cmd->add_option("--config", a->config_path, "Planner YAML (configs/atc/plan.yaml)")->required();
  cmd->add_option("--json", a->json_path, "Result JSON");
  cmd->add_option("--csv", a->csv_path, "Path states CSV (x_m, y_m, yaw_rad)");
  cmd->add_option("--png", a->png_path, "Picture: path over the occupancy map and the flow field");
  cmd->add_option("--pairs", a->pairs_path,
                  "Plan every pair of a pairs YAML (configs/atc/plan_pairs.yaml)");
  cmd->add_option("--out-dir", a->out_dir, "Output folder for --pairs");
  addChecked(*cmd, "--baseline-w-c", a->baseline_w_c,
             "With --pairs: also plan with this w_c (0 = plain shortest path) and draw both",
             Rule::nonNegative());
  addChecked(*cmd, "--w-c", a->w_c, "Override the config's w_c", Rule::nonNegative());
  addChecked(*cmd, "--seed", a->seed, "Override the config's seed", Rule::nonNegative());
  addChecked(*cmd, "--iterations", a->iterations, "Override the config's iterations",
             Rule::atLeast(1));
  addChecked(*cmd, "--threads", a->threads, "Threads for the cost table (0 = all cores)",
             Rule::nonNegative().because("0 = all cores"));
  addChecked(*cmd, "--png-px-per-m", a->png_px_per_m, "PNG scale (default 10)", Rule::positive());
  addChecked(*cmd, "--png-arrow-spacing", a->png_arrow_spacing_m, "Flow arrow spacing [m] (2)",
             Rule::positive());
  cmd->add_flag("--verbose", a->verbose, "Show OMPL's progress messages");
  cmd->callback([a] { runPlan(*a); });
}

}  // namespace lhmp::app
