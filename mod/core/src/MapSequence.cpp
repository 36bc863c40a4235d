#include "lhmp/mod/MapSequence.hpp"

#include <algorithm>
#include <cmath>

#include "lhmp/mod/Error.hpp"

namespace lhmp {

MapSequence::MapSequence(TimeBase base, double utc_offset_h, std::vector<SequenceEntry> entries)
    : base_(base), utc_offset_h_(utc_offset_h), entries_(std::move(entries)) {
  if (entries_.empty()) throw InvalidArgument("MapSequence: needs at least one interval");
  if (!std::isfinite(utc_offset_h_) || std::abs(utc_offset_h_) > 24.0)
    throw InvalidArgument("MapSequence: utc_offset_h = " + std::to_string(utc_offset_h_) +
                          "; must be finite and within [-24, 24]");
  for (std::size_t i = 0; i < entries_.size(); ++i) {
    const auto& e = entries_[i];
    const std::string where = "MapSequence interval " + std::to_string(i) + " [" +
                              std::to_string(e.start) + ", " + std::to_string(e.end) + "): ";
    if (!e.map) throw InvalidArgument(where + "has no map");
    if (!std::isfinite(e.start) || !std::isfinite(e.end) || !(e.start < e.end))
      throw InvalidArgument(where + "start must be < end, both finite");
    if (base_ == TimeBase::kHourOfDay && (e.start < 0.0 || e.end > 24.0))
      throw InvalidArgument(where + "hours must lie within [0, 24]");
    for (std::size_t j = 0; j < i; ++j)
      if (e.start < entries_[j].end && entries_[j].start < e.end)
        throw InvalidArgument(where + "overlaps interval " + std::to_string(j));
  }
}

double MapSequence::position(double t_s) const {
  if (base_ == TimeBase::kAbsolute) return t_s;
  const double local = std::fmod(t_s + 3600.0 * utc_offset_h_, 86400.0);
  return (local < 0.0 ? local + 86400.0 : local) / 3600.0;
}

MapSequence::Resolution MapSequence::resolve(double t_s) const {
  const double p = position(t_s);
  Resolution best;
  double best_d = INFINITY;
  for (std::size_t i = 0; i < entries_.size(); ++i) {
    const auto& e = entries_[i];
    if (p >= e.start && p < e.end) return {i, true};
    double d = p < e.start ? e.start - p : p - e.end;
    if (base_ == TimeBase::kHourOfDay) {
      // On the 24 h circle the other way round may be shorter.
      const double around = p < e.start ? p + 24.0 - e.end : e.start + 24.0 - p;
      d = std::min(d, around);
    }
    if (d < best_d) {
      best_d = d;
      best.index = i;
    }
  }
  return best;
}

bool MapSequence::hasMixtures() const {
  return std::all_of(entries_.begin(), entries_.end(),
                     [](const SequenceEntry& e) { return e.map->hasMixtures(); });
}

std::optional<Mixture> MapSequence::doQuery(double x_m, double y_m, double t_s) const {
  return entries_[resolve(t_s).index].map->query(x_m, y_m, t_s);
}

std::optional<double> MapSequence::doLogLikelihood(double x_m, double y_m, double t_s,
                                                   const Velocity& v) const {
  return entries_[resolve(t_s).index].map->logLikelihood(x_m, y_m, t_s, v);
}

std::optional<Velocity> MapSequence::doSample(double x_m, double y_m, double t_s, Rng& rng) const {
  return entries_[resolve(t_s).index].map->sample(x_m, y_m, t_s, rng);
}

std::optional<double> MapSequence::doIntensity(double x_m, double y_m, double t_s) const {
  return entries_[resolve(t_s).index].map->intensity(x_m, y_m, t_s);
}

bool MapSequence::hasDiscreteLocations() const {
  for (const auto& e : entries_)
    if (!e.map->hasDiscreteLocations()) return false;
  return true;
}

bool MapSequence::hasIntensity() const {
  for (const auto& e : entries_)
    if (!e.map->hasIntensity()) return false;
  return !entries_.empty();
}

std::vector<CandidateLocation> MapSequence::doCandidateLocations(double x_m, double y_m, double t_s,
                                                                 double r_m) const {
  return entries_[resolve(t_s).index].map->candidateLocations(x_m, y_m, t_s, r_m);
}

}  // namespace lhmp
