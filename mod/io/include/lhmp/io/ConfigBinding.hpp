#pragma once
// One way to read, check and write options: each options struct lists its fields ONCE (key, member,
// doc, rule), and that list drives
//   - the YAML read (absent keys keep the struct's current value, unknown keys are a ParseError
//     "file:line: unknown key 'section.key'; known keys: a, b, c"),
//   - the rule checks of validate() ("section.key = value; rule", lhmp/mod/Validate.hpp),
//   - toYaml (the effective config written next to outputs), a key/value visit for JSON echoes,
//   - and the Markdown rows of a docs table.
// Adding an option is one line in the struct's field list plus its test (configs/README.md).
//
//   const io::Fields<StefOptions>& StefOptions::fields() {
//     static const auto f = io::Fields<StefOptions>("stef")
//         .field("cell_size_m", &StefOptions::cell_size_m, "cell size [m]", Rule::positive())
//         .field("order", &StefOptions::order, "FreMEn order", Rule::atLeast(0));
//     return f;
//   }
//
// Errors: a value of the wrong type (text for a number, 2.5 for an integer, a list for a number)
// and an unknown or missing key are ParseErrors; a value breaking its rule, or an enum-valued key
// naming no choice, is an InvalidArgument. Every message names the file and line (where yaml-cpp
// gives one), the dotted key, the value and the rule.

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/Validate.hpp"

namespace lhmp::io {

/// A value as a JSON echo sees it.
using ConfigValue =
    std::variant<bool, long long, unsigned long long, double, std::string, std::vector<double>>;
/// Called once per key with its path (section names, then the key) and value.
using ConfigVisitor =
    std::function<void(const std::vector<std::string>& path, const ConfigValue& value)>;

/// Names and values of an enum-valued key, in the order messages list them.
template <class E>
using Choices = std::vector<std::pair<std::string, E>>;

/// "a, b, c": the names of the choices.
template <class E>
std::string choiceNames(const Choices<E>& choices) {
  std::string s;
  for (const auto& c : choices) s += (s.empty() ? "" : ", ") + c.first;
  return s;
}
/// The value named `name`; throws InvalidArgument "key = 'name'; must be one of a, b, c".
template <class E>
E parseChoice(const Choices<E>& choices, const std::string& name, const std::string& key) {
  for (const auto& c : choices)
    if (c.first == name) return c.second;
  throw InvalidArgument(
      validate::message(key, validate::show(name), "must be one of " + choiceNames(choices)));
}
/// The name of `value` ("?" if it is none of the choices).
template <class E>
std::string choiceName(const Choices<E>& choices, const E& value) {
  for (const auto& c : choices)
    if (c.second == value) return c.first;
  return "?";
}

/// Where each key read stood in its file (dotted key → line), so that validate()'s messages, which
/// start with the key, gain "file:line: ".
class ConfigMarks {
 public:
  void add(const std::string& key, const YAML::Node& node);
  /// "source:line: " for the longest recorded key that `message` starts with ("key = ..."), else
  /// "source: ".
  std::string where(const std::string& source, const std::string& message) const;

