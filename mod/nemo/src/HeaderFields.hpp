#pragma once
// Typed reads of the JSON header of a NeMo file (model or checkpoint): a missing field or one of
// the wrong type is a ParseError naming the file and the field ("a.nemo: NeMo header field
// 'network.grid_height' = "80"; must be an integer"), never nlohmann's text.

#include <cmath>
#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>

#include "lhmp/mod/Error.hpp"

namespace lhmp::nemo::detail {

class HeaderFields {
 public:
  using Json = nlohmann::json;
  // where: "<file>: "; prefix: the object's name in messages ("network", "" for the top level).
  HeaderFields(const Json& object, std::string where, std::string prefix)
      : j_(object), where_(std::move(where)), prefix_(std::move(prefix)) {
    if (!j_.is_object())
      throw ParseError(where_ + "NeMo header field '" + prefix_ + "' = " + shown(j_) +
                       "; must be an object");
  }

  bool has(const char* key) const { return j_.contains(key); }

  const Json& at(const char* key) const {
    const auto it = j_.find(key);
    if (it == j_.end()) throw ParseError(where_ + "NeMo header has no field '" + name(key) + "'");
    return *it;
  }
  HeaderFields object(const char* key) const { return HeaderFields(at(key), where_, name(key)); }

  // An integer in [lo, hi] (a JSON integer: 3.0 and 924.5 are refused).
  std::int64_t integer(const char* key, std::int64_t lo = std::numeric_limits<std::int64_t>::min(),
                       std::int64_t hi = std::numeric_limits<std::int64_t>::max()) const {
    const Json& v = at(key);
    bool ok = v.is_number_integer();
    std::int64_t x = 0;
    if (ok && v.is_number_unsigned()) {
      const auto u = v.get<std::uint64_t>();
      ok = u <= static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max());
      x = static_cast<std::int64_t>(u);
    } else if (ok) {
      x = v.get<std::int64_t>();
    }
    if (!ok || x < lo || x > hi)
      fail(key, v,
           "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return x;
  }
  int integer32(const char* key, int lo = std::numeric_limits<int>::min(),
                int hi = std::numeric_limits<int>::max()) const {
    return static_cast<int>(integer(key, lo, hi));
  }
  std::uint64_t unsignedInteger(const char* key) const {
    const Json& v = at(key);
    if (!v.is_number_unsigned()) fail(key, v, "must be an integer ≥ 0");
    return v.get<std::uint64_t>();
  }
  // A finite number.
  double number(const char* key) const {
    const Json& v = at(key);
    if (!v.is_number() || !std::isfinite(v.get<double>())) fail(key, v, "must be a finite number");
    return v.get<double>();
  }
  // A finite number, or null (written for "none yet").
  double numberOr(const char* key, double if_null) const {
    return at(key).is_null() ? if_null : number(key);
  }
  std::string text(const char* key) const {
    const Json& v = at(key);
    if (!v.is_string()) fail(key, v, "must be a string");
    return v.get<std::string>();
  }
  bool flag(const char* key) const {
    const Json& v = at(key);
    if (!v.is_boolean()) fail(key, v, "must be true or false");
    return v.get<bool>();
  }
  const Json& array(const char* key) const {
    const Json& v = at(key);
    if (!v.is_array()) fail(key, v, "must be an array");
    return v;
  }

  [[noreturn]] void fail(const char* key, const Json& v, const std::string& rule) const {
    throw ParseError(where_ + "NeMo header field '" + name(key) + "' = " + shown(v) + "; " + rule);
  }
  std::string name(const char* key) const {
    return prefix_.empty() ? std::string(key) : prefix_ + "." + key;
  }

 private:
  static std::string shown(const Json& v) {
    std::string s = v.dump();
    if (s.size() > 60) s = s.substr(0, 57) + "...";
    return s;
  }
  const Json& j_;
  std::string where_, prefix_;
};

}  // namespace lhmp::nemo::detail
