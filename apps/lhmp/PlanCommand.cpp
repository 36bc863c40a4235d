// lhmp plan: flow-aware path planning on an occupancy map with a map of dynamics (issue #6,
// docs/planner.md). One query (--start/--goal) or a pairs file (--pairs) with an
// optional plain-shortest-path baseline (--baseline-w-c 0) drawn side by side. With --people
// (issue #36) the people present at T are predicted by the MoD predictor and their rollout density
// becomes the planner's space-time cost (lhmp::people, docs/planner.md "People").

#include <ompl/util/Console.h>

#include <algorithm>
#include <chrono>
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
#include "lhmp/io/DataReaders.hpp"
#include "lhmp/io/TextFile.hpp"
#include "lhmp/mod/Angles.hpp"
#include "lhmp/mod/AtomicFile.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/Format.hpp"
#include "lhmp/mod/Validate.hpp"
#include "lhmp/occupancy/OccupancyMap.hpp"
#include "lhmp/people/People.hpp"
#include "lhmp/planner/Planner.hpp"
#include "lhmp/predictor/OptionRules.hpp"
#include "lhmp/predictor/PredictorConfig.hpp"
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
  std::string png_compare_path, png_compare_label;
  std::string pairs_path, out_dir;
  std::optional<double> w_c, baseline_w_c;
  std::optional<std::uint32_t> seed;
  std::optional<unsigned> iterations;
  std::optional<int> threads;
  std::vector<std::string> people_files;
  std::string people_format = "atc";
  std::string people_persons = "all";
  std::string predictor_config;  // empty: the default, kDefaultPredictorConfig
  double png_px_per_m = 10.0;
  double png_arrow_spacing_m = 2.0;
  bool verbose = false;
  bool no_png = false;
  bool people_risk = false;
};

constexpr const char* kDefaultPredictorConfig = "configs/atc/lhmp.yaml";
// At most this many flow arrows in a picture (~1e6 map queries; 1e-3 m over 20 × 16 m took 47 s).
constexpr double kMaxArrows = 1e6;

#ifndef LHMP_SOURCE_DIR
#define LHMP_SOURCE_DIR ""
#endif

// --predictor-config, or its default: configs/atc/lhmp.yaml in the current folder, else in the
// source tree this binary was built from (configs/ is not installed). Throws IoError naming the
// flag when the file is missing.
std::string predictorConfig(const std::string& given) {
  if (!given.empty()) {
    if (!fs::is_regular_file(given))
      throw IoError(validate::message("--predictor-config", validate::show(given),
                                      "no such file (the predictor config of --people)"));
    return given;
  }
  std::vector<fs::path> tried{kDefaultPredictorConfig};
  if (*LHMP_SOURCE_DIR) tried.push_back(fs::path(LHMP_SOURCE_DIR) / kDefaultPredictorConfig);
  std::string names;
  for (const auto& c : tried) {
    if (fs::is_regular_file(c)) return c.string();
    names += (names.empty() ? "" : ", ") + c.string();
  }
  throw IoError(std::string("--people without --predictor-config reads the default ") +
                kDefaultPredictorConfig + ", which is not there (tried " + names +
                "); give --predictor-config");
}

// Three significant digits, rounded up: the smallest value a message states must pass its rule.
double upTo3Digits(double v) {
  if (!(std::isfinite(v) && v > 0.0)) return v;
  const int e = static_cast<int>(std::floor(std::log10(v))) - 2;
  const double p = std::pow(10.0, std::abs(e));
  return e < 0 ? std::ceil(v * p - 1e-9) / p : std::ceil(v / p - 1e-9) * p;
}

