#pragma once
// One shape for every option check: "section.key = value; rule" (e.g. "predictor.dt_s = -0.1; must
// be finite and > 0"), numbers printed by formatNumber. A Rule is a value's range, finiteness or a
// named predicate; options structs name one per field (lhmp/io/ConfigBinding.hpp) and validate()
// applies them, plus cross-field checks through lhmp::validate::require.

#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <type_traits>
#include <utility>

#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/Format.hpp"

namespace lhmp {

/// A rule on one numeric value. Built by the factories below; `text(integral)` is the rule as the
/// message states it ("must be in [0, 1)", "must be finite and > 0", "must be >= 1").
class Rule {
 public:
  Rule() = default;  ///< any value

  static Rule finite() {
    Rule r;
    r.finite_ = true;
    return r;
  }
  /// finite and > lo (integers: > lo).
  static Rule greaterThan(double lo) { return bounded(lo, true, kInf, false); }
  static Rule positive() { return greaterThan(0.0); }
  /// finite and >= lo (integers: >= lo).
  static Rule atLeast(double lo) { return bounded(lo, false, kInf, false); }
  static Rule nonNegative() { return atLeast(0.0); }
  /// lo <= v <= hi; closedOpen: lo <= v < hi; openClosed: lo < v <= hi.
  static Rule closed(double lo, double hi) { return bounded(lo, false, hi, false); }
  static Rule closedOpen(double lo, double hi) { return bounded(lo, false, hi, true); }
  static Rule openClosed(double lo, double hi) { return bounded(lo, true, hi, false); }
  /// A named predicate: `rule` is the text after "must be ", e.g. equalTo(0) = "must be 0".
  static Rule equalTo(double v) {
    Rule r = closed(v, v);
    r.equal_ = true;
    return r;
  }

  /// A lower-bounded rule that also accepts +inf (e.g. a condition-number cap: "must be > 1").
  Rule orInfinite() const {
    Rule r = *this;
    r.finite_ = false;
    return r;
  }
  /// A reason appended to the rule text in parentheses ("must be >= 1 (OMPL ignores 0)").
  Rule because(std::string why) const {
    Rule r = *this;
    r.why_ = std::move(why);
    return r;
  }

  bool any() const { return !finite_ && !has_lo_ && !has_hi_; }
  bool ok(double v) const {
    if (std::isnan(v)) return any();
    if (finite_ && !std::isfinite(v)) return false;
    if (has_lo_ && (lo_open_ ? !(v > lo_) : !(v >= lo_))) return false;
    if (has_hi_ && (hi_open_ ? !(v < hi_) : !(v <= hi_))) return false;
    return true;
  }
  /// "must be ..." as the message states it; integral fields leave out "finite and".
  std::string text(bool integral = false) const {
    std::string t;
    if (equal_)
      t = "must be " + bound(lo_);
    else if (has_lo_ && has_hi_)
      t = std::string("must be in ") + (lo_open_ ? "(" : "[") + bound(lo_) + ", " + bound(hi_) +
          (hi_open_ ? ")" : "]");
    else if (has_lo_)
      t = std::string("must be ") + (finite_ && !integral ? "finite and " : "") +
          (lo_open_ ? "> " : ">= ") + bound(lo_);
    else if (finite_)
      t = "must be finite";
    else
      t = "any value";
    if (!why_.empty()) t += " (" + why_ + ")";
    return t;
  }

 private:
  static constexpr double kInf = std::numeric_limits<double>::infinity();
  // A bound as the rule states it: integral bounds as integers ("[1, 100000]", not "1e+05").
  static std::string bound(double v) {
    if (v == std::floor(v) && std::abs(v) < 1e15) return std::to_string(static_cast<long long>(v));
    return formatNumber(v);
  }
  static Rule bounded(double lo, bool lo_open, double hi, bool hi_open) {
    Rule r;
    r.finite_ = true;
    r.has_lo_ = std::isfinite(lo);
    r.lo_ = lo;
    r.lo_open_ = lo_open;
    r.has_hi_ = std::isfinite(hi);
    r.hi_ = hi;
    r.hi_open_ = hi_open;
    return r;
  }
  bool finite_ = false, has_lo_ = false, has_hi_ = false, lo_open_ = false, hi_open_ = false;
  bool equal_ = false;
  double lo_ = 0.0, hi_ = 0.0;
  std::string why_;
};

namespace validate {

/// A value as messages show it: numbers by formatNumber, integers as integers, booleans as
/// true/false, text in single quotes.
inline std::string show(double v) { return formatNumber(v); }
inline std::string show(bool v) { return v ? "true" : "false"; }
inline std::string show(const std::string& v) { return "'" + v + "'"; }
inline std::string show(const char* v) { return show(std::string(v)); }
template <class T, std::enable_if_t<std::is_integral_v<T> && !std::is_same_v<T, bool>, int> = 0>
std::string show(T v) {
  return std::to_string(v);
}

/// The one message shape: "key = value; rule" (key is the dotted path, e.g. "predictor.dt_s").
inline std::string message(const std::string& key, const std::string& shown_value,
                           const std::string& rule) {
  return key + " = " + shown_value + "; " + rule;
}

/// Throws InvalidArgument "key = value; rule" unless ok.
template <class V>
void require(bool ok, const std::string& key, const V& value, const std::string& rule) {
  if (!ok) throw InvalidArgument(message(key, show(value), rule));
}

/// Throws InvalidArgument "key = value; <rule text>" unless the rule accepts the value.
template <class V>
void check(const std::string& key, V value, const Rule& rule) {
  constexpr bool integral = std::is_integral_v<V>;
  if (!rule.ok(static_cast<double>(value)))
    throw InvalidArgument(message(key, show(value), rule.text(integral)));
}

}  // namespace validate
}  // namespace lhmp
