#include "lhmp/predictor/PredictorConfig.hpp"

#include <yaml-cpp/yaml.h>

#include <fstream>
#include <set>
#include <sstream>

#include "lhmp/io/YamlUtil.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/Format.hpp"

namespace lhmp::predictor {
namespace {

std::string at(const std::string& source, const YAML::Node& n) {
  const auto m = n.Mark();
  if (m.is_null()) return source + ": ";
  return source + ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1) + ": ";
}

template <class T>
void read(const YAML::Node& section, const std::string& name, const std::string& path,
          const std::string& source, T& out) {
  const YAML::Node n = section[name];
  if (!n) return;
  try {
    out = n.as<T>();
  } catch (const YAML::Exception&) {
    throw ParseError(at(source, n) + path + "." + name + " = '" +
                     (n.IsScalar() ? n.Scalar() : std::string("<not a scalar>")) +
                     "' has the wrong type");
  }
}

// An enum-valued key: read as text, parsed by `parse` (which throws InvalidArgument naming the
// value and the choices); the error gains the file, line and key.
template <class E, class Parse>
void readChoice(const YAML::Node& section, const std::string& name, const std::string& path,
                const std::string& source, E& out, Parse parse) {
  std::string text = toString(out);
  read(section, name, path, source, text);
  try {
    out = parse(text);
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(at(source, section[name]) + path + "." + e.what());
  }
}

void checkKeys(const YAML::Node& section, const std::string& path, const std::string& source,
               const std::set<std::string>& known) {
  if (!section.IsMap()) throw ParseError(at(source, section) + "'" + path + "' must be a mapping");
  for (const auto& kv : section) {
    const auto key = kv.first.as<std::string>();
    if (!known.count(key)) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      throw InvalidArgument(at(source, kv.first) + "unknown key '" + path + "." + key +
                            "'; known: " + list);
    }
  }
}

std::string fmt(double v) { return formatNumber(v); }

}  // namespace

void PredictConfig::validate() const {
  predictor.validate();
  evaluation.validate(predictor);
  cvm.validate();
}

PredictConfig parsePredictConfig(const std::string& yaml_text, const std::string& source) {
  YAML::Node root;
  try {
    root = io::loadYamlString(yaml_text, source);  // with the nesting guard
  } catch (const YAML::Exception& e) {
    throw ParseError(source + ":" + std::to_string(e.mark.line + 1) + ":" +
                     std::to_string(e.mark.column + 1) + ": " + e.msg);
  }
  PredictConfig cfg;
  if (root.IsNull()) {
    cfg.validate();
    return cfg;
  }
  checkKeys(root, "<root>", source, {"predictor", "evaluation", "cvm"});
  if (const auto p = root["predictor"]) {
    checkKeys(p, "predictor", source,
              {"dt_s", "horizon_s", "num_rollouts", "beta", "velocity_sigma_steps",
               "speed_blending", "no_information", "stop_at_last_informed", "location_choice",
               "search_radius_m", "sqrt_radius", "max_occupancy_redraws"});
    auto& o = cfg.predictor;
    read(p, "dt_s", "predictor", source, o.dt_s);
    read(p, "horizon_s", "predictor", source, o.horizon_s);
    read(p, "num_rollouts", "predictor", source, o.num_rollouts);
    read(p, "beta", "predictor", source, o.beta);
    read(p, "velocity_sigma_steps", "predictor", source, o.velocity_sigma_steps);
    read(p, "speed_blending", "predictor", source, o.speed_blending);
    read(p, "stop_at_last_informed", "predictor", source, o.stop_at_last_informed);
    read(p, "search_radius_m", "predictor", source, o.search_radius_m);
    read(p, "sqrt_radius", "predictor", source, o.sqrt_radius);
    read(p, "max_occupancy_redraws", "predictor", source, o.max_occupancy_redraws);
    readChoice(p, "no_information", "predictor", source, o.no_information, parseNoInformation);
    readChoice(p, "location_choice", "predictor", source, o.location_choice, parseLocationChoice);
  }
  if (const auto e = root["evaluation"]) {
    checkKeys(e, "evaluation", source,
              {"observe_points", "horizons_s", "horizon_tolerance_s", "idle_window_points",
               "idle_window_s", "idle_min_distance_m", "stopped_rollouts", "point_prediction",
               "kde_bandwidth_floor_m", "kde_max_nll"});
    auto& o = cfg.evaluation;
    read(e, "observe_points", "evaluation", source, o.observe_points);
    read(e, "horizons_s", "evaluation", source, o.horizons_s);
    read(e, "horizon_tolerance_s", "evaluation", source, o.horizon_tolerance_s);
    read(e, "idle_window_points", "evaluation", source, o.idle_window_points);
    read(e, "idle_window_s", "evaluation", source, o.idle_window_s);
    read(e, "idle_min_distance_m", "evaluation", source, o.idle_min_distance_m);
    readChoice(e, "stopped_rollouts", "evaluation", source, o.stopped_rollouts,
               parseStoppedRollouts);
    readChoice(e, "point_prediction", "evaluation", source, o.point_prediction,
               parsePointPrediction);
    read(e, "kde_bandwidth_floor_m", "evaluation", source, o.kde_bandwidth_floor_m);
    read(e, "kde_max_nll", "evaluation", source, o.kde_max_nll);
  }
  if (const auto c = root["cvm"]) {
    checkKeys(c, "cvm", source,
              {"heading_sigma_rad", "speed_sigma_mps", "rollouts", "velocity_sigma_steps"});
    auto& o = cfg.cvm;
    read(c, "heading_sigma_rad", "cvm", source, o.heading_sigma_rad);
    read(c, "speed_sigma_mps", "cvm", source, o.speed_sigma_mps);
    read(c, "rollouts", "cvm", source, o.rollouts);
    read(c, "velocity_sigma_steps", "cvm", source, o.velocity_sigma_steps);
  }
  try {
    cfg.validate();
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(source + ": " + e.what());
  }
  return cfg;
}