// The flag combinations and outputs of one run, refused before anything is read.
void checkFlags(const PlanArgs& a) {
  const bool pairs = !a.pairs_path.empty();
  if (!pairs) {
    if (a.baseline_w_c)
      throw InvalidArgument(
          "--baseline-w-c plans a second path for every pair of --pairs; a single query has none "
          "(plan it apart with --w-c and draw it with --png-compare)");
    if (!a.out_dir.empty())
      throw InvalidArgument(
          "--out-dir is the output folder of --pairs; a single query writes "
          "--json (and --csv, --png)");
    if (a.no_png) throw InvalidArgument("--no-png is for --pairs; a single query draws only --png");
  }
  if (a.people_risk && (!pairs || a.people_files.empty()))
    throw InvalidArgument("--people-risk needs --pairs and --people");
  if (!pairs) return;
  if (a.out_dir.empty()) throw InvalidArgument("--pairs needs --out-dir");
  if (!a.start.empty() || !a.goal.empty())
    throw InvalidArgument("--pairs and --start/--goal are exclusive");
  if (!a.json_path.empty() || !a.csv_path.empty() || !a.png_path.empty())
    throw InvalidArgument(
        "--json, --csv and --png are a single query's outputs; --pairs writes into --out-dir");
  std::error_code ec;
  if (fs::exists(a.out_dir, ec) && !fs::is_directory(a.out_dir, ec))
    throw InvalidArgument(
        validate::message("--out-dir", validate::show(a.out_dir), "is a file, not a directory"));
}

// The flow arrows of a picture over the occupancy map: at most kMaxArrows.
void checkArrowSpacing(const PlanArgs& a, const occupancy::OccupancyMap& occ) {
  const double w = occ.cols() * occ.resolution(), h = occ.rows() * occ.resolution();
  const auto arrows = [&](double s) { return std::ceil(w / s) * std::ceil(h / s); };
  const double s = a.png_arrow_spacing_m;
  if (arrows(s) <= kMaxArrows) return;
  double least = upTo3Digits(std::sqrt(w * h / kMaxArrows));
  while (arrows(least) > kMaxArrows) least = upTo3Digits(least * 1.001);
  std::ostringstream os;
  os << "must be >= " << formatNumber(least) << " on this map (at most 1e6 flow arrows over "
     << occ.source() << ", " << formatNumber(upTo3Digits(w)) << " × "
     << formatNumber(upTo3Digits(h)) << " m; this spacing would draw "
     << formatNumber(upTo3Digits(arrows(s))) << ")";
  throw InvalidArgument(validate::message("--png-arrow-spacing", formatNumber(s), os.str()));
}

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
          {"search_s", r.search_s},
          {"people_cost", r.people_cost}};
}

// The people of --people: their recordings and the predictor, loaded once.
struct PeopleSource {
  std::vector<Trajectory> trajectories;
  std::unique_ptr<predictor::Predictor> predictor;
  int observe_points = 4;
  planner::PeopleOptions options;
  std::uint64_t seed = 42;
};

struct PeopleAt {
  people::PeopleAtTime present;
  people::PeoplePrediction prediction;
};

PeopleAt peopleAt(const PeopleSource& src, double t) {
  PeopleAt out;
  out.present = people::peopleAt(src.trajectories, t, src.observe_points);
  if (out.present.observed.empty() && !src.trajectories.empty()) {
    // A --time outside the recording planned as if nobody were there without a word.
    double t0 = INFINITY, t1 = -INFINITY;
    for (const auto& tr : src.trajectories)
      if (!tr.points.empty())
        t0 = std::min(t0, tr.points.front().t_s), t1 = std::max(t1, tr.points.back().t_s);
    if (t < t0 || t > t1)
      info() << "plan: note: --time " << io::formatDouble(t)
             << " is outside the --people recording (" << io::formatDouble(t0) << " to "
             << io::formatDouble(t1) << " s): nobody is observed, the path is the one without "
             << "people\n";
  }
  out.prediction = people::predictPeople(*src.predictor, out.present.observed, t, src.options,
                                         src.observe_points, src.seed);
  return out;
}

nlohmann::json peopleJson(const PeopleAt& p) {
  nlohmann::json ids = nlohmann::json::array();
  for (const auto& tr : p.present.observed) ids.push_back(tr.person_id);
  return {{"present", p.present.observed.size()},
          {"person_ids", ids},
          {"predict_s", p.prediction.predict_s}};
}