 private:
  std::map<std::string, int> lines_;
};

/// Runs `check` (a validate() call); an InvalidArgument it throws gains "source:line: " (the line
/// of the key it names, where `marks` has it).
void checkWithMarks(const std::function<void()>& check, const std::string& source,
                    const ConfigMarks& marks);

namespace detail {

struct Ctx {
  const std::string& source;
  ConfigMarks* marks;
};

std::string join(const std::string& prefix, const std::string& key);
/// "source:line: " of a node (or "source: " without a mark).
std::string at(const std::string& source, const YAML::Node& node);
/// How a YAML value is shown in a type error: 'text', or (a list) / (a mapping) / (nothing).
std::string shown(const YAML::Node& node);
[[noreturn]] void typeError(const Ctx& ctx, const YAML::Node& node, const std::string& key,
                            const std::string& rule);
/// Throws ParseError unless `node` is absent, null or a mapping.
void requireMapping(const Ctx& ctx, const YAML::Node& node, const std::string& key);
[[noreturn]] void unknownKey(const Ctx& ctx, const YAML::Node& key_node, const std::string& prefix,
                             const std::vector<std::string>& known);
[[noreturn]] void missingKey(const Ctx& ctx, const std::string& key);
/// A number as YAML text that reads back to the same double (.inf, -.inf, .nan for non-finite).
std::string yamlNumber(double v);
/// A string as a YAML scalar: plain when safe, double-quoted otherwise.
std::string yamlString(const std::string& s);
double readDouble(const Ctx& ctx, const YAML::Node& v, const std::string& key);
bool readBool(const Ctx& ctx, const YAML::Node& v, const std::string& key);
std::string readString(const Ctx& ctx, const YAML::Node& v, const std::string& key);
std::vector<double> readNumbers(const Ctx& ctx, const YAML::Node& v, const std::string& key);
/// An integer in [lo, hi]: written as an integer, or as a number with an integral value (1e3).
long double readInteger(const Ctx& ctx, const YAML::Node& v, const std::string& key, long double lo,
                        long double hi);

template <class T>
T readValue(const Ctx& ctx, const YAML::Node& v, const std::string& key) {
  if constexpr (std::is_same_v<T, bool>)
    return readBool(ctx, v, key);
  else if constexpr (std::is_integral_v<T>)
    return static_cast<T>(readInteger(ctx, v, key,
                                      static_cast<long double>(std::numeric_limits<T>::min()),
                                      static_cast<long double>(std::numeric_limits<T>::max())));
  else if constexpr (std::is_floating_point_v<T>)
    return static_cast<T>(readDouble(ctx, v, key));
  else if constexpr (std::is_same_v<T, std::string>)
    return readString(ctx, v, key);
  else {
    static_assert(std::is_same_v<T, std::vector<double>>, "unsupported option type");
    return readNumbers(ctx, v, key);
  }
}

template <class T>
std::string yamlText(const T& v) {
  if constexpr (std::is_same_v<T, bool>)
    return v ? "true" : "false";
  else if constexpr (std::is_integral_v<T>)
    return std::to_string(v);
  else if constexpr (std::is_floating_point_v<T>)
    return yamlNumber(static_cast<double>(v));
  else if constexpr (std::is_same_v<T, std::string>)
    return yamlString(v);
  else {
    std::string s = "[";
    for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + yamlNumber(v[i]);
    return s + "]";
  }
}

/// The value as messages show it.
template <class T>
std::string shownValue(const T& v) {
  if constexpr (std::is_same_v<T, std::vector<double>>)
    return yamlText(v);
  else
    return validate::show(v);
}

template <class T>
ConfigValue toConfigValue(const T& v) {
  if constexpr (std::is_same_v<T, bool>)
    return v;
  else if constexpr (std::is_integral_v<T> && std::is_signed_v<T>)
    return static_cast<long long>(v);
  else if constexpr (std::is_integral_v<T>)
    return static_cast<unsigned long long>(v);
  else if constexpr (std::is_floating_point_v<T>)
    return static_cast<double>(v);
  else
    return v;
}

template <class T>
std::string typeName() {
  if constexpr (std::is_same_v<T, bool>)
    return "true/false";
  else if constexpr (std::is_integral_v<T>)
    return "integer";
  else if constexpr (std::is_floating_point_v<T>)
    return "number";
  else if constexpr (std::is_same_v<T, std::string>)
    return "text";
  else
    return "list of numbers";
}

}  // namespace detail

/// The field list of options struct S: one section of a config (`section` names it in messages
/// and, when nested, is its key in the parent).
template <class S>
class Fields {
 public:
  explicit Fields(std::string section = "") : section_(std::move(section)) {}
  const std::string& section() const { return section_; }