PredictConfig loadPredictConfig(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError("cannot read config '" + path + "'");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parsePredictConfig(ss.str(), path);
}

std::string toYaml(const PredictConfig& c) {
  const auto& p = c.predictor;
  const auto& e = c.evaluation;
  std::ostringstream os;
  os << "predictor:\n"
     << "  dt_s: " << fmt(p.dt_s) << "\n"
     << "  horizon_s: " << fmt(p.horizon_s) << "\n"
     << "  num_rollouts: " << p.num_rollouts << "\n"
     << "  beta: " << fmt(p.beta) << "\n"
     << "  velocity_sigma_steps: " << fmt(p.velocity_sigma_steps) << "\n"
     << "  speed_blending: " << (p.speed_blending ? "true" : "false") << "\n"
     << "  no_information: " << toString(p.no_information) << "\n"
     << "  stop_at_last_informed: " << (p.stop_at_last_informed ? "true" : "false") << "\n"
     << "  location_choice: " << toString(p.location_choice) << "\n"
     << "  search_radius_m: " << fmt(p.search_radius_m) << "\n"
     << "  sqrt_radius: " << (p.sqrt_radius ? "true" : "false") << "\n"
     << "  max_occupancy_redraws: " << p.max_occupancy_redraws << "\n"
     << "evaluation:\n"
     << "  observe_points: " << e.observe_points << "\n"
     << "  horizons_s: [";
  for (std::size_t i = 0; i < e.horizons_s.size(); ++i)
    os << (i ? ", " : "") << fmt(e.horizons_s[i]);
  os << "]\n"
     << "  horizon_tolerance_s: " << fmt(e.horizon_tolerance_s) << "\n"
     << "  idle_window_points: " << e.idle_window_points << "\n"
     << "  idle_window_s: " << fmt(e.idle_window_s) << "\n"
     << "  idle_min_distance_m: " << fmt(e.idle_min_distance_m) << "\n"
     << "  stopped_rollouts: " << toString(e.stopped_rollouts) << "\n"
     << "  point_prediction: " << toString(e.point_prediction) << "\n"
     << "  kde_bandwidth_floor_m: " << fmt(e.kde_bandwidth_floor_m) << "\n"
     << "  kde_max_nll: " << fmt(e.kde_max_nll) << "\n"
     << "cvm:\n"
     << "  heading_sigma_rad: " << fmt(c.cvm.heading_sigma_rad) << "\n"
     << "  speed_sigma_mps: " << fmt(c.cvm.speed_sigma_mps) << "\n"
     << "  rollouts: " << c.cvm.rollouts << "\n"
     << "  velocity_sigma_steps: " << fmt(c.cvm.velocity_sigma_steps) << "\n";
  return os.str();
}

}  // namespace lhmp::predictor
