#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "lhmp/io/YamlUtil.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/planner/Planner.hpp"

namespace lhmp::planner {
namespace {

std::string num(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

void positive(const char* key, double v) {
  if (!(std::isfinite(v) && v > 0.0))
    throw InvalidArgument(std::string(key) + " = " + num(v) + "; must be > 0");
}
void nonNegative(const char* key, double v) {
  if (!(std::isfinite(v) && v >= 0.0))
    throw InvalidArgument(std::string(key) + " = " + num(v) + "; must be >= 0");
}

std::string toString(StateSpaceKind k) { return k == StateSpaceKind::kR2 ? "r2" : "reeds_shepp"; }
std::string toString(PlannerKind k) {
  return k == PlannerKind::kRrtStar ? "rrtstar" : "informed_rrtstar";
}

}  // namespace

void PlannerOptions::validate() const {
  positive("turning_radius_m", turning_radius_m);
  if (iterations == 0 && !(time_limit_s > 0.0))
    throw InvalidArgument("iterations = 0 and time_limit_s = " + num(time_limit_s) +
                          "; at least one must be > 0");
  nonNegative("time_limit_s", time_limit_s);
  positive("range_m", range_m);
  if (!(goal_bias >= 0.0 && goal_bias <= 1.0))
    throw InvalidArgument("goal_bias = " + num(goal_bias) + "; must be in [0, 1]");
  positive("rewire_factor", rewire_factor);
  nonNegative("robot_radius_m", robot_radius_m);
  positive("collision_resolution_m", collision_resolution_m);
  if (seed == 0) throw InvalidArgument("seed = 0; must be > 0 (OMPL ignores 0)");
  positive("output_step_m", output_step_m);
  if (w_c) nonNegative("w_c", *w_c);
  nonNegative("w_d", w_d);
  nonNegative("w_q", w_q);
  positive("v_max_mps", v_max_mps);
  positive("dtc_cap", dtc_cap);
  positive("cost_resolution_m", cost_resolution_m);
  nonNegative("cost_cache_m", cost_cache_m);
  if (cost_cache_heading_bins < 4 || cost_cache_heading_bins > 4096)
    throw InvalidArgument("cost_cache_heading_bins = " + std::to_string(cost_cache_heading_bins) +
                          "; must be in [4, 4096]");
  if (threads < 0) throw InvalidArgument("threads = " + std::to_string(threads) + "; must be >= 0");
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
  if (root.IsNull()) return o;
  if (!root.IsMap()) throw ParseError(path + ": expected a mapping of planner settings");
  for (const auto& kv : root) {
    const std::string key = kv.first.as<std::string>();
    const YAML::Node& v = kv.second;
    const std::string where = path + ":" + std::to_string(kv.first.Mark().line + 1) + ": ";
    const auto str = [&]() {
      if (!v.IsScalar()) throw ParseError(where + "key '" + key + "' must be a scalar");
      return v.Scalar();
    };
    const auto dbl = [&]() {
      try {
        const double d = v.as<double>();
        return d;
      } catch (const YAML::Exception&) {
        throw ParseError(where + "key '" + key + "': cannot read '" +
                         (v.IsScalar() ? v.Scalar() : std::string("<not a scalar>")) +
                         "' as a number");
      }
    };
    const auto uint = [&]() {
      const double d = dbl();
      if (!(d >= 0.0 && d <= 4e9 && d == std::floor(d)))
        throw InvalidArgument(where + key + " = " + num(d) + "; must be a non-negative integer");
      return static_cast<std::uint64_t>(d);
    };
    try {
      if (key == "state_space") {
        const std::string s = str();
        if (s == "reeds_shepp")
          o.state_space = StateSpaceKind::kReedsShepp;
        else if (s == "r2")
          o.state_space = StateSpaceKind::kR2;
        else
          throw InvalidArgument("state_space = " + s + "; must be reeds_shepp or r2");
      } else if (key == "planner") {
        const std::string s = str();
        if (s == "rrtstar")
          o.planner = PlannerKind::kRrtStar;
        else if (s == "informed_rrtstar")
          o.planner = PlannerKind::kInformedRrtStar;
        else
          throw InvalidArgument("planner = " + s +
                                "; must be rrtstar or informed_rrtstar"
                                " (PRM* does not fit an asymmetric objective)");
      } else if (key == "turning_radius_m")
        o.turning_radius_m = dbl();
      else if (key == "iterations")
        o.iterations = static_cast<unsigned>(uint());
      else if (key == "time_limit_s")
        o.time_limit_s = dbl();
      else if (key == "range_m")
        o.range_m = dbl();
      else if (key == "goal_bias")
        o.goal_bias = dbl();
      else if (key == "rewire_factor")
        o.rewire_factor = dbl();
      else if (key == "k_nearest") {
        try {
          o.k_nearest = v.as<bool>();
        } catch (const YAML::Exception&) {
          throw ParseError(where + "key 'k_nearest': cannot read '" + str() + "' as true/false");
        }
      } else if (key == "robot_radius_m")
        o.robot_radius_m = dbl();
      else if (key == "collision_resolution_m")
        o.collision_resolution_m = dbl();
      else if (key == "seed")
        o.seed = static_cast<std::uint32_t>(uint());
      else if (key == "output_step_m")
        o.output_step_m = dbl();
      else if (key == "cost")
        o.cost = parseFlowCostKind(str());
      else if (key == "w_c")
        o.w_c = dbl();
      else if (key == "w_d")
        o.w_d = dbl();
      else if (key == "w_q")
        o.w_q = dbl();
      else if (key == "v_max_mps")
        o.v_max_mps = dbl();
      else if (key == "dtc_cap")
        o.dtc_cap = dbl();
      else if (key == "cost_resolution_m")
        o.cost_resolution_m = dbl();
      else if (key == "time_mode")
        o.time_mode = parseTimeMode(str());
      else if (key == "cost_cache_m")
        o.cost_cache_m = dbl();
      else if (key == "cost_cache_heading_bins")
        o.cost_cache_heading_bins = static_cast<int>(uint());
      else if (key == "threads")
        o.threads = static_cast<int>(uint());
      else
        throw InvalidArgument(
            "unknown key '" + key +
            "' (known: state_space, turning_radius_m, planner, iterations, "
            "time_limit_s, range_m, goal_bias, rewire_factor, k_nearest, robot_radius_m, "
            "collision_resolution_m, seed, output_step_m, cost, w_c, w_d, w_q, "
            "v_max_mps, dtc_cap, cost_resolution_m, time_mode, cost_cache_m, "
            "cost_cache_heading_bins, threads)");
    } catch (const InvalidArgument& e) {
      const std::string msg = e.what();
      if (msg.rfind(path, 0) == 0) throw;
      throw InvalidArgument(where + msg);
    }
  }
  try {
    o.validate();
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(path + ": " + e.what());
  }
  return o;
}

std::string toYaml(const PlannerOptions& o) {
  std::ostringstream os;
  os.precision(17);
  os << "state_space: " << toString(o.state_space) << "\n"
     << "turning_radius_m: " << o.turning_radius_m << "\n"
     << "planner: " << toString(o.planner) << "\n"
     << "iterations: " << o.iterations << "\n"
     << "time_limit_s: " << o.time_limit_s << "\n"
     << "range_m: " << o.range_m << "\n"
     << "goal_bias: " << o.goal_bias << "\n"
     << "rewire_factor: " << o.rewire_factor << "\n"
     << "k_nearest: " << (o.k_nearest ? "true" : "false") << "\n"
     << "robot_radius_m: " << o.robot_radius_m << "\n"
     << "collision_resolution_m: " << o.collision_resolution_m << "\n"
     << "seed: " << o.seed << "\n"
     << "output_step_m: " << o.output_step_m << "\n"
     << "cost: " << toString(o.cost) << "\n"
     << "w_c: " << o.effectiveWc() << "\n"
     << "w_d: " << o.w_d << "\n"
     << "w_q: " << o.w_q << "\n"
     << "v_max_mps: " << o.v_max_mps << "\n"
     << "dtc_cap: " << o.dtc_cap << "\n"
     << "cost_resolution_m: " << o.cost_resolution_m << "\n"
     << "time_mode: " << toString(o.time_mode) << "\n"
     << "cost_cache_m: " << o.cost_cache_m << "\n"
     << "cost_cache_heading_bins: " << o.cost_cache_heading_bins << "\n"
     << "threads: " << o.threads << "\n";
  return os.str();
}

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
      throw InvalidArgument(path + ": unknown key '" + kv.first.as<std::string>() +
                            "' (known: pairs)");
  const YAML::Node pairs = root["pairs"];
  if (!pairs || !pairs.IsSequence() || pairs.size() == 0)
    throw ParseError(path + ": 'pairs' must be a non-empty list");
  std::vector<NamedRequest> out;
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const YAML::Node& e = pairs[i];
    const std::string where =
        path + ":" + std::to_string(e.Mark().line + 1) + ": pairs[" + std::to_string(i) + "]";
    if (!e.IsMap()) throw ParseError(where + " must be a mapping");
    NamedRequest nr;
    nr.name = "pair" + std::to_string(i);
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
        nr.name = kv.second.as<std::string>();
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
        have_time = true;
      } else {
        throw InvalidArgument(where + ": unknown key '" + key +
                              "' (known: name, start, goal, time)");
      }
    }
    if (!have_start || !have_goal || !have_time)
      throw InvalidArgument(where + ": needs start, goal and time");
    out.push_back(nr);
  }
  return out;
}

}  // namespace lhmp::planner