  /// A scalar key (double, an integer type, bool, std::string) or a list of numbers
  /// (std::vector<double>); `rule` applies to numbers (every element of a list).
  template <class T>
  Fields& field(const char* key, T S::*member, const char* doc, Rule rule = {}) {
    Entry e = base(key, doc);
    constexpr bool numeric = std::is_arithmetic_v<T> && !std::is_same_v<T, bool>;
    constexpr bool integral = std::is_integral_v<T>;
    e.type = detail::typeName<T>();
    if constexpr (numeric || std::is_same_v<T, std::vector<double>>)
      if (!rule.any()) e.rule = rule.text(integral);
    e.read = [member, k = std::string(key)](const YAML::Node& node, const detail::Ctx& ctx,
                                            const std::string& prefix, S& s) {
      const YAML::Node v = node[k];
      if (!v) return false;
      const std::string path = detail::join(prefix, k);
      if (ctx.marks) ctx.marks->add(path, v);
      s.*member = detail::readValue<T>(ctx, v, path);
      return true;
    };
    e.check = [member, rule, k = std::string(key)](const S& s, const std::string& prefix) {
      if constexpr (numeric) {
        validate::check(detail::join(prefix, k), s.*member, rule);
      } else if constexpr (std::is_same_v<T, std::vector<double>>) {
        const auto& v = s.*member;
        for (std::size_t i = 0; i < v.size(); ++i)
          if (!rule.ok(v[i]))
            throw InvalidArgument(validate::message(detail::join(prefix, k), detail::yamlText(v),
                                                    "each " + rule.text()));
      }
    };
    e.text = [member](const S& s) { return detail::yamlText(s.*member); };
    e.value = [member](const S& s) { return detail::toConfigValue(s.*member); };
    entries_.push_back(std::move(e));
    return *this;
  }

  /// An optional number: unset means "derived" (`shown` gives the value written and echoed).
  template <class T>
  Fields& field(const char* key, std::optional<T> S::*member, const char* doc, Rule rule,
                T (*shown)(const S&)) {
    Entry e = base(key, doc);
    e.type = detail::typeName<T>();
    if (!rule.any()) e.rule = rule.text(std::is_integral_v<T>);
    e.read = [member, k = std::string(key)](const YAML::Node& node, const detail::Ctx& ctx,
                                            const std::string& prefix, S& s) {
      const YAML::Node v = node[k];
      if (!v) return false;
      const std::string path = detail::join(prefix, k);
      if (ctx.marks) ctx.marks->add(path, v);
      s.*member = detail::readValue<T>(ctx, v, path);
      return true;
    };
    e.check = [member, rule, k = std::string(key)](const S& s, const std::string& prefix) {
      if (s.*member) validate::check(detail::join(prefix, k), *(s.*member), rule);
    };
    e.text = [shown](const S& s) { return detail::yamlText(shown(s)); };
    e.value = [shown](const S& s) { return detail::toConfigValue(shown(s)); };
    entries_.push_back(std::move(e));
    return *this;
  }

  /// An enum-valued key (or a string with a fixed set of values): the YAML text is one of the
  /// choices' names.
  template <class E>
  Fields& choice(const char* key, E S::*member, const char* doc, Choices<E> choices) {
    Entry e = base(key, doc);
    e.type = "text";
    e.rule = "one of " + choiceNames(choices);
    e.read = [member, choices, k = std::string(key)](const YAML::Node& node, const detail::Ctx& ctx,
                                                     const std::string& prefix, S& s) {
      const YAML::Node v = node[k];
      if (!v) return false;
      const std::string path = detail::join(prefix, k);
      if (ctx.marks) ctx.marks->add(path, v);
      const std::string text = detail::readString(ctx, v, path);
      try {
        s.*member = parseChoice(choices, text, path);
      } catch (const InvalidArgument& err) {
        throw InvalidArgument(detail::at(ctx.source, v) + err.what());
      }
      return true;
    };
    e.check = [member, choices, k = std::string(key)](const S& s, const std::string& prefix) {
      for (const auto& c : choices)
        if (c.second == s.*member) return;
      throw InvalidArgument(validate::message(detail::join(prefix, k), "?",
                                              "must be one of " + choiceNames(choices)));
    };
    e.text = [member, choices](const S& s) { return choiceName(choices, s.*member); };
    e.value = [member, choices](const S& s) { return ConfigValue(choiceName(choices, s.*member)); };
    entries_.push_back(std::move(e));
    return *this;
  }