// What the prediction said about a path (the replay's diagnosis, docs/results/planner.md): the
// path traversed at v_max from T every 0.5 s (by arc length along its states); per step [t − T,
// P at the robot]; per person present, the largest share of their rollouts within 1.0 m of the
// robot at the same time and when [s after T] ("max_share_1m", "at_s").
nlohmann::json peopleRisk(const PeopleAt& p, const planner::PlanResult& r, double t0, double v) {
  nlohmann::json profile = nlohmann::json::array(), persons = nlohmann::json::array();
  const auto& field = p.prediction.field;
  const auto& path = r.path;
  if (path.empty() || !field || !(v > 0.0)) return {{"profile", profile}, {"persons", persons}};
  std::vector<double> cum(path.size(), 0.0);
  for (std::size_t i = 1; i < path.size(); ++i)
    cum[i] = cum[i - 1] + std::hypot(path[i].x_m - path[i - 1].x_m, path[i].y_m - path[i - 1].y_m);
  const double duration = cum.back() / v;
  std::vector<double> best(p.prediction.predictions.size(), 0.0), at(best.size(), 0.0);
  std::size_t j = 0;
  for (int k = 0;; ++k) {
    const double dt = std::min(duration, 0.5 * k), s = dt * v;
    while (j + 2 < cum.size() && cum[j + 1] < s) ++j;
    const std::size_t j1 = std::min(j + 1, path.size() - 1);
    const double seg = cum[j1] - cum[j],
                 f = seg > 0.0 ? std::clamp((s - cum[j]) / seg, 0.0, 1.0) : 0.0;
    const double x = path[j].x_m + f * (path[j1].x_m - path[j].x_m);
    const double y = path[j].y_m + f * (path[j1].y_m - path[j].y_m);
    const double t = t0 + dt;
    profile.push_back({std::round(dt * 10.0) / 10.0, field->cost(x, y, t)});
    std::size_t track = 0;
    for (std::size_t i = 0; i < best.size(); ++i) {
      const std::size_t n = p.prediction.predictions[i].rollouts.size();
      int near = 0;
      for (std::size_t q = 0; q < n; ++q, ++track) {
        double px, py;
        if (field->position(track, t, px, py) && std::hypot(px - x, py - y) < 1.0) ++near;
      }
      const double share = n ? static_cast<double>(near) / static_cast<double>(n) : 0.0;
      if (share > best[i]) best[i] = share, at[i] = dt;
    }
    if (dt >= duration) break;
  }
  for (std::size_t i = 0; i < best.size(); ++i)
    persons.push_back({{"max_share_1m", best[i]}, {"at_s", at[i]}});
  return {{"profile", profile}, {"persons", persons}};
}

std::vector<viz::PersonFan> fans(const PeopleAt& p) {
  std::vector<viz::PersonFan> out;
  for (std::size_t i = 0; i < p.present.observed.size(); ++i) {
    viz::PersonFan f;
    for (const auto& q : p.present.observed[i].points) f.observed.push_back({q.x_m, q.y_m});
    if (!f.observed.empty()) f.actual.push_back(f.observed.back());
    for (const auto& q : p.present.future[i].points) f.actual.push_back({q.x_m, q.y_m});
    if (f.actual.size() < 2) f.actual.clear();
    if (i < p.prediction.predictions.size()) {
      const auto& pr = p.prediction.predictions[i];
      for (const auto& r : pr.rollouts) {
        std::vector<cv::Point2d> line{{pr.start.x_m, pr.start.y_m}};
        for (const auto& q : r.points) line.push_back({q.x_m, q.y_m});
        f.rollouts.push_back(std::move(line));
      }
    }
    out.push_back(std::move(f));
  }
  return out;
}

