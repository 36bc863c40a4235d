#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <type_traits>

#include "lhmp/io/ConfigBinding.hpp"
#include "lhmp/io/YamlUtil.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/Format.hpp"
#include "lhmp/mod/Validate.hpp"
#include "lhmp/planner/Planner.hpp"

namespace lhmp::planner {
namespace {

std::string toString(StateSpaceKind k) { return k == StateSpaceKind::kR2 ? "r2" : "reeds_shepp"; }
}  // namespace

std::string toString(PlannerKind k) {
  switch (k) {
    case PlannerKind::kRrtStar:
      return "rrtstar";
    case PlannerKind::kInformedRrtStar:
      return "informed_rrtstar";
    case PlannerKind::kBitStar:
      return "bitstar";
    case PlannerKind::kAbitStar:
      return "abitstar";
    case PlannerKind::kAstarRefine:
      return "astar_refine";
  }
  return "rrtstar";
}

namespace {
const io::Fields<PeopleOptions>& peopleFields() {
  using P = PeopleOptions;
  static const auto f =
      io::Fields<P>("people")
          .field("weight", &P::weight, "w_p: weight of the people cost ∫ P ds (0: off)",
                 Rule::nonNegative())
          .field("radius_m", &P::radius_m, "kernel radius of the people's rollout density [m]",
                 Rule::positive())
          .field("horizon_s", &P::horizon_s, "predict people this far ahead of T [s]",
                 Rule::openClosed(0, 3600).because(
                     "an hour: 1.8 km of path at 0.5 m/s; every step of every rollout is kept"));
  return f;
}
}  // namespace

const io::Fields<PlannerOptions>& PlannerOptions::fields() {
  using O = PlannerOptions;
  const auto named = [](auto... kinds) {
    using E = std::common_type_t<decltype(kinds)...>;
    return io::Choices<E>{{toString(kinds), kinds}...};
  };
  static const auto f =
      io::Fields<O>("")
          .choice("state_space", &O::state_space, "Reeds–Shepp curves or straight lines in R²",
                  named(StateSpaceKind::kReedsShepp, StateSpaceKind::kR2))
          .field("turning_radius_m", &O::turning_radius_m, "Reeds–Shepp turning radius [m]",
                 Rule::positive())
          .choice("planner", &O::planner,
                  "OMPL planner, or astar_refine: the guide path's A* refined by a local "
                  "optimiser (PRM* does not fit an asymmetric objective)",
                  named(PlannerKind::kRrtStar, PlannerKind::kInformedRrtStar, PlannerKind::kBitStar,
                        PlannerKind::kAbitStar, PlannerKind::kAstarRefine))
          .field("iterations", &O::iterations, "stop after this many iterations (0: no limit)")
          .field("time_limit_s", &O::time_limit_s, "stop after this wall time (0: no limit) [s]",
                 Rule::nonNegative())
          .field("range_m", &O::range_m, "longest tree edge [m]", Rule::positive())
          .field("goal_bias", &O::goal_bias, "probability of sampling the goal", Rule::closed(0, 1))
          .field("rewire_factor", &O::rewire_factor, "RRT* rewiring factor", Rule::positive())
          .field("k_nearest", &O::k_nearest, "neighbours by k-nearest instead of the RRT* radius")
          .field("robot_radius_m", &O::robot_radius_m, "occupancy inflation [m]",
                 Rule::nonNegative())
          .field("collision_resolution_m", &O::collision_resolution_m,
                 "collision-check step along motions [m]",
                 Rule::atLeast(1e-3).because("1 mm; a finer step only multiplies the checks"))
          .field("seed", &O::seed, "ompl::RNG seed", Rule::atLeast(1).because("OMPL ignores 0"))
          .field("output_step_m", &O::output_step_m, "spacing of the returned path states [m]",
                 Rule::atLeast(1e-3).because("1 mm; a finer spacing only multiplies the states"))
          .choice("cost", &O::cost, "MoD cost term (docs/planner.md)",
                  named(FlowCostKind::kDtc, FlowCostKind::kUpstream, FlowCostKind::kIntensity))
          .choice("dtc_trust", &O::dtc_trust,
                  "DTC's factor: none, pq (p·q, ksatyaki/ompl_planners) or intensity "
                  "(OrebroUniversity/mod)",
                  named(DtcTrust::kNone, DtcTrust::kPq, DtcTrust::kIntensity))
          .field(
              "w_c", &O::w_c, "MoD weight (unset: the cost's default)", Rule::nonNegative(),
              +[](const O& o) { return o.effectiveWc(); })
          .field("w_d", &O::w_d, "distance weight", Rule::nonNegative())
          .field("w_q", &O::w_q, "rotation weight", Rule::nonNegative())
          .field("v_max_mps", &O::v_max_mps, "robot speed [m/s]", Rule::positive())
          .field("dtc_cap", &O::dtc_cap, "cap of the DTC cost per piece", Rule::positive())
          .field("cost_resolution_m", &O::cost_resolution_m, "cost integration step [m]",
                 Rule::positive())
          .choice("time_mode", &O::time_mode, "the query time along the path",
                  named(TimeMode::kFixed, TimeMode::kStraightLine))
          .field("cost_cache_m", &O::cost_cache_m, "MoD cost table cell size (0: exact) [m]",
                 Rule::nonNegative())
          .field("cost_cache_heading_bins", &O::cost_cache_heading_bins,
                 "heading bins of the cost table", Rule::closed(4, 4096))
          .field("threads", &O::threads, "threads for the cost table (0: all cores)",
                 Rule::closed(0, 1024))
          .choice("sampler", &O::sampler,
                  "RRT* samples: uniform, or biased to a grid-search guide path",
                  named(SamplerKind::kUniform, SamplerKind::kGuidePath))
          .field("sampler_bias", &O::sampler_bias, "share of samples near the guide path",
                 Rule::closed(0, 1))
          .field("guide_cell_m", &O::guide_cell_m, "guide path grid cell [m]", Rule::positive())
          .field("guide_sigma_m", &O::guide_sigma_m, "spread of samples around the guide [m]",
                 Rule::positive())
          .field("refine_span_m", &O::refine_span_m,
                 "astar_refine: longest shortcut over the guide path's nodes (guide arc) [m]",
                 Rule::positive())
          .field("refine_step_m", &O::refine_step_m,
                 "astar_refine: first descent step [m] (yaw: the same in rad)", Rule::positive())
          .field("refine_rounds", &O::refine_rounds,
                 "astar_refine: descent rounds, each halving the step (0: DP shortcut only)",
                 Rule::closed(0, 20))
          .section(&O::people, peopleFields());
  return f;
}

void PlannerOptions::validate() const {
  fields().check(*this);
  if (iterations == 0 && !(time_limit_s > 0.0))
    throw InvalidArgument("iterations = 0 and time_limit_s = " + formatNumber(time_limit_s) +
                          "; at least one must be > 0");
  if (w_d == 0.0 && effectiveWc() == 0.0)
    throw InvalidArgument("w_d = 0 and w_c = 0; the objective would be empty");
}

PlannerOptions loadPlannerOptions(const std::string& path) {
  {
    std::ifstream probe(path);
    if (!probe) throw IoError("cannot open planner config '" + path + "'");
  }
  // Malformed or too deeply nested YAML becomes a ParseError with the line there.
  const YAML::Node root = io::loadYamlFile(path);
  PlannerOptions o;
  io::ConfigMarks marks;
  PlannerOptions::fields().read(root, path, o, &marks);
  io::checkWithMarks([&] { o.validate(); }, path, marks);
  return o;
}

std::string toYaml(const PlannerOptions& o) { return PlannerOptions::fields().toYaml(o); }

namespace {

constexpr const char* kStemRule =
    "must be a plain file name stem: letters, digits, '.', '_' and '-', not starting with '.', at "
    "most 200 characters (it names the pair's output files in --out-dir)";

bool isPlainStem(const std::string& name) {
  if (name.empty() || name.front() == '.' || name.size() > 200) return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' ||
           c == '_' || c == '-';
  });
}

}  // namespace