  /// A fixed-length list of numbers stored in separate members, e.g. origin: [x, y, yaw];
  /// `names` are the elements' names in messages ("[x, y, yaw]"), `rules` their rules (empty: any),
  /// checked as "key[i] = value; rule".
  Fields& tuple(const char* key, std::vector<double S::*> members, const char* doc,
                std::vector<std::string> names, std::vector<Rule> rules = {}) {
    Entry e = base(key, doc);
    std::string shape = "[";
    for (std::size_t i = 0; i < names.size(); ++i) shape += (i ? ", " : "") + names[i];
    shape += "]";
    e.type = "list " + shape;
    e.read = [members, shape, k = std::string(key)](const YAML::Node& node, const detail::Ctx& ctx,
                                                    const std::string& prefix, S& s) {
      const YAML::Node v = node[k];
      if (!v) return false;
      const std::string path = detail::join(prefix, k);
      if (ctx.marks) ctx.marks->add(path, v);
      if (!v.IsSequence() || v.size() != members.size())
        detail::typeError(ctx, v, path, "must be a list " + shape);
      for (std::size_t i = 0; i < members.size(); ++i) {
        const std::string item = path + "[" + std::to_string(i) + "]";
        if (ctx.marks) ctx.marks->add(item, v);
        s.*(members[i]) = detail::readDouble(ctx, v[i], item);
      }
      return true;
    };
    e.check = [members, rules, k = std::string(key)](const S& s, const std::string& prefix) {
      for (std::size_t i = 0; i < members.size() && i < rules.size(); ++i)
        validate::check(detail::join(prefix, k) + "[" + std::to_string(i) + "]", s.*(members[i]),
                        rules[i]);
    };
    e.text = [members](const S& s) {
      std::vector<double> v;
      for (auto m : members) v.push_back(s.*m);
      return detail::yamlText(v);
    };
    e.value = [members](const S& s) {
      std::vector<double> v;
      for (auto m : members) v.push_back(s.*m);
      return ConfigValue(v);
    };
    entries_.push_back(std::move(e));
    return *this;
  }

  /// A nested section `sub.section():` read into member `member`.
  template <class Sub>
  Fields& section(Sub S::*member, const Fields<Sub>& sub) {
    return nest(sub, [member](S& s) -> Sub& { return s.*member; });
  }
  /// An optional nested section: present in `s` exactly when its key is in the file (written and
  /// checked only when present).
  template <class Sub>
  Fields& section(std::optional<Sub> S::*member, const Fields<Sub>& sub) {
    Entry e;
    e.key = sub.section_;
    e.is_section = true;
    e.read = [sub, member](const YAML::Node& node, const detail::Ctx& ctx,
                           const std::string& prefix, S& s) {
      const YAML::Node v = node[sub.section_];
      if (!v) return false;
      if (!(s.*member)) (s.*member).emplace();
      sub.readAt(v, ctx, detail::join(prefix, sub.section_), *(s.*member));
      return true;
    };
    e.check = [sub, member](const S& s, const std::string& prefix) {
      if (s.*member) sub.checkAt(*(s.*member), detail::join(prefix, sub.section_));
    };
    e.yaml = [sub, member](const S& s, int indent, std::string& out) {
      if (!(s.*member)) return;
      out += std::string(indent, ' ') + sub.section_ + ":\n";
      sub.yamlAt(*(s.*member), indent + 2, out);
    };
    e.visit = [sub, member](const S& s, std::vector<std::string>& path, const ConfigVisitor& fn) {
      if (!(s.*member)) return;
      path.push_back(sub.section_);
      sub.visitAt(*(s.*member), path, fn);
      path.pop_back();
    };
    e.docs = [sub](const S&, const std::string& prefix, std::string& out) {
      sub.docsAt(Sub{}, detail::join(prefix, sub.section_), out);
    };
    entries_.push_back(std::move(e));
    return *this;
  }
  /// A nested section whose keys are fields of S itself (e.g. `mean_shift:` inside `cliff:`).
  Fields& group(const Fields<S>& sub) {
    return nest(sub, [](S& s) -> S& { return s; });
  }
  /// The fields of member `member` at this level, as if listed here.
  template <class Sub>
  Fields& embed(Sub S::*member, const Fields<Sub>& sub) {
    for (const auto& se : sub.entries_) {
      Entry e;
      e.key = se.key;
      e.doc = se.doc;
      e.rule = se.rule;
      e.type = se.type;
      e.required = se.required;
      e.is_section = se.is_section;
      if (se.written_if)
        e.written_if = [member, f = se.written_if](const S& s) { return f(s.*member); };
      e.read = [member, r = se.read](const YAML::Node& n, const detail::Ctx& c,
                                     const std::string& p, S& s) { return r(n, c, p, s.*member); };
      e.check = [member, f = se.check](const S& s, const std::string& p) { f(s.*member, p); };
      if (se.text) e.text = [member, f = se.text](const S& s) { return f(s.*member); };
      if (se.value) e.value = [member, f = se.value](const S& s) { return f(s.*member); };
      if (se.yaml)
        e.yaml = [member, f = se.yaml](const S& s, int indent, std::string& out) {
          f(s.*member, indent, out);
        };
      if (se.visit)
        e.visit = [member, f = se.visit](const S& s, std::vector<std::string>& path,
                                         const ConfigVisitor& fn) { f(s.*member, path, fn); };
      if (se.docs)
        e.docs = [member, f = se.docs](const S& s, const std::string& p, std::string& out) {
          f(s.*member, p, out);
        };
      entries_.push_back(std::move(e));
    }
    return *this;
  }