// Ticks every `every_s` seconds of robot time along the path at v_max.
std::vector<viz::TimeTick> ticks(const planner::PlanResult& r, double v_max, double every_s) {
  std::vector<viz::TimeTick> out;
  double arc = 0.0, next = every_s;
  for (std::size_t i = 1; i < r.path.size(); ++i) {
    const double len =
        std::hypot(r.path[i].x_m - r.path[i - 1].x_m, r.path[i].y_m - r.path[i - 1].y_m);
    arc += len;
    while (arc / v_max >= next) {
      out.push_back({r.path[i].x_m, r.path[i].y_m, next});
      next += every_s;
    }
  }
  return out;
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

// The path of a --png-compare file (lhmp plan --csv: a header naming x_m and y_m, one state a
// row), cut into pieces between consecutive states, each flagged against / along the flow at the
// query time as the planner flags its own (the dominant heading at the piece's end).
std::vector<viz::PathPiece> comparedPieces(const std::string& path, const planner::FlowPlanner& fp,
                                           double time_s) {
  io::LineReader r(path);
  std::string line;
  if (!r.next(line)) throw ParseError(path + ": empty (an lhmp plan --csv file expected)");
  const auto header = io::splitFields(line, ",");
  int cx = -1, cy = -1;
  for (std::size_t k = 0; k < header.size(); ++k) {
    if (header[k] == "x_m") cx = static_cast<int>(k);
    if (header[k] == "y_m") cy = static_cast<int>(k);
  }
  if (cx < 0 || cy < 0)
    throw ParseError(io::where(path, 1) + "the header names no x_m and y_m columns (lhmp plan " +
                     "--csv writes x_m,y_m,yaw_rad)");
  std::vector<cv::Point2d> pts;
  while (r.next(line)) {
    if (line.empty()) continue;
    const auto f = io::splitFields(line, ",");
    if (f.size() <= static_cast<std::size_t>(std::max(cx, cy)))
      throw ParseError(io::where(path, r.lineNumber()) + std::to_string(f.size()) +
                       " fields; the header has " + std::to_string(header.size()));
    pts.emplace_back(io::parseFiniteDouble(f[cx], path, r.lineNumber(), cx + 1, "x_m"),
                     io::parseFiniteDouble(f[cy], path, r.lineNumber(), cy + 1, "y_m"));
  }
  if (pts.size() < 2) throw ParseError(path + ": fewer than two path states");
  std::vector<viz::PathPiece> out;
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
    const cv::Point2d a = pts[i], b = pts[i + 1];
    int against = -1;
    if (fp.flowCost() && (b.x != a.x || b.y != a.y)) {
      const auto dom = fp.flowCost()->dominantHeading(b.x, b.y, time_s);
      if (dom) against = std::abs(wrapToPi(std::atan2(b.y - a.y, b.x - a.x) - *dom)) > 0.5 * kPi;
    }
    out.push_back({a.x, a.y, b.x, b.y, against});
  }
  return out;
}

void drawPng(const std::string& path, const occupancy::OccupancyMap& occ,
             const planner::FlowPlanner& fp, const planner::PlanRequest& req,
             std::vector<viz::PlanFigurePath> paths, const std::string& title, const PlanArgs& a,
             const PeopleAt* people = nullptr, const planner::PlanResult* timed = nullptr) {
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
  if (people)
    viz::drawPeoplePlanFigure(
        f, fans(*people),
        timed ? ticks(*timed, fp.options().v_max_mps, 10.0) : std::vector<viz::TimeTick>{}, path);
  else
    viz::drawPlanFigure(f, path);
}

std::string label(const planner::PlannerOptions& o) {
  std::ostringstream os;
  os << planner::toString(o.cost) << " w_c=" << o.effectiveWc();
  return os.str();
}

