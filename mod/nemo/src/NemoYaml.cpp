#include "lhmp/nemo/NemoYaml.hpp"

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "lhmp/io/ConfigBinding.hpp"
#include "lhmp/io/YamlUtil.hpp"
#include "lhmp/mod/Error.hpp"

namespace lhmp::nemo {

NemoConfig parseNemoConfig(const std::string& yaml_text, const std::string& source) {
  const YAML::Node root = io::loadYamlString(yaml_text, source);  // with the nesting guard
  NemoConfig c;
  io::ConfigMarks marks;
  NemoConfig::fields().read(root, source, c, &marks);
  io::checkWithMarks([&] { c.validate(); }, source, marks);
  return c;
}

NemoConfig loadNemoConfig(const std::string& path) {
  // A folder opens and reads as nothing: a config of the defaults (`lhmp train --config /tmp`).
  return parseNemoConfig(io::readYamlFile(path), path);
}

std::string toYaml(const NemoConfig& c) { return NemoConfig::fields().toYaml(c); }

}  // namespace lhmp::nemo
