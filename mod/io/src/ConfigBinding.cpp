#include "lhmp/io/ConfigBinding.hpp"

#include <cctype>

#include "lhmp/mod/Format.hpp"

namespace lhmp::io {

void ConfigMarks::add(const std::string& key, const YAML::Node& node) {
  const auto m = node.Mark();
  if (!m.is_null()) lines_[key] = m.line + 1;
}

std::string ConfigMarks::where(const std::string& source, const std::string& message) const {
  std::size_t best = 0;
  int line = 0;
  for (const auto& [key, l] : lines_)
    if (key.size() > best && message.compare(0, key.size(), key) == 0 &&
        message.compare(key.size(), 3, " = ") == 0) {
      best = key.size();
      line = l;
    }
  return best ? source + ":" + std::to_string(line) + ": " : source + ": ";
}

void checkWithMarks(const std::function<void()>& check, const std::string& source,
                    const ConfigMarks& marks) {
  try {
    check();
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(marks.where(source, e.what()) + e.what());
  }
}

namespace detail {

std::string join(const std::string& prefix, const std::string& key) {
  return prefix.empty() ? key : prefix + "." + key;
}

std::string at(const std::string& source, const YAML::Node& node) {
  const auto m = node.Mark();
  if (m.is_null()) return source + ": ";
  return source + ":" + std::to_string(m.line + 1) + ": ";
}

std::string shown(const YAML::Node& node) {
  if (!node || node.IsNull()) return "(nothing)";
  if (node.IsScalar()) return "'" + node.Scalar() + "'";
  if (node.IsSequence()) return "(a list)";
  return "(a mapping)";
}

void typeError(const Ctx& ctx, const YAML::Node& node, const std::string& key,
               const std::string& rule) {
  throw ParseError(at(ctx.source, node) + validate::message(key, shown(node), rule));
}

void requireMapping(const Ctx& ctx, const YAML::Node& node, const std::string& key) {
  if (!node || node.IsNull() || node.IsMap()) return;
  throw ParseError(at(ctx.source, node) + (key.empty() ? std::string("the top level") : key) +
                   " = " + shown(node) + "; must be a mapping of keys to values");
}

void unknownKey(const Ctx& ctx, const YAML::Node& key_node, const std::string& prefix,
                const std::vector<std::string>& known) {
  std::string list;
  for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
  throw ParseError(at(ctx.source, key_node) + "unknown key '" + join(prefix, key_node.Scalar()) +
                   "'; known keys: " + list);
}

void missingKey(const Ctx& ctx, const std::string& key) {
  throw ParseError(ctx.source + ": missing key '" + key + "'; it is required");
}

std::string yamlNumber(double v) {
  if (std::isnan(v)) return ".nan";
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  return formatNumber(v);
}

std::string yamlString(const std::string& s) {
  const bool plain =
      !s.empty() && s != "~" && s != "null" && s != "true" && s != "false" &&
      std::all_of(s.begin(), s.end(),
                  [](char c) {
                    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' ||
                           c == '.' || c == '/' || c == '$' || c == '{' || c == '}';
                  }) &&
      s.front() != '-' && s.front() != '{' && !std::isdigit(static_cast<unsigned char>(s.front()));
  if (plain) return s;
  std::string q = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') q += '\\';
    if (c == '\n') {
      q += "\\n";
      continue;
    }
    q += c;
  }
  return q + "\"";
}

double readDouble(const Ctx& ctx, const YAML::Node& v, const std::string& key) {
  if (!v.IsScalar()) typeError(ctx, v, key, "must be a number");
  try {
    return v.as<double>();
  } catch (const YAML::Exception&) {
    typeError(ctx, v, key, "must be a number");
  }
}

bool readBool(const Ctx& ctx, const YAML::Node& v, const std::string& key) {
  if (!v.IsScalar()) typeError(ctx, v, key, "must be true or false");
  try {
    return v.as<bool>();
  } catch (const YAML::Exception&) {
    typeError(ctx, v, key, "must be true or false");
  }
}

std::string readString(const Ctx& ctx, const YAML::Node& v, const std::string& key) {
  if (!v.IsScalar()) typeError(ctx, v, key, "must be a single value");
  return v.Scalar();
}

std::vector<double> readNumbers(const Ctx& ctx, const YAML::Node& v, const std::string& key) {
  if (!v.IsSequence()) typeError(ctx, v, key, "must be a list of numbers");
  std::vector<double> out;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!v[i].IsScalar()) typeError(ctx, v, key, "must be a list of numbers");
    try {
      out.push_back(v[i].as<double>());
    } catch (const YAML::Exception&) {
      typeError(ctx, v, key, "must be a list of numbers");
    }
  }
  return out;
}

long double readInteger(const Ctx& ctx, const YAML::Node& v, const std::string& key, long double lo,
                        long double hi) {
  const std::string rule = lo >= 0 ? "must be a non-negative integer" : "must be an integer";
  if (!v.IsScalar()) typeError(ctx, v, key, rule);
  const std::string& text = v.Scalar();
  // Exact for every 64-bit integer written as one; an integral number (1e3, 10.0) as well.
  try {
    if (lo < 0) {
      const long long i = v.as<long long>();
      if (i >= lo && i <= hi) return static_cast<long double>(i);
      typeError(ctx, v, key, rule);
    }
    if (!text.empty() && text.front() != '-') {
      const unsigned long long u = v.as<unsigned long long>();
      if (u <= hi) return static_cast<long double>(u);
      typeError(ctx, v, key, rule);
    }
  } catch (const YAML::Exception&) {
  }
  double d = 0.0;
  try {
    d = v.as<double>();
  } catch (const YAML::Exception&) {
    typeError(ctx, v, key, rule);
  }
  if (!(std::isfinite(d) && d == std::floor(d) && d >= lo && d <= hi)) typeError(ctx, v, key, rule);
  return static_cast<long double>(d);
}

}  // namespace detail
}  // namespace lhmp::io