  /// The key (or section) added last is written by toYaml and visited only when `pred(s)` holds
  /// (e.g. a section that means something for one `type` only); it is read and checked always.
  Fields& writtenIf(std::function<bool(const S&)> pred) {
    Entry& e = entries_.back();
    e.written_if = std::move(pred);
    return *this;
  }

  /// The key added last must be present.
  Fields& required() {
    entries_.back().required = true;
    return *this;
  }

  /// The keys of this section, in order.
  std::vector<std::string> keys() const {
    std::vector<std::string> k;
    for (const auto& e : entries_) k.push_back(e.key);
    return k;
  }

  /// Reads `node` (this section's mapping; absent or null = every default) into `s`: absent keys
  /// keep s's values. Throws ParseError / InvalidArgument as described above. Rules are not
  /// checked here: validate() checks them, and `marks` (if given) lets its messages name the line.
  void read(const YAML::Node& node, const std::string& source, S& s,
            ConfigMarks* marks = nullptr) const {
    const detail::Ctx ctx{source, marks};
    readAt(node, ctx, section_, s);
  }

  /// Checks every field's rule: throws InvalidArgument "section.key = value; rule".
  void check(const S& s) const { checkAt(s, section_); }

  /// The fields as YAML lines (nested sections indented by two more spaces).
  std::string toYaml(const S& s, int indent = 0) const {
    std::string out;
    yamlAt(s, indent, out);
    return out;
  }

  /// Calls fn(path, value) for every key, sections first-to-last as listed.
  void visit(const S& s, const ConfigVisitor& fn) const {
    std::vector<std::string> path;
    if (!section_.empty()) path.push_back(section_);
    visitAt(s, path, fn);
  }

  /// Markdown table rows "| `section.key` | default | rule | doc |", one per key, with the
  /// values of `defaults`.
  std::string docs(const S& defaults = S{}) const {
    std::string out;
    docsAt(defaults, section_, out);
    return out;
  }

 private:
  template <class>
  friend class Fields;

  struct Entry {
    std::string key, doc, rule, type;
    bool required = false, is_section = false;
    // Reads node[key] into s; returns whether the key was there.
    std::function<bool(const YAML::Node&, const detail::Ctx&, const std::string&, S&)> read;
    std::function<void(const S&, const std::string&)> check;
    std::function<std::string(const S&)> text;  // scalar keys: the YAML value text
    std::function<ConfigValue(const S&)> value;
    std::function<void(const S&, int, std::string&)> yaml;  // sections
    std::function<void(const S&, std::vector<std::string>&, const ConfigVisitor&)> visit;
    std::function<void(const S&, const std::string&, std::string&)> docs;
    std::function<bool(const S&)> written_if;  // empty: always
  };