void runPlan(const PlanArgs& a) {
  checkFlags(a);
  if (!a.png_compare_path.empty() || !a.png_compare_label.empty()) {
    if (!a.pairs_path.empty())
      throw InvalidArgument(
          "--png-compare draws into a single query's --png; with --pairs, --baseline-w-c plans "
          "and draws a second path");
    if (a.png_compare_path.empty())
      throw InvalidArgument("--png-compare-label needs --png-compare (the path it labels)");
    if (a.png_path.empty()) throw InvalidArgument("--png-compare draws into --png; give --png");
  }
  if (!a.verbose) ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
  planner::PlannerOptions opt = planner::loadPlannerOptions(a.config_path);
  if (a.w_c) opt.w_c = *a.w_c;
  if (a.seed) opt.seed = *a.seed;
  if (a.iterations) opt.iterations = *a.iterations;
  if (a.threads) opt.threads = *a.threads;
  opt.validate();
  // Cheap, so read before the maps: a bad pairs file fails at once.
  const auto pairs = a.pairs_path.empty() ? std::vector<planner::NamedRequest>{}
                                          : planner::loadPlanPairs(a.pairs_path);
  const auto occ = occupancy::OccupancyMap::load(a.occupancy_path);
  // Inflation rounds to whole cells, so a radius under one cell inflates nothing and a path may
  // cut the corner of a one-cell wall (said, not refused: a point robot is a valid model).
  if (opt.robot_radius_m < occ.resolution())
    std::cerr << "plan: warning: robot_radius_m = " << io::formatDouble(opt.robot_radius_m)
              << " is below the occupancy map's cell of " << io::formatDouble(occ.resolution())
              << " m: walls one cell thick may be cut at their corners; give robot_radius_m of "
                 "at least one cell\n";
  const auto mod = a.map.load();
  const auto fp_owned = [&] {
    try {
      return std::make_unique<planner::FlowPlanner>(occ, mod, opt);
    } catch (const InvalidArgument& e) {
      // A key of the planner config that this map rules out (the grids' sizes): name the config.
      const std::string m = e.what();
      for (const char* key : {"collision_resolution_m = ", "guide_cell_m = ", "cost_cache_m = "})
        if (m.rfind(key, 0) == 0) throw InvalidArgument(a.config_path + ": " + m);
      throw;
    }
  }();
  const planner::FlowPlanner& fp = *fp_owned;
  if (mod && (!a.png_path.empty() || (!a.pairs_path.empty() && !a.no_png)))
    checkArrowSpacing(a, occ);
  if (!a.png_path.empty() || (!a.pairs_path.empty() && !a.no_png)) {
    try {  // before planning, not after it (the picture's size is known from the map alone)
      viz::checkPlanFigureScale(occ, a.png_px_per_m);
    } catch (const InvalidArgument& e) {
      throw InvalidArgument(
          validate::message("--png-px-per-m", formatNumber(a.png_px_per_m),
                            std::string("too large for ") + occ.source() + " (" + e.what() + ")"));
    }
  }
  std::string effective =
      planner::toYaml(opt) + "# map: " + a.map.path + "\n# occupancy: " + a.occupancy_path + "\n";
  std::optional<PeopleSource> people_src;
  if (!a.people_files.empty()) {
    if (!mod) throw InvalidArgument("--people needs --map (the predictor uses the same map)");
    const std::string predictor_path = predictorConfig(a.predictor_config);
    const auto cfg = predictor::loadPredictConfig(predictor_path);
    // people.horizon_s becomes the predictor's horizon_s: refuse it under its own name (the
    // predictor's rule, at most 1e6 steps of its dt_s).
    if (!(opt.people.horizon_s / cfg.predictor.dt_s <= predictor::rules::kMaxSteps))
      throw InvalidArgument(
          a.config_path + ": " +
          validate::message(
              "people.horizon_s", formatNumber(opt.people.horizon_s),
              "must be <= 1e6 steps of predictor.dt_s = " + formatNumber(cfg.predictor.dt_s) +
                  " (--predictor-config " + predictor_path + ")"));
    PeopleSource src;
    src.options = opt.people;
    src.observe_points = cfg.evaluation.observe_points;
    const occupancy::OccupancyMap* raw = &occ;
    src.predictor = std::make_unique<predictor::MoDPredictor>(
        mod, people::makePredictorOptions(cfg.predictor, opt.people),
        [raw](double x, double y) { return raw->isFree(x, y); });
    io::DataOptions dopt;
    dopt.format = io::parseDataFormat(a.people_format);
    dopt.persons = io::parsePersonSelection(a.people_persons);
    src.trajectories = io::loadDataset(a.people_files, dopt).trajectories;
    people_src = std::move(src);
    effective += "# people: " + std::to_string(a.people_files.size()) + " file(s), predictor " +
                 predictor_path + " (k = 20, horizon people.horizon_s)\n";
  } else if (a.people_format != "atc" || a.people_persons != "all") {
    throw InvalidArgument("--data-format and --people-persons are read only with --people");
  }

  if (!a.pairs_path.empty()) {
    std::error_code ec;
    fs::create_directories(a.out_dir, ec);
    if (ec)
      throw IoError(validate::message("--out-dir", validate::show(a.out_dir),
                                      "cannot create the folder: " + ec.message()));
    nlohmann::json summary = {{"config", a.config_path}, {"map", a.map.path}, {"pairs", {}}};
    for (std::size_t i = 0; i < pairs.size(); ++i) {
      const auto& p = pairs[i];
      info() << "[" << i + 1 << "/" << pairs.size() << "] " << p.name << " ..." << std::flush;
      planner::PlanRequest request = p.request;
      if (a.time_s) request.time_s = *a.time_s;  // --time overrides every pair's own time
      std::optional<PeopleAt> present;
      const auto t_people = std::chrono::steady_clock::now();
      if (people_src) {
        present = peopleAt(*people_src, request.time_s);
        request.people = present->prediction.field;
      }
      const planner::PlanResult r = fp.plan(request);  // one planner: tables kept per time
      const double with_people_s =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t_people).count();
      nlohmann::json entry = {
          {"name", p.name},
          {"start", {request.start.x_m, request.start.y_m, request.start.yaw_rad}},
          {"goal", {request.goal.x_m, request.goal.y_m, request.goal.yaw_rad}},
          {"time", request.time_s},
          {"aware", resultJson(r)}};
      if (present) {
        entry["people"] = peopleJson(*present);
        entry["people"]["query_with_prediction_s"] = with_people_s;
        planner::PlanRequest flow_only = request;
        flow_only.people = nullptr;
        const planner::PlanResult f = fp.plan(flow_only);
        entry["flow_only"] = resultJson(f);
        entry["flow_only"]["all_states_free"] = f.all_states_free;
        if (a.people_risk) {
          entry["flow_only"]["people_risk"] =
              peopleRisk(*present, f, request.time_s, opt.v_max_mps);
          entry["aware"]["people_risk"] = peopleRisk(*present, r, request.time_s, opt.v_max_mps);
        }
        io::writeFileAtomically((fs::path(a.out_dir) / (p.name + "_flow_only.csv")).string(),
                                pathCsv(f));
      }
      entry["aware"]["all_states_free"] = r.all_states_free;
      entry["aware"]["guide_length_m"] = r.guide_length_m;
      entry["aware"]["cost_curve"] = r.cost_curve;  // [[iteration, best cost], ...]
      io::writeFileAtomically((fs::path(a.out_dir) / (p.name + "_aware.csv")).string(), pathCsv(r));
      std::vector<viz::PlanFigurePath> drawn;
      planner::PlanResult b;
      if (a.baseline_w_c) {
        planner::PlanRequest breq = request;
        breq.people = nullptr;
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
      if (!a.no_png)
        drawPng((fs::path(a.out_dir) / (p.name + ".png")).string(), occ, fp, request, drawn,
                p.name + ": t=" + io::formatDouble(request.time_s), a,
                present ? &*present : nullptr, &r);
      info() << " aware " << (r.solved ? "solved" : "NOT solved") << " " << std::setprecision(4)
             << r.length_m << " m, mod " << r.mod_cost << ", against " << r.against_flow_fraction;
      if (a.baseline_w_c)
        info() << " | baseline " << b.length_m << " m, mod " << b.mod_cost << ", against "
               << b.against_flow_fraction;
      info() << " (" << r.time_s + b.time_s << " s)\n";
      summary["pairs"].push_back(entry);
    }
    // The summary last: its presence means every pair's files are there.
    io::writeFileAtomically((fs::path(a.out_dir) / "plan.effective.yaml").string(), effective);
    writeJson((fs::path(a.out_dir) / "summary.json").string(), summary);
    return;
  }

  if (a.start.empty() || a.goal.empty()) throw InvalidArgument("--start and --goal are required");
  if (a.json_path.empty()) throw InvalidArgument("--json is required");
  planner::PlanRequest req;
  req.start = poseArg(a.start, "start");
  req.goal = poseArg(a.goal, "goal");
  req.time_s = a.time_s.value_or(0.0);
  if (people_src && !a.time_s) throw InvalidArgument("--people needs --time (the moment T)");
  if (!a.time_s)
    info() << "plan: note: no --time; planning at T = 0 in the map's time base (epoch seconds: "
              "1970-01-01 00:00 UTC), which a map that changes with time answers for that "
              "moment (the JSON's \"time\")\n";
  std::optional<PeopleAt> present;
  const auto t_people = std::chrono::steady_clock::now();
  if (people_src) {
    present = peopleAt(*people_src, req.time_s);
    req.people = present->prediction.field;
  }
  const planner::PlanResult r = fp.plan(req);
  nlohmann::json out = resultJson(r);
  out["time"] = req.time_s;  // T, as a pair's entry of --pairs has it
  if (present) {
    out["people"] = peopleJson(*present);
    out["people"]["query_with_prediction_s"] =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t_people).count();
  }
  OutputBatch outputs;  // the JSON, its effective config, the CSV and the picture: all or none
  writeJson(a.json_path, out);
  const fs::path jp(a.json_path);
  io::writeFileAtomically((jp.parent_path() / (jp.stem().string() + ".effective.yaml")).string(),
                          effective);
  if (!a.csv_path.empty()) io::writeFileAtomically(a.csv_path, pathCsv(r));
  if (!a.png_path.empty()) {
    std::vector<viz::PlanFigurePath> drawn;
    if (!a.png_compare_path.empty())
      drawn.push_back(viz::shortestPathStyle(
          a.png_compare_label.empty()
              ? "compared (" + fs::path(a.png_compare_path).stem().string() + ")"
              : a.png_compare_label,
          comparedPieces(a.png_compare_path, fp, req.time_s)));
    drawn.push_back(viz::awarePathStyle(
        (opt.effectiveWc() > 0.0 && !a.png_compare_path.empty() ? "flow-aware " : "") + label(opt),
        pieces(r)));
    drawPng(a.png_path, occ, fp, req, std::move(drawn),
            "lhmp plan: t=" + io::formatDouble(req.time_s), a, present ? &*present : nullptr, &r);
  }
  outputs.commit();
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
      "Flow-aware path planning with a MoD cost on an occupancy map (planner: astar_refine in "
      "configs/atc/plan.yaml, rrtstar where a config names no planner).\n"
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
             "Time T in the map's time base (epoch s for ATC, e.g. 1351065600 = 17:00 JST); with "
             "--pairs it replaces every pair's own time",
             Rule::finite());
  cmd->add_option("--people", a->people_files,
                  "Recordings of the people around (read like --data of lhmp predict): those "
                  "with evaluation.observe_points points at or before T, the last within 1 s of "
                  "T, are predicted and avoided (docs/planner.md, People)");
  cmd->add_option("--data-format", a->people_format,
                  "Format of --people: atc (default) | sgan | csv");
  cmd->add_option("--people-persons", a->people_persons,
                  "all (default) | train | test: the person split of --people");
  cmd->add_option("--predictor-config", a->predictor_config,
                  "Predictor YAML for --people (default configs/atc/lhmp.yaml in the current "
                  "folder, else in the source tree; k = 20 rollouts, horizon people.horizon_s)");
  cmd->add_option("--config", a->config_path, "Planner YAML (configs/atc/plan.yaml)")->required();
  sidecarOutputs(outputFile(cmd->add_option("--json", a->json_path, "Result JSON")),
                 {{"effective config",
                   [](const std::string& json) {
                     const fs::path jp(json);
                     return (jp.parent_path() / (jp.stem().string() + ".effective.yaml")).string();
                   },
                   ""}});
  outputFile(cmd->add_option("--csv", a->csv_path, "Path states CSV (x_m, y_m, yaw_rad)"));
  outputFile(cmd->add_option("--png", a->png_path,
                             "Picture: path over the occupancy map and the flow field"));
  cmd->add_option("--png-compare", a->png_compare_path,
                  "Also draw this path in the --png picture, thinner and under the planned one, "
                  "coloured along / against the flow at --time like it: an lhmp plan --csv file, "
                  "e.g. the shortest path of a run with w_c: 0 (single queries)");
  cmd->add_option("--png-compare-label", a->png_compare_label,
                  "Legend label of --png-compare (default: compared (FILE STEM))");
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
             Rule::closed(0, 1024).because("0 = all cores"));
  addChecked(*cmd, "--png-px-per-m", a->png_px_per_m, "PNG scale (default 10)", Rule::positive());
  addChecked(*cmd, "--png-arrow-spacing", a->png_arrow_spacing_m,
             "Flow arrow spacing [m] (2; at most 1e6 arrows over the occupancy map)",
             Rule::positive());
  cmd->add_flag("--verbose", a->verbose, "Show OMPL's progress messages");
  cmd->add_flag("--no-png", a->no_png, "With --pairs: no pictures (replays, sweeps)");
  cmd->add_flag("--people-risk", a->people_risk,
                "With --pairs --people: per path `people_risk`, what the prediction said along it "
                "at robot time (the field every 0.5 s, each person's largest share of rollouts "
                "within 1 m; the replay's diagnosis)");
  cmd->callback([a] { runPlan(*a); });
}

}  // namespace lhmp::app
