#include "lhmp/io/YamlUtil.hpp"

#include <yaml-cpp/eventhandler.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <map>
#include <sstream>
#include <vector>

#include "lhmp/io/TextFile.hpp"

namespace lhmp::io {
namespace {

// A conservative bound on nesting: counts flow brackets and indentation-based block depth.
void checkDepth(const std::string& text, const std::string& name) {
  int flow = 0, max_flow = 0;
  std::size_t line = 1;
  bool in_single = false, in_double = false, in_comment = false;
  std::size_t col = 0;
  std::size_t max_indent = 0;
  bool line_start = true;
  for (char c : text) {
    if (c == '\n') {
      ++line;
      in_comment = false;
      line_start = true;
      col = 0;
      continue;
    }
    if (line_start) {
      if (c == ' ' || c == '-') {
        ++col;
        continue;
      }
      line_start = false;
      max_indent = std::max(max_indent, col);
    }
    if (in_comment) continue;
    if (in_single) {
      if (c == '\'') in_single = false;
      continue;
    }
    if (in_double) {
      if (c == '"') in_double = false;
      continue;
    }
    if (c == '#')
      in_comment = true;
    else if (c == '\'')
      in_single = true;
    else if (c == '"')
      in_double = true;
    else if (c == '[' || c == '{') {
      max_flow = std::max(max_flow, ++flow);
      if (max_flow > kMaxYamlDepth)
        throw ParseError(name + ":" + std::to_string(line) + ": YAML nested deeper than " +
                         std::to_string(kMaxYamlDepth) + " levels");
    } else if (c == ']' || c == '}')
      flow = std::max(0, flow - 1);
  }
  if (max_indent > static_cast<std::size_t>(2 * kMaxYamlDepth))
    throw ParseError(name + ": YAML indented deeper than " + std::to_string(2 * kMaxYamlDepth) +
                     " columns");
}

// Refuses a mapping that names one key twice. yaml-cpp keeps both entries and answers lookups with
// the first, so `{dt_s: 1.0, dt_s: 0.4}` or a second `predictor:` section would be ignored without
// a word. Works on the parser's events (aliases are not expanded, so the walk is linear in the
// text) and looks at the first document only, as YAML::Load does.
class DuplicateKeyCheck : public YAML::EventHandler {
 public:
  explicit DuplicateKeyCheck(const std::string& name) : name_(name) {}

  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& mark, YAML::anchor_t) override { node(mark, "null", true); }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t) override { node(mark, "", false); }
  void OnScalar(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                const std::string& value) override {
    node(mark, value, true);
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {
    node(mark, "", false);
    frames_.emplace_back();
    frames_.back().is_map = false;
  }
  void OnSequenceEnd() override { frames_.pop_back(); }
  void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {
    node(mark, "", false);
    frames_.emplace_back();
    frames_.back().is_map = true;
  }
  void OnMapEnd() override { frames_.pop_back(); }

 private:
  struct Frame {
    bool is_map = false;
    bool expect_key = true;  // maps: the next node is a key (else its value)
    std::size_t index = 0;   // sequences: the next element's index
    std::string key;         // maps: the key whose value comes next ("" for a complex key)
    std::map<std::string, YAML::Mark> keys;  // maps: the scalar keys seen, where first seen
  };

  // Every node starts here (a scalar, an alias or a collection), before a collection's frame is
  // pushed: as a map's key it is checked against the map's keys seen so far.
  void node(const YAML::Mark& mark, const std::string& scalar, bool is_scalar) {
    if (frames_.empty()) return;
    Frame& f = frames_.back();
    if (!f.is_map) {
      ++f.index;
      return;
    }
    if (!f.expect_key) {
      f.expect_key = true;
      return;
    }
    f.expect_key = false;
    f.key = is_scalar ? scalar : "";
    if (!is_scalar) return;  // a complex key or an alias: compared by yaml-cpp only
    const auto [it, fresh] = f.keys.emplace(scalar, mark);
    if (fresh) return;
    const YAML::Mark& first = it->second;
    std::string also = "line " + std::to_string(first.line + 1);
    if (first.line == mark.line) also += ", column " + std::to_string(first.column + 1);
    throw ParseError(name_ + ":" + std::to_string(mark.line + 1) + ": key '" + path(scalar) +
                     "' appears twice in this mapping (also " + also + ")");
  }

  // The dotted path of a key in the innermost map, e.g. "predictor.dt_s" or "maps[2].file".
  std::string path(const std::string& leaf) const {
    std::string p;
    for (std::size_t i = 0; i + 1 < frames_.size(); ++i) {
      const Frame& f = frames_[i];
      if (f.is_map)
        p += (p.empty() ? "" : ".") + f.key;
      else
        p += "[" + std::to_string(f.index - 1) + "]";
    }
    return p + (p.empty() ? "" : ".") + leaf;
  }

  std::string name_;
  std::vector<Frame> frames_;
};

void checkDuplicateKeys(const std::string& text, const std::string& name) {
  std::istringstream in(text);
  YAML::Parser parser(in);
  DuplicateKeyCheck check(name);
  parser.HandleNextDocument(check);
}

}  // namespace

