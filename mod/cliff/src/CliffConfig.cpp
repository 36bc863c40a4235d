#include "lhmp/cliff/CliffConfig.hpp"

#include <sstream>

#include "lhmp/io/TextFile.hpp"
#include "lhmp/io/YamlUtil.hpp"
#include "lhmp/mod/Error.hpp"

namespace lhmp::cliff {

void CliffBuildConfig::validate() const {
  if (type != "cliff" && type != "online-cliff")
    throw InvalidArgument("type = '" + type + "'; must be cliff or online-cliff");
  cliff.validate();
  if (type == "online-cliff") {
    online.validate();
    if (!sequence)
      throw InvalidArgument("online-cliff needs a 'sequence' section (one batch per interval)");
  }
  if (sequence) sequence->validate();
}

CliffBuildConfig loadCliffBuildConfig(const std::string& path) {
  const YAML::Node root = io::loadYamlFile(path);
  io::requireMap(root, path, "(root)");
  io::checkKeys(root, path, "", {"type", "cliff", "online", "sequence"});
  CliffBuildConfig c;
  c.type = io::getScalar<std::string>(root, path, "type", c.type);
  if (const YAML::Node n = root["cliff"]) {
    io::requireMap(n, path, "cliff");
    io::checkKeys(n, path, "cliff.",
                  {"grid_step_m", "radius_m", "min_samples", "min_cluster_size", "min_variance",
                   "max_condition", "mean_shift", "em"});
    auto& m = c.cliff;
    m.grid_step_m = io::getScalar<double>(n, path, "cliff.grid_step_m", m.grid_step_m);
    m.radius_m = io::getScalar<double>(n, path, "cliff.radius_m", m.radius_m);
    m.min_samples = io::getScalar<int>(n, path, "cliff.min_samples", m.min_samples);
    auto& f = m.fit;
    f.min_cluster_size = io::getScalar<int>(n, path, "cliff.min_cluster_size", f.min_cluster_size);
    f.min_variance = io::getScalar<double>(n, path, "cliff.min_variance", f.min_variance);
    f.max_condition = io::getScalar<double>(n, path, "cliff.max_condition", f.max_condition);
    if (const YAML::Node ms = n["mean_shift"]) {
      io::requireMap(ms, path, "cliff.mean_shift");
      io::checkKeys(ms, path, "cliff.mean_shift.",
                    {"tolerance", "max_iterations", "merge_distance", "valley_ratio",
                     "bin_fraction", "seed_bin_width"});
      f.mean_shift_tolerance =
          io::getScalar<double>(ms, path, "cliff.mean_shift.tolerance", f.mean_shift_tolerance);
      f.mean_shift_max_iterations = io::getScalar<int>(ms, path, "cliff.mean_shift.max_iterations",
                                                       f.mean_shift_max_iterations);
      f.mode_merge_distance =
          io::getScalar<double>(ms, path, "cliff.mean_shift.merge_distance", f.mode_merge_distance);
      f.mode_valley_ratio =
          io::getScalar<double>(ms, path, "cliff.mean_shift.valley_ratio", f.mode_valley_ratio);
      f.bin_fraction =
          io::getScalar<double>(ms, path, "cliff.mean_shift.bin_fraction", f.bin_fraction);
      f.seed_bin_width =
          io::getScalar<double>(ms, path, "cliff.mean_shift.seed_bin_width", f.seed_bin_width);
    }
    if (const YAML::Node em = n["em"]) {
      io::requireMap(em, path, "cliff.em");
      io::checkKeys(em, path, "cliff.em.", {"tolerance", "max_iterations"});
      f.em_tolerance = io::getScalar<double>(em, path, "cliff.em.tolerance", f.em_tolerance);
      f.em_max_iterations =
          io::getScalar<int>(em, path, "cliff.em.max_iterations", f.em_max_iterations);
    }
  }
  if (const YAML::Node n = root["online"]) {
    io::requireMap(n, path, "online");
    io::checkKeys(n, path, "online.", {"decay", "novelty_threshold", "min_eigenvalue"});
    auto& o = c.online;
    o.decay = io::getScalar<double>(n, path, "online.decay", o.decay);
    o.novelty_threshold =
        io::getScalar<double>(n, path, "online.novelty_threshold", o.novelty_threshold);
    o.min_eigenvalue = io::getScalar<double>(n, path, "online.min_eigenvalue", o.min_eigenvalue);
  }
  c.online.map = c.cliff;
  if (const YAML::Node n = root["sequence"]) {
    io::requireMap(n, path, "sequence");
    io::checkKeys(n, path, "sequence.", {"time_base", "utc_offset_h", "interval_s", "origin_s"});
    SequenceOptions s;
    const std::string base =
        io::getScalar<std::string>(n, path, "sequence.time_base", std::string("hour_of_day"));
    if (base == "hour_of_day")
      s.time_base = TimeBase::kHourOfDay;
    else if (base == "absolute")
      s.time_base = TimeBase::kAbsolute;
    else
      throw ParseError(path + ": sequence.time_base = '" + base +
                       "'; must be hour_of_day or absolute");
    s.utc_offset_h = io::getScalar<double>(n, path, "sequence.utc_offset_h", s.utc_offset_h);
    s.interval_s = io::getScalar<double>(n, path, "sequence.interval_s", s.interval_s);
    s.origin_s = io::getScalar<double>(n, path, "sequence.origin_s", s.origin_s);
    c.sequence = s;
  }
  try {
    c.validate();
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(path + ": " + e.what());
  }
  return c;
}

std::string toYaml(const CliffBuildConfig& c) {
  const auto d = [](double v) { return io::formatDouble(v); };
  const auto& m = c.cliff;
  const auto& f = m.fit;
  std::ostringstream y;
  y << "type: " << c.type << "\n";
  y << "cliff:\n";
  y << "  grid_step_m: " << d(m.grid_step_m) << "\n";
  y << "  radius_m: " << d(m.radius_m) << "\n";
  y << "  min_samples: " << m.min_samples << "\n";
  y << "  min_cluster_size: " << f.min_cluster_size << "\n";
  y << "  min_variance: " << d(f.min_variance) << "\n";
  y << "  max_condition: " << d(f.max_condition) << "\n";
  y << "  mean_shift:\n";
  y << "    tolerance: " << d(f.mean_shift_tolerance) << "\n";
  y << "    max_iterations: " << f.mean_shift_max_iterations << "\n";
  y << "    merge_distance: " << d(f.mode_merge_distance) << "\n";
  y << "    valley_ratio: " << d(f.mode_valley_ratio) << "\n";
  y << "    bin_fraction: " << d(f.bin_fraction) << "\n";
  y << "    seed_bin_width: " << d(f.seed_bin_width) << "\n";
  y << "  em:\n";
  y << "    tolerance: " << d(f.em_tolerance) << "\n";
  y << "    max_iterations: " << f.em_max_iterations << "\n";
  if (c.type == "online-cliff") {
    y << "online:\n";
    y << "  decay: " << d(c.online.decay) << "\n";
    y << "  novelty_threshold: " << d(c.online.novelty_threshold) << "\n";
    y << "  min_eigenvalue: " << d(c.online.min_eigenvalue) << "\n";
  }
  if (c.sequence) {
    const auto& s = *c.sequence;
    y << "sequence:\n";
    y << "  time_base: " << (s.time_base == TimeBase::kHourOfDay ? "hour_of_day" : "absolute")
      << "\n";
    y << "  utc_offset_h: " << d(s.utc_offset_h) << "\n";
    y << "  interval_s: " << d(s.interval_s) << "\n";
    y << "  origin_s: " << d(s.origin_s) << "\n";
  }
  return y.str();
}

}  // namespace lhmp::cliff
