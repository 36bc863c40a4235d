#pragma once
// A time-indexed sequence of maps: each interval of time has its own map (hourly CLiFF-maps, the
// online CLiFF-map after each hour, STeF intervals).
//
// Time bases:
//  - kHourOfDay: intervals are [start_h, end_h) in hours of the local day, 0 ≤ start < end ≤ 24;
//    the local hour of a query is ((t_s + 3600·utc_offset_h) mod 86400) / 3600 (ATC: UTC+9).
//  - kAbsolute: intervals are [start, end) in the data's own time base (seconds).
// A query at a time no interval covers is answered by the map of the nearest interval (distance in
// time to the interval; on the 24 h circle for kHourOfDay; exact ties go to the earlier entry), and
// coversTime() is false there so evaluators can report it.

#include <memory>
#include <string>
#include <vector>

#include "lhmp/mod/MapOfDynamics.hpp"

namespace lhmp {

enum class TimeBase { kHourOfDay, kAbsolute };

struct SequenceEntry {
  double start = 0.0;  ///< hours (kHourOfDay) or seconds (kAbsolute), inclusive
  double end = 0.0;    ///< exclusive
  std::shared_ptr<const MapOfDynamics> map;
};

class MapSequence final : public MapOfDynamics {
 public:
  /// Throws InvalidArgument on an empty sequence, a null map, an empty or inverted interval,
  /// overlapping intervals, an hour outside [0, 24] or a non-finite offset.
  MapSequence(TimeBase base, double utc_offset_h, std::vector<SequenceEntry> entries);

  TimeBase timeBase() const { return base_; }
  double utcOffsetHours() const { return utc_offset_h_; }
  const std::vector<SequenceEntry>& entries() const { return entries_; }

  struct Resolution {
    std::size_t index = 0;  ///< the entry answering time t
    bool exact = false;     ///< false if t lies in no interval and the nearest one answers
  };
  /// Which entry answers time t (see the class comment).
  Resolution resolve(double t_s) const;

  bool hasMixtures() const override;
  bool coversTime(double t_s) const override { return resolve(t_s).exact; }
  std::string typeName() const override { return "sequence"; }
  /// True if every entry has discrete locations.
  bool hasDiscreteLocations() const override;
  /// True if every entry has an intensity.
  bool hasIntensity() const override;

 private:
  std::optional<Mixture> doQuery(double x_m, double y_m, double t_s) const override;
  std::optional<double> doLogLikelihood(double x_m, double y_m, double t_s,
                                        const Velocity& v) const override;
  std::optional<Velocity> doSample(double x_m, double y_m, double t_s, Rng& rng) const override;
  std::optional<double> doIntensity(double x_m, double y_m, double t_s) const override;
  std::vector<CandidateLocation> doCandidateLocations(double x_m, double y_m, double t_s,
                                                      double r_m) const override;

  double position(double t_s) const;  // local hour or t itself

  TimeBase base_;
  double utc_offset_h_;
  std::vector<SequenceEntry> entries_;
};

}  // namespace lhmp
