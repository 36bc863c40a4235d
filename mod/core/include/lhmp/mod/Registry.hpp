#pragma once
// A registry of named factories (map backends, file formats). Throws on unknown or duplicate names
// and lists the known ones in the message.

#include <map>
#include <string>
#include <vector>

#include "lhmp/mod/Error.hpp"

namespace lhmp {

template <class Factory>
class Registry {
 public:
  explicit Registry(std::string what) : what_(std::move(what)) {}

  /// Adds a factory under name. Throws InvalidArgument if the name is empty or already taken.
  void add(const std::string& name, Factory factory) {
    if (name.empty()) throw InvalidArgument(what_ + " registry: empty name");
    if (!entries_.emplace(name, std::move(factory)).second)
      throw InvalidArgument(what_ + " registry: '" + name + "' is already registered");
  }

  bool contains(const std::string& name) const { return entries_.count(name) != 0; }

  /// The factory under name. Throws InvalidArgument naming the known names if there is none.
  const Factory& get(const std::string& name) const {
    const auto it = entries_.find(name);
    if (it == entries_.end())
      throw InvalidArgument("unknown " + what_ + " '" + name + "'; known: " + knownList());
    return it->second;
  }

  std::vector<std::string> names() const {
    std::vector<std::string> out;
    for (const auto& [k, v] : entries_) out.push_back(k);
    return out;
  }

  std::string knownList() const {
    std::string s;
    for (const auto& [k, v] : entries_) s += (s.empty() ? "" : ", ") + k;
    return s.empty() ? "(none)" : s;
  }

 private:
  std::string what_;
  std::map<std::string, Factory> entries_;
};

}  // namespace lhmp
