#include "lhmp/nemo/NemoYaml.hpp"

#include <yaml-cpp/yaml.h>

#include <fstream>
#include <set>
#include <sstream>

#include "lhmp/io/YamlUtil.hpp"
#include "lhmp/mod/Error.hpp"

namespace lhmp::nemo {
namespace {

class Reader {
 public:
  Reader(const YAML::Node& node, std::string source, std::string section)
      : node_(node), source_(std::move(source)), section_(std::move(section)) {
    if (node_ && !node_.IsNull() && !node_.IsMap())
      throw ParseError(source_ + ": '" + section_ + "' must be a map");
  }
  template <class V>
  void get(const char* key, V& value) {
    known_.insert(key);
    if (!node_ || node_.IsNull()) return;
    const YAML::Node v = node_[key];
    if (!v) return;
    try {
      value = v.as<V>();
    } catch (const YAML::Exception& e) {
      throw ParseError(source_ + ":" + std::to_string(v.Mark().line + 1) + ": " + section_ + "." +
                       key + ": cannot read '" + YAML::Dump(v) + "' as the expected type");
    }
  }
  void finish() const {
    if (!node_ || node_.IsNull()) return;
    for (const auto& kv : node_) {
      const std::string k = kv.first.as<std::string>();
      if (!known_.count(k)) {
        std::string list;
        for (const auto& n : known_) list += (list.empty() ? "" : ", ") + n;
        throw ParseError(source_ + ":" + std::to_string(kv.first.Mark().line + 1) +
                         ": unknown key '" + section_ + "." + k + "'; known: " + list);
      }
    }
  }