  static Entry base(const char* key, const char* doc) {
    Entry e;
    e.key = key;
    e.doc = doc;
    return e;
  }

  template <class Sub, class Get>
  Fields& nest(const Fields<Sub>& sub, Get get) {
    Entry e;
    e.key = sub.section_;
    e.is_section = true;
    e.read = [sub, get](const YAML::Node& node, const detail::Ctx& ctx, const std::string& prefix,
                        S& s) {
      const YAML::Node v = node[sub.section_];
      if (!v) {
        sub.readAt(YAML::Node(), ctx, detail::join(prefix, sub.section_), get(s));
        return false;
      }
      sub.readAt(v, ctx, detail::join(prefix, sub.section_), get(s));
      return true;
    };
    e.check = [sub, get](const S& s, const std::string& prefix) {
      sub.checkAt(get(const_cast<S&>(s)), detail::join(prefix, sub.section_));
    };
    e.yaml = [sub, get](const S& s, int indent, std::string& out) {
      out += std::string(indent, ' ') + sub.section_ + ":\n";
      sub.yamlAt(get(const_cast<S&>(s)), indent + 2, out);
    };
    e.visit = [sub, get](const S& s, std::vector<std::string>& path, const ConfigVisitor& fn) {
      path.push_back(sub.section_);
      sub.visitAt(get(const_cast<S&>(s)), path, fn);
      path.pop_back();
    };
    e.docs = [sub, get](const S& s, const std::string& prefix, std::string& out) {
      sub.docsAt(get(const_cast<S&>(s)), detail::join(prefix, sub.section_), out);
    };
    entries_.push_back(std::move(e));
    return *this;
  }

  void readAt(const YAML::Node& node, const detail::Ctx& ctx, const std::string& prefix,
              S& s) const {
    detail::requireMapping(ctx, node, prefix);
    const bool have = node && node.IsMap();
    for (const auto& e : entries_) {
      const bool found = e.read(have ? node : YAML::Node(), ctx, prefix, s);
      if (!found && e.required) detail::missingKey(ctx, detail::join(prefix, e.key));
    }
    if (!have) return;
    for (const auto& kv : node) {
      const std::string k = kv.first.Scalar();
      if (std::none_of(entries_.begin(), entries_.end(),
                       [&](const Entry& e) { return e.key == k; }))
        detail::unknownKey(ctx, kv.first, prefix, keys());
    }
  }

  void checkAt(const S& s, const std::string& prefix) const {
    for (const auto& e : entries_) e.check(s, prefix);
  }

  void yamlAt(const S& s, int indent, std::string& out) const {
    for (const auto& e : entries_) {
      if (e.written_if && !e.written_if(s)) continue;
      if (e.yaml)
        e.yaml(s, indent, out);
      else
        out += std::string(indent, ' ') + e.key + ": " + e.text(s) + "\n";
    }
  }

  void visitAt(const S& s, std::vector<std::string>& path, const ConfigVisitor& fn) const {
    for (const auto& e : entries_) {
      if (e.written_if && !e.written_if(s)) continue;
      if (e.visit) {
        e.visit(s, path, fn);
      } else {
        path.push_back(e.key);
        fn(path, e.value(s));
        path.pop_back();
      }
    }
  }

  void docsAt(const S& s, const std::string& prefix, std::string& out) const {
    for (const auto& e : entries_) {
      if (e.docs) {
        e.docs(s, prefix, out);
        continue;
      }
      std::string rule = e.rule;
      if (e.required) rule += rule.empty() ? "required" : "; required";
      out += "| `" + detail::join(prefix, e.key) + "` | " + e.type + " | `" + e.text(s) + "` | " +
             rule + " | " + e.doc + " |\n";
    }
  }

  std::string section_;
  std::vector<Entry> entries_;
};

}  // namespace lhmp::io
