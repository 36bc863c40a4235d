#include "lhmp/stef/StefConfig.hpp"

#include "lhmp/io/ConfigBinding.hpp"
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
  io::ConfigMarks marks;
  StefOptions::fields().read(root["stef"], path, o, &marks);
  io::checkWithMarks([&] { o.validate(); }, path, marks);
  return o;
}

std::string toYaml(const StefOptions& o) {
  return "type: stef\nstef:\n" + StefOptions::fields().toYaml(o, 2);
}

}  // namespace lhmp::stef