 private:
  YAML::Node node_;
  std::string source_, section_;
  std::set<std::string> known_;
};

}  // namespace

NemoConfig parseNemoConfig(const std::string& yaml_text, const std::string& source) {
  YAML::Node root;
  try {
    root = io::loadYamlString(yaml_text, source);  // with the nesting guard
  } catch (const YAML::Exception& e) {
    throw ParseError(source + ": invalid YAML: " + e.what());
  }
  if (root && !root.IsNull() && !root.IsMap())
    throw ParseError(source + ": the top level must be a map");
  NemoConfig c;
  {
    Reader r(root["network"], source, "network");
    r.get("grid_height", c.network.grid_height);
    r.get("grid_width", c.network.grid_width);
    r.get("grid_features", c.network.grid_features);
    r.get("spatial_hidden", c.network.spatial_hidden);
    r.get("spatial_out", c.network.spatial_out);
    std::string enc = toString(c.network.time_encoding);
    r.get("time_encoding", enc);
    c.network.time_encoding = parseTimeEncoding(enc);
    r.get("siren_hidden", c.network.siren_hidden);
    r.get("siren_omega_first", c.network.siren_omega_first);
    r.get("siren_omega_hidden", c.network.siren_omega_hidden);
    r.get("time_grid_bins", c.network.time_grid_bins);
    r.get("time_grid_features", c.network.time_grid_features);
    r.get("fourier_frequencies", c.network.fourier_frequencies);
    r.get("components", c.network.components);
    r.get("dropout", c.network.dropout);
    r.get("layer_norm", c.network.layer_norm);
    r.finish();
  }
  {
    Reader r(root["normalization"], source, "normalization");
    std::vector<double> b = {c.normalization.x_min, c.normalization.x_max, c.normalization.y_min,
                             c.normalization.y_max};
    r.get("bounds", b);
    if (b.size() != 4)
      throw InvalidArgument("normalization.bounds has " + std::to_string(b.size()) +
                            " values; must be [x_min, x_max, y_min, y_max]");
    c.normalization.x_min = b[0];
    c.normalization.x_max = b[1];
    c.normalization.y_min = b[2];
    c.normalization.y_max = b[3];
    std::string mode = toString(c.normalization.time_mode);
    r.get("time_mode", mode);
    c.normalization.time_mode = parseTimeMode(mode);
    r.get("utc_offset_s", c.normalization.utc_offset_s);
    r.finish();
  }
  {
    Reader r(root["training"], source, "training");
    r.get("epochs", c.training.epochs);
    r.get("batch_size", c.training.batch_size);
    r.get("learning_rate", c.training.learning_rate);
    r.get("beta1", c.training.beta1);
    r.get("beta2", c.training.beta2);
    r.get("epsilon", c.training.epsilon);
    r.get("validation_fraction", c.training.validation_fraction);
    std::string split = toString(c.training.split);
    r.get("split", split);
    c.training.split = parseSplitMode(split);
    r.get("seed", c.training.seed);
    r.get("threads", c.training.threads);
    r.finish();
  }
  if (root && root.IsMap()) {
    for (const auto& kv : root) {
      const std::string k = kv.first.as<std::string>();
      if (k != "network" && k != "normalization" && k != "training")
        throw ParseError(source + ":" + std::to_string(kv.first.Mark().line + 1) +
                         ": unknown key '" + k + "'; known: network, normalization, training");
    }
  }
  c.validate();
  return c;
}

NemoConfig loadNemoConfig(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw IoError(path + ": cannot open config file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parseNemoConfig(ss.str(), path);
}

std::string toYaml(const NemoConfig& c) {
  YAML::Emitter e;
  e << YAML::BeginMap;
  e << YAML::Key << "network" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "grid_height" << YAML::Value << c.network.grid_height;
  e << YAML::Key << "grid_width" << YAML::Value << c.network.grid_width;
  e << YAML::Key << "grid_features" << YAML::Value << c.network.grid_features;
  e << YAML::Key << "spatial_hidden" << YAML::Value << c.network.spatial_hidden;
  e << YAML::Key << "spatial_out" << YAML::Value << c.network.spatial_out;
  e << YAML::Key << "time_encoding" << YAML::Value << toString(c.network.time_encoding);
  e << YAML::Key << "siren_hidden" << YAML::Value << c.network.siren_hidden;
  e << YAML::Key << "siren_omega_first" << YAML::Value << c.network.siren_omega_first;
  e << YAML::Key << "siren_omega_hidden" << YAML::Value << c.network.siren_omega_hidden;
  e << YAML::Key << "time_grid_bins" << YAML::Value << c.network.time_grid_bins;
  e << YAML::Key << "time_grid_features" << YAML::Value << c.network.time_grid_features;
  e << YAML::Key << "fourier_frequencies" << YAML::Value << c.network.fourier_frequencies;
  e << YAML::Key << "components" << YAML::Value << c.network.components;
  e << YAML::Key << "dropout" << YAML::Value << c.network.dropout;
  e << YAML::Key << "layer_norm" << YAML::Value << c.network.layer_norm;
  e << YAML::EndMap;
  e << YAML::Key << "normalization" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "bounds" << YAML::Value << YAML::Flow
    << std::vector<double>{c.normalization.x_min, c.normalization.x_max, c.normalization.y_min,
                           c.normalization.y_max};
  e << YAML::Key << "time_mode" << YAML::Value << toString(c.normalization.time_mode);
  e << YAML::Key << "utc_offset_s" << YAML::Value << c.normalization.utc_offset_s;
  e << YAML::EndMap;
  e << YAML::Key << "training" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "epochs" << YAML::Value << c.training.epochs;
  e << YAML::Key << "batch_size" << YAML::Value << c.training.batch_size;
  e << YAML::Key << "learning_rate" << YAML::Value << c.training.learning_rate;
  e << YAML::Key << "beta1" << YAML::Value << c.training.beta1;
  e << YAML::Key << "beta2" << YAML::Value << c.training.beta2;
  e << YAML::Key << "epsilon" << YAML::Value << c.training.epsilon;
  e << YAML::Key << "validation_fraction" << YAML::Value << c.training.validation_fraction;
  e << YAML::Key << "split" << YAML::Value << toString(c.training.split);
  e << YAML::Key << "seed" << YAML::Value << c.training.seed;
  e << YAML::Key << "threads" << YAML::Value << c.training.threads;
  e << YAML::EndMap;
  e << YAML::EndMap;
  return std::string(e.c_str()) + "\n";
}

}  // namespace lhmp::nemo
