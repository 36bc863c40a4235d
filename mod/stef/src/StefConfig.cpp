#include "lhmp/stef/StefConfig.hpp"

#include <sstream>

#include "lhmp/io/TextFile.hpp"
#include "lhmp/io/YamlUtil.hpp"
#include "lhmp/mod/Error.hpp"

namespace lhmp::stef {

StefOptions loadStefConfig(const std::string& path) {
  const YAML::Node root = io::loadYamlFile(path);
  io::requireMap(root, path, "(root)");
  io::checkKeys(root, path, "", {"type", "stef"});
  const std::string type = io::getScalar<std::string>(root, path, "type", std::string("stef"));
  if (type != "stef") throw ParseError(path + ": type = '" + type + "'; must be stef");
  StefOptions o;
  if (const YAML::Node n = root["stef"]) {
    io::requireMap(n, path, "stef");
    io::checkKeys(n, path, "stef.",
                  {"cell_size_m", "interval_s", "origin_s", "order", "num_periods",
                   "longest_period_s", "min_duration_factor", "radius_m"});
    o.cell_size_m = io::getScalar<double>(n, path, "stef.cell_size_m", o.cell_size_m);
    o.interval_s = io::getScalar<double>(n, path, "stef.interval_s", o.interval_s);
    o.origin_s = io::getScalar<double>(n, path, "stef.origin_s", o.origin_s);
    o.order = io::getScalar<int>(n, path, "stef.order", o.order);
    o.num_periods = io::getScalar<int>(n, path, "stef.num_periods", o.num_periods);
    o.longest_period_s =
        io::getScalar<double>(n, path, "stef.longest_period_s", o.longest_period_s);
    o.min_duration_factor =
        io::getScalar<double>(n, path, "stef.min_duration_factor", o.min_duration_factor);
    o.radius_m = io::getScalar<double>(n, path, "stef.radius_m", o.radius_m);
  }
  try {
    o.validate();
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(path + ": " + e.what());
  }
  return o;
}

std::string toYaml(const StefOptions& o) {
  const auto d = [](double v) { return io::formatDouble(v); };
  std::ostringstream y;
  y << "type: stef\nstef:\n";
  y << "  cell_size_m: " << d(o.cell_size_m) << "\n";
  y << "  interval_s: " << d(o.interval_s) << "\n";
  y << "  origin_s: " << d(o.origin_s) << "\n";
  y << "  order: " << o.order << "\n";
  y << "  num_periods: " << o.num_periods << "\n";
  y << "  longest_period_s: " << d(o.longest_period_s) << "\n";
  y << "  min_duration_factor: " << d(o.min_duration_factor) << "\n";
  y << "  radius_m: " << d(o.radius_m) << "\n";
  return y.str();
}

}  // namespace lhmp::stef