std::vector<NamedRequest> loadPlanPairs(const std::string& path) {
  {
    std::ifstream probe(path);
    if (!probe) throw IoError("cannot open plan pairs file '" + path + "'");
  }
  // Malformed or too deeply nested YAML becomes a ParseError with the line there.
  const YAML::Node root = io::loadYamlFile(path);
  if (!root.IsMap()) throw ParseError(path + ": expected a mapping with key 'pairs'");
  for (const auto& kv : root)
    if (kv.first.as<std::string>() != "pairs")
      throw ParseError(path + ":" + std::to_string(kv.first.Mark().line + 1) + ": unknown key '" +
                       kv.first.as<std::string>() + "'; known keys: pairs");
  const YAML::Node pairs = root["pairs"];
  if (!pairs || !pairs.IsSequence() || pairs.size() == 0)
    throw ParseError(path + ": 'pairs' must be a non-empty list");
  std::vector<NamedRequest> out;
  std::map<std::string, int> lines;  // name -> its line
  const auto at = [&](int line) { return path + ":" + std::to_string(line) + ": "; };
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const YAML::Node& e = pairs[i];
    const std::string where =
        path + ":" + std::to_string(e.Mark().line + 1) + ": pairs[" + std::to_string(i) + "]";
    if (!e.IsMap()) throw ParseError(where + " must be a mapping");
    NamedRequest nr;
    nr.name = "pair" + std::to_string(i);
    int name_line = e.Mark().line + 1;
    bool named = false;
    bool have_start = false, have_goal = false, have_time = false;
    const auto pose = [&](const YAML::Node& v, const std::string& key) {
      if (!v.IsSequence() || (v.size() != 2 && v.size() != 3))
        throw ParseError(where + "." + key + " must be [x, y] or [x, y, yaw]");
      Pose2 p;
      try {
        p.x_m = v[0].as<double>();
        p.y_m = v[1].as<double>();
        if (v.size() == 3) p.yaw_rad = v[2].as<double>();
      } catch (const YAML::Exception&) {
        throw ParseError(where + "." + key + ": not a number");
      }
      if (!(std::isfinite(p.x_m) && std::isfinite(p.y_m) && std::isfinite(p.yaw_rad)))
        throw InvalidArgument(where + "." + key + " must be finite");
      return p;
    };
    for (const auto& kv : e) {
      const std::string key = kv.first.as<std::string>();
      if (key == "name") {
        nr.name = kv.second.IsScalar() ? kv.second.as<std::string>() : std::string();
        name_line = kv.second.Mark().line + 1;
        named = true;
        if (!isPlainStem(nr.name))
          throw InvalidArgument(at(name_line) + "pairs[" + std::to_string(i) +
                                "].name = " + validate::show(nr.name) + "; " + kStemRule);
      } else if (key == "start") {
        nr.request.start = pose(kv.second, key);
        have_start = true;
      } else if (key == "goal") {
        nr.request.goal = pose(kv.second, key);
        have_goal = true;
      } else if (key == "time") {
        try {
          nr.request.time_s = kv.second.as<double>();
        } catch (const YAML::Exception&) {
          throw ParseError(where + ".time: not a number");
        }
        if (!std::isfinite(nr.request.time_s))
          throw InvalidArgument(at(kv.second.Mark().line + 1) + "pairs[" + std::to_string(i) +
                                "].time = " + validate::show(nr.request.time_s) +
                                "; must be finite");
        have_time = true;
      } else {
        throw ParseError(where + ": unknown key '" + key +
                         "'; known keys: name, start, goal, time");
      }
    }
    if (!have_start || !have_goal || !have_time)
      throw InvalidArgument(where + ": needs start, goal and time");
    // The name is the stem of the pair's output files: two pairs of one name would overwrite
    // each other's (an unnamed pair is "pair<i>", which an explicit name may also take).
    if (const auto seen = lines.find(nr.name); seen != lines.end())
      throw InvalidArgument(at(name_line) + "pairs[" + std::to_string(i) +
                            "].name = " + validate::show(nr.name) + (named ? "" : " (unnamed)") +
                            "; must be unique: line " + std::to_string(seen->second) +
                            " has it (it names the pair's output files)");
    lines.emplace(nr.name, name_line);
    out.push_back(nr);
  }
  return out;
}

}  // namespace lhmp::planner