YAML::Node loadYamlString(const std::string& text, const std::string& name) {
  checkDepth(text, name);
  try {
    YAML::Node root = YAML::Load(text);
    checkDuplicateKeys(text, name);
    return root;
  } catch (const YAML::Exception& e) {
    throw ParseError(name + ":" + std::to_string(e.mark.line + 1) + ": malformed YAML (" + e.msg +
                     ")");
  }
}

std::string readYamlFile(const std::string& path) {
  // A folder opens and reads as nothing: an empty config, every key at its default (`lhmp train
  // --config /tmp` trained 100 epochs of the defaults).
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw IoError(path + ": is a directory, not a YAML file");
  // Configs, manifests and map_server files are small: 16 MiB bounds /dev/zero or a 100 MB
  // list (which took 3.8 GB before any key was checked).
  std::string text = readWholeFile(path, std::size_t{16} << 20);
  // An empty file (or only comments) is no config: a file cut to nothing ran every default
  // silently.
  const YAML::Node root = loadYamlString(text, path);
  if (!root || root.IsNull())
    throw ParseError(path +
                     ": an empty YAML file (no keys, only comments or nothing); give its "
                     "keys, or leave the file out for the defaults");
  return text;
}

YAML::Node loadYamlFile(const std::string& path) {
  return loadYamlString(readYamlFile(path), path);
}

void requireMap(const YAML::Node& node, const std::string& file, const std::string& key) {
  if (!node || !node.IsMap())
    throw ParseError(file + ": " + key + " must be a mapping of keys to values");
}

void checkKeys(const YAML::Node& node, const std::string& file, const std::string& prefix,
               std::initializer_list<const char*> known) {
  for (const auto& kv : node) {
    const std::string k = kv.first.as<std::string>();
    const bool ok = std::any_of(known.begin(), known.end(), [&](const char* n) { return k == n; });
    if (!ok) {
      std::string list;
      for (const char* n : known) list += (list.empty() ? "" : ", ") + std::string(n);
      throw ParseError(file + ":" + std::to_string(kv.first.Mark().line + 1) + ": unknown key '" +
                       prefix + k + "'; known keys: " + list);
    }
  }
}

std::string applyPresetKey(const YAML::Node& root, const std::string& file,
                           const std::function<void(const std::string&)>& apply) {
  const YAML::Node p = root["preset"];
  if (!p) return "";
  std::string name;
  try {
    name = p.as<std::string>();
  } catch (const YAML::Exception&) {
    name = "(not a name)";
  }
  try {
    apply(name);
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(file + ":" + std::to_string(p.Mark().line + 1) + ": " + e.what());
  }
  return name;
}

}  // namespace lhmp::io
