#include "lhmp/io/DataReaders.hpp"

#include <sys/mman.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <numeric>
#include <set>
#include <tuple>
#include <unordered_map>

#include "lhmp/io/DataCache.hpp"
#include "lhmp/io/TextFile.hpp"

#if LHMP_HAVE_FAST_FLOAT
#include <fast_float/fast_float.h>
#else
#include <charconv>
#endif
#include "lhmp/mod/Angles.hpp"
#include "lhmp/mod/Error.hpp"

namespace lhmp::io {
namespace {

bool isBlank(std::string_view line) { return line.find_first_not_of(" \t") == std::string::npos; }

// The fast path of every reader: a line is split into views without allocating and each number is
// parsed once (fast_float where it is installed; it rounds correctly, as std::from_chars does, so
// the values are the same). Anything the fast path does not accept as it stands (an error, a zero
// that could be an underflow, a leading '+') goes through the original per-line code, which gives
// the value or throws the error message with file, line and field exactly as before.
inline bool fastDouble(std::string_view t, double& v) {
  if (t.empty() || t.front() == '+') return false;
#if LHMP_HAVE_FAST_FLOAT
  const auto r = fast_float::from_chars(t.data(), t.data() + t.size(), v);
#else
  const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
#endif
  return r.ec == std::errc() && r.ptr == t.data() + t.size() && std::isfinite(v) && v != 0.0;
}

inline std::string_view trimmed(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

// splitFields(line, {delim}) into out[0..max): returns the field count (which may exceed max).
inline std::size_t splitInto(std::string_view line, char delim, std::string_view* out,
                             std::size_t max) {
  std::size_t n = 0, start = 0;
  for (;;) {
    const std::size_t i = line.find(delim, start);
    const std::size_t stop = i == std::string_view::npos ? line.size() : i;
    if (n < max) out[n] = trimmed(line.substr(start, stop - start));
    ++n;
    if (i == std::string_view::npos) return n;
    start = i + 1;
  }
}

// A person id the fast path accepts: an integral double within the range parsePersonId allows.
inline bool fastPersonId(std::string_view t, std::int64_t& id) {
  double v;
  if (!fastDouble(t, v) || v != std::floor(v) || std::abs(v) > 9.0e15) return false;
  id = static_cast<std::int64_t>(v);
  return true;
}

std::int64_t parsePersonId(std::string_view text, const std::string& path, std::size_t line,
                           std::size_t field) {
  const double v = parseFiniteDouble(text, path, line, field, "person_id");
  if (v != std::floor(v))
    throw ParseError(where(path, line) + "field " + std::to_string(field) + " (person_id): '" +
                     shownField(text) + "' is not an integer");
  if (std::abs(v) > 9.0e15)
    throw ParseError(where(path, line) + "field " + std::to_string(field) + " (person_id): '" +
                     shownField(text) +
                     "' is beyond ±9e15 (ids are read as doubles: larger ones lose digits)");
  return static_cast<std::int64_t>(v);
}

// A position field: finite and within ±kMaxCoordinateM.
double parseCoordinate(std::string_view text, const std::string& path, std::size_t line,
                       std::size_t field, const char* name) {
  const double v = parseFiniteDouble(text, path, line, field, name);
  if (!(std::abs(v) <= kMaxCoordinateM))
    throw ParseError(where(path, line) + "field " + std::to_string(field) + " (" + name +
                     "): " + formatDouble(v) +
                     " is beyond ±1e9 m; positions must be in metres, within 10^9 m of the origin");
  return v;
}

inline bool inRange(double coordinate) { return std::abs(coordinate) <= kMaxCoordinateM; }

// A time field: finite and within ±kMaxTimeS.
void checkTime(double t, const std::string& path, std::size_t line, std::size_t field,
               const char* name) {
  if (!(std::abs(t) <= kMaxTimeS))
    throw ParseError(where(path, line) + "field " + std::to_string(field) + " (" + name +
                     "): " + formatDouble(t) +
                     " is beyond ±1e11 s; times must be in seconds (not milliseconds)");
}

double parseTime(std::string_view text, const std::string& path, std::size_t line,
                 std::size_t field) {
  const double t = parseFiniteDouble(text, path, line, field, "t");
  checkTime(t, path, line, field, "t");
  return t;
}

inline bool inTimeRange(double t) { return std::abs(t) <= kMaxTimeS; }

void checkSpeed(double speed, const std::string& path, std::size_t line, std::size_t field) {
  if (speed < 0.0)
    throw ParseError(where(path, line) + "field " + std::to_string(field) +
                     " (speed): " + formatDouble(speed) + " is negative; speeds must be >= 0");
  if (speed > kMaxSpeedMps)
    throw ParseError(where(path, line) + "field " + std::to_string(field) +
                     " (speed): " + formatDouble(speed) +
                     " is above 1000 m/s; speeds must be in m/s (not mm/s or cm/s)");
}

// A heading field: finite and within ±kMaxHeadingRad, returned wrapped to [0, 2π).
double checkedHeading(double heading, const std::string& path, std::size_t line,
                      std::size_t field) {
  if (!(std::abs(heading) <= kMaxHeadingRad))
    throw ParseError(where(path, line) + "field " + std::to_string(field) +
                     " (heading): " + formatDouble(heading) +
                     " is beyond ±1e4 rad; headings must be angles in radians");
  return wrapTo2Pi(heading);
}

inline bool inSpeedRange(double speed) { return speed <= kMaxSpeedMps; }
inline bool inHeadingRange(double heading) { return std::abs(heading) <= kMaxHeadingRad; }

// Rows of one file before velocities are known: (t, id, x, y).
struct PositionRow {
  double t_s;
  std::int64_t id;
  double x, y;
  std::size_t line;
};

// The gap over which a person's consecutive points belong to two trajectories: kTrajectoryGapS,
// or kTrajectoryGapSteps median steps of a recording sampled that slowly (`steps`: the positive
// time steps inside the persons' tracks; reordered).
double gapThreshold(std::vector<double>& steps) {
  if (steps.empty()) return kTrajectoryGapS;
  auto mid = steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2);
  std::nth_element(steps.begin(), mid, steps.end());
  return std::max(kTrajectoryGapS, kTrajectoryGapSteps * *mid);
}

// Cuts every trajectory of ds where two consecutive points are more than gapThreshold apart, or
// (with a time-block selection) where a left-out block lies between them, the parts in place of
// the whole (the other trajectories keep their order), counting the cuts.
void splitAtGaps(Dataset& ds, const DataOptions& options) {
  std::vector<double> steps;
  for (const auto& tr : ds.trajectories)
    for (std::size_t i = 1; i < tr.points.size(); ++i)
      if (tr.points[i].t_s > tr.points[i - 1].t_s)
        steps.push_back(tr.points[i].t_s - tr.points[i - 1].t_s);
  const double limit = gapThreshold(steps);
  ds.trajectory_gap_s = limit;
  const auto across_block = [&options](const TrajectoryPoint& a, const TrajectoryPoint& b) {
    if (!options.time_block_s) return false;
    const double s = *options.time_block_s;
    const std::int64_t ka = timeBlockIndex(a.t_s, s), kb = timeBlockIndex(b.t_s, s);
    if (kb - ka - 1 >= options.block_modulus) return true;  // M blocks in between: one left out
    for (std::int64_t k = ka + 1; k < kb; ++k)
      if (!selectTimeBlock((static_cast<double>(k) + 0.5) * s, s, options.block_modulus,
                           options.block_side))
        return true;
    return false;
  };
  const auto gap = [limit, &across_block](const TrajectoryPoint& a, const TrajectoryPoint& b) {
    return b.t_s - a.t_s > limit || across_block(a, b);
  };
  bool any = false;
  for (const auto& tr : ds.trajectories)
    any = any || std::adjacent_find(tr.points.begin(), tr.points.end(), gap) != tr.points.end();
  if (!any) return;
  std::vector<Trajectory> out;
  out.reserve(ds.trajectories.size());
  for (auto& tr : ds.trajectories) {
    auto begin = tr.points.begin();
    while (true) {
      auto cut = std::adjacent_find(begin, tr.points.end(), gap);
      if (cut != tr.points.end()) ++cut;  // one past the part's last point
      Trajectory part;
      part.person_id = tr.person_id;
      part.velocities_from_positions = tr.velocities_from_positions;
      part.source = tr.source;
      part.points.assign(begin, cut);
      out.push_back(std::move(part));
      if (cut == tr.points.end()) break;
      ++(cut->t_s - cut[-1].t_s > limit ? ds.trajectory_gaps : ds.trajectory_block_cuts);
      begin = cut;
    }
  }
  ds.trajectories = std::move(out);
}

// Keeps only the trajectories' points inside the bounds: a trajectory that leaves them and comes
// back is cut into its parts inside (never one path across the stretch outside), each cut counted
// in trajectory_bounds_cuts; one that is never inside is dropped. The parts stand in place of the
// whole, the other trajectories keep their order.
void splitAtBounds(Dataset& ds, const Bounds& bounds) {
  const auto inside = [&bounds](const TrajectoryPoint& p) { return bounds.contains(p.x_m, p.y_m); };
  std::vector<Trajectory> out;
  out.reserve(ds.trajectories.size());
  for (auto& tr : ds.trajectories) {
    const auto end = tr.points.end();
    auto begin = std::find_if(tr.points.begin(), end, inside);
    if (begin == tr.points.begin() && std::all_of(begin, end, inside)) {
      out.push_back(std::move(tr));
      continue;
    }
    for (bool first = true; begin != end; first = false) {
      const auto stop = std::find_if_not(begin, end, inside);
      if (!first) ++ds.trajectory_bounds_cuts;
      out.push_back(Trajectory{tr.person_id, std::vector<TrajectoryPoint>(begin, stop),
                               tr.velocities_from_positions, tr.source});
      begin = std::find_if(stop, end, inside);
    }
  }
  ds.trajectories = std::move(out);
}

// A sample and the line it was read from (the row number in a data cache).
struct PlacedSample {
  VelocitySample s;
  std::size_t line;
};

// Finite-difference velocities per person (central inside a track, one-sided at its ends and at
// a gap over gapThreshold of the file's steps); single-point tracks and parts are dropped.
// Returns samples in row order, with their lines.
std::vector<PlacedSample> differentiate(const std::vector<PositionRow>& rows,
                                        const std::string& path) {
  std::unordered_map<std::int64_t, std::vector<std::size_t>> by_person;
  for (std::size_t i = 0; i < rows.size(); ++i) by_person[rows[i].id].push_back(i);
  std::vector<char> keep(rows.size(), 0);
  std::vector<VelocitySample> out(rows.size());
  std::vector<double> steps;
  for (auto& [id, idx] : by_person) {
    std::stable_sort(idx.begin(), idx.end(),
                     [&](std::size_t a, std::size_t b) { return rows[a].t_s < rows[b].t_s; });
    for (std::size_t k = 1; k < idx.size(); ++k) {
      if (rows[idx[k]].t_s == rows[idx[k - 1]].t_s)
        throw ParseError(where(path, rows[idx[k]].line) + "person " + std::to_string(id) +
                         " appears twice at the same time, t = " + formatDouble(rows[idx[k]].t_s) +
                         " s (also line " + std::to_string(rows[idx[k - 1]].line) + ")");
      steps.push_back(rows[idx[k]].t_s - rows[idx[k - 1]].t_s);
    }
  }
  const double limit = gapThreshold(steps);
  for (auto& person : by_person) {
    // (a named reference, not a structured binding: clang before 16 cannot capture one)
    const auto& idx = person.second;
    if (idx.size() < 2) continue;
    // Neighbours across a gap over the limit belong to another trajectory (Dataset): one-sided
    // differences at a part's ends; a part of one point has no velocity and is dropped.
    const auto near = [&](std::size_t i, std::size_t j) {
      return std::abs(rows[idx[j]].t_s - rows[idx[i]].t_s) <= limit;
    };
    for (std::size_t k = 0; k < idx.size(); ++k) {
      const bool has_prev = k > 0 && near(k - 1, k);
      const bool has_next = k + 1 < idx.size() && near(k, k + 1);
      if (!has_prev && !has_next) continue;
      const std::size_t a = idx[has_prev ? k - 1 : k];
      const std::size_t b = idx[has_next ? k + 1 : k];
      const double dt = rows[b].t_s - rows[a].t_s;
      const double vx = (rows[b].x - rows[a].x) / dt;
      const double vy = (rows[b].y - rows[a].y) / dt;
      const PositionRow& r = rows[idx[k]];
      VelocitySample s;
      s.t_s = r.t_s;
      s.person_id = r.id;
      s.x_m = r.x;
      s.y_m = r.y;
      s.speed_mps = std::hypot(vx, vy);
      s.heading_rad = s.speed_mps > 0.0 ? wrapTo2Pi(std::atan2(vy, vx)) : 0.0;
      out[idx[k]] = s;
      keep[idx[k]] = 1;
    }
  }
  std::vector<PlacedSample> kept;
  kept.reserve(rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i)
    if (keep[i]) kept.push_back(PlacedSample{out[i], rows[i].line});
  return kept;
}

// The original per-line ATC parser: the reference for values and error messages.
VelocitySample parseAtcLine(std::string_view line, const std::string& path, std::size_t ln) {
  // Counted before splitting: a 50 MB line of commas took 1.2 GB of field views.
  const std::size_t n = 1 + static_cast<std::size_t>(std::count(line.begin(), line.end(), ','));
  if (n != 6)
    throw ParseError(where(path, ln) +
                     "expected 6 comma-separated fields (t, person_id, x, y, "
                     "speed, heading), found " +
                     std::to_string(n));
  const auto f = splitFields(line, ",");
  VelocitySample s;
  s.t_s = parseTime(f[0], path, ln, 1);
  s.person_id = parsePersonId(f[1], path, ln, 2);
  s.x_m = parseCoordinate(f[2], path, ln, 3, "x");
  s.y_m = parseCoordinate(f[3], path, ln, 4, "y");
  s.speed_mps = parseFiniteDouble(f[4], path, ln, 5, "speed");
  checkSpeed(s.speed_mps, path, ln, 5);
  s.heading_rad = checkedHeading(parseFiniteDouble(f[5], path, ln, 6, "heading"), path, ln, 6);
  return s;
}

template <class Emit>
void readAtc(const std::string& path, Emit&& emit) {
  LineReader reader(path);
  std::string_view line;
  std::size_t rows = 0;
  std::string_view f[6];
  while (reader.next(line)) {
    if (isBlank(line)) continue;
    VelocitySample s;
    double heading;
    if (splitInto(line, ',', f, 6) == 6 && fastDouble(f[0], s.t_s) && inTimeRange(s.t_s) &&
        fastPersonId(f[1], s.person_id) && fastDouble(f[2], s.x_m) && fastDouble(f[3], s.y_m) &&
        inRange(s.x_m) && inRange(s.y_m) && fastDouble(f[4], s.speed_mps) && s.speed_mps > 0.0 &&
        inSpeedRange(s.speed_mps) && fastDouble(f[5], heading) && inHeadingRange(heading)) {
      s.heading_rad = wrapTo2Pi(heading);
    } else {
      s = parseAtcLine(line, path, reader.lineNumber());
    }
    emit(s, reader.lineNumber());
    ++rows;
  }
  if (rows == 0) throw ParseError(path + ": no data rows (empty file)");
}

PositionRow parseSganLine(std::string_view line, const std::string& path, std::size_t ln,
                          double s_per_frame) {
  const auto f = splitFields(line, " \t", true);
  if (f.size() != 4)
    throw ParseError(where(path, ln) +
                     "expected 4 whitespace-separated fields (frame, ped, x, y), found " +
                     std::to_string(f.size()));
  const double frame = parseFiniteDouble(f[0], path, ln, 1, "frame");
  PositionRow r;
  r.t_s = frame * s_per_frame;
  checkTime(r.t_s, path, ln, 1, "frame × the step");
  r.id = parsePersonId(f[1], path, ln, 2);
  r.x = parseCoordinate(f[2], path, ln, 3, "x");
  r.y = parseCoordinate(f[3], path, ln, 4, "y");
  r.line = ln;
  return r;
}

std::vector<PlacedSample> readSgan(const std::string& path, const DataOptions& o) {
  LineReader reader(path);
  std::vector<PositionRow> rows;
  std::string_view line;
  const double s_per_frame = o.sgan_step_s / o.sgan_frame_step;
  while (reader.next(line)) {
    if (isBlank(line)) continue;
    rows.push_back(parseSganLine(line, path, reader.lineNumber(), s_per_frame));
  }
  if (rows.empty()) throw ParseError(path + ": no data rows (empty file)");
  return differentiate(rows, path);
}

template <class Emit>
void readGenericCsv(const std::string& path, Emit&& emit) {
  LineReader reader(path);
  std::string_view line;
  std::size_t header_line = 0;
  while (reader.next(line)) {
    if (!isBlank(line) && line[0] != '#') {
      header_line = reader.lineNumber();
      break;
    }
  }
  if (header_line == 0) throw ParseError(path + ": empty file (expected a header line)");
  const auto header_views = splitFields(line, ",");
  std::vector<std::string> header(header_views.begin(), header_views.end());
  std::map<std::string, std::size_t> col;
  for (std::size_t i = 0; i < header.size(); ++i) {
    const std::string& name = header[i];
    if (!col.emplace(name, i).second)
      throw ParseError(where(path, header_line) + "column '" + name + "' appears twice");
  }
  for (const char* need : {"t", "person_id", "x", "y"})
    if (!col.count(need))
      throw ParseError(where(path, header_line) + "header lacks required column '" + need +
                       "' (need t, person_id, x, y; optional speed, heading)");
  const bool has_speed = col.count("speed"), has_heading = col.count("heading");
  if (has_speed != has_heading)
    throw ParseError(where(path, header_line) +
                     "give both 'speed' and 'heading' columns or neither");
  const std::size_t c_t = col["t"], c_id = col["person_id"], c_x = col["x"], c_y = col["y"];
  const std::size_t c_speed = has_speed ? col["speed"] : 0,
                    c_heading = has_speed ? col["heading"] : 0;
  // The original per-line code: the reference for values and messages.
  auto slow = [&](std::string_view l, std::size_t ln, VelocitySample* s, PositionRow* r) {
    const std::size_t n = 1 + static_cast<std::size_t>(std::count(l.begin(), l.end(), ','));
    if (n != header.size())
      throw ParseError(where(path, ln) + "expected " + std::to_string(header.size()) +
                       " fields as in the header, found " + std::to_string(n));
    const auto f = splitFields(l, ",");
    auto num = [&](const char* name) {
      return parseFiniteDouble(f[col[name]], path, ln, col[name] + 1, name);
    };
    auto coordinate = [&](const char* name) {
      return parseCoordinate(f[col[name]], path, ln, col[name] + 1, name);
    };
    auto time = [&] {
      const double t = num("t");
      checkTime(t, path, ln, col["t"] + 1, "t");
      return t;
    };
    if (s) {
      s->t_s = time();
      s->person_id = parsePersonId(f[col["person_id"]], path, ln, col["person_id"] + 1);
      s->x_m = coordinate("x");
      s->y_m = coordinate("y");
      s->speed_mps = num("speed");
      checkSpeed(s->speed_mps, path, ln, col["speed"] + 1);
      s->heading_rad = checkedHeading(num("heading"), path, ln, col["heading"] + 1);
    } else {
      *r = PositionRow{time(), parsePersonId(f[col["person_id"]], path, ln, col["person_id"] + 1),
                       coordinate("x"), coordinate("y"), ln};
    }
  };
  std::vector<std::string_view> f(header.size());
  std::vector<PositionRow> rows;
  std::size_t n_samples = 0;
  while (reader.next(line)) {
    if (isBlank(line) || line[0] == '#') continue;
    const std::size_t ln = reader.lineNumber();
    const bool split_ok = splitInto(line, ',', f.data(), f.size()) == f.size();
    if (has_speed) {
      VelocitySample s;
      double heading;
      if (split_ok && fastDouble(f[c_t], s.t_s) && inTimeRange(s.t_s) &&
          fastPersonId(f[c_id], s.person_id) && fastDouble(f[c_x], s.x_m) &&
          fastDouble(f[c_y], s.y_m) && inRange(s.x_m) && inRange(s.y_m) &&
          fastDouble(f[c_speed], s.speed_mps) && s.speed_mps > 0.0 && inSpeedRange(s.speed_mps) &&
          fastDouble(f[c_heading], heading) && inHeadingRange(heading))
        s.heading_rad = wrapTo2Pi(heading);
      else
        slow(line, ln, &s, nullptr);
      emit(s, ln);
      ++n_samples;
    } else {
      PositionRow r;
      if (split_ok && fastDouble(f[c_t], r.t_s) && inTimeRange(r.t_s) &&
          fastPersonId(f[c_id], r.id) && fastDouble(f[c_x], r.x) && fastDouble(f[c_y], r.y) &&
          inRange(r.x) && inRange(r.y))
        r.line = ln;
      else
        slow(line, ln, nullptr, &r);
      rows.push_back(r);
    }
  }
  if (!has_speed)
    for (const auto& p : differentiate(rows, path)) {
      emit(p.s, p.line);
      ++n_samples;
    }
  if (n_samples == 0) throw ParseError(path + ": no data rows");
}

}  // namespace

DataFormat parseDataFormat(const std::string& name) {
  if (name == "atc") return DataFormat::kAtc;
  if (name == "sgan") return DataFormat::kSgan;
  if (name == "csv") return DataFormat::kCsv;
  throw InvalidArgument("data format '" + name + "' is unknown; known: atc, sgan, csv");
}

std::string toString(DataFormat f) {
  switch (f) {
    case DataFormat::kAtc:
      return "atc";
    case DataFormat::kSgan:
      return "sgan";
    case DataFormat::kCsv:
      return "csv";
  }
  return "?";
}

PersonSelection parsePersonSelection(const std::string& name) {
  if (name == "all") return PersonSelection::kAll;
  if (name == "train") return PersonSelection::kTrain;
  if (name == "test") return PersonSelection::kTest;
  throw InvalidArgument("persons = '" + name + "'; must be one of all, train, test");
}

BlockSide parseBlockSide(const std::string& name) {
  if (name == "train") return BlockSide::kTrain;
  if (name == "test") return BlockSide::kTest;
  throw InvalidArgument("block_side = '" + name + "'; must be one of train, test");
}

std::string toString(BlockSide s) { return s == BlockSide::kTest ? "test" : "train"; }

void DataOptions::validate() const {
  // At least 1 ms: floor(t / S) of an epoch time overflowed int64 below about 1e-10 s (an
  // undefined conversion: every sample on the train side), and blocks under a sampling step make
  // every point a trajectory of its own.
  if (time_block_s && !(std::isfinite(*time_block_s) && *time_block_s >= 1e-3))
    throw InvalidArgument("time_block_s = " + formatDouble(*time_block_s) +
                          "; must be finite and >= 0.001 s");
  if (block_modulus < 2)
    throw InvalidArgument("block_modulus = " + std::to_string(block_modulus) + "; must be >= 2");
  if (person_modulus < 1)
    throw InvalidArgument("person_modulus = " + std::to_string(person_modulus) + "; must be >= 1");
  if (sgan_frame_step < 1)
    throw InvalidArgument("sgan_frame_step = " + std::to_string(sgan_frame_step) +
                          "; must be >= 1");
  if (!(std::isfinite(sgan_step_s) && sgan_step_s > 0.0))
    throw InvalidArgument("sgan_step_s = " + formatDouble(sgan_step_s) + "; must be > 0");
  if (bounds) {
    const Bounds& b = *bounds;
    if (!(std::isfinite(b.x_min) && std::isfinite(b.x_max) && std::isfinite(b.y_min) &&
          std::isfinite(b.y_max)) ||
        !(b.x_min <= b.x_max && b.y_min <= b.y_max))
      throw InvalidArgument("bounds = [" + formatDouble(b.x_min) + ", " + formatDouble(b.x_max) +
                            ", " + formatDouble(b.y_min) + ", " + formatDouble(b.y_max) +
                            "]; need finite XMIN <= XMAX and YMIN <= YMAX");
  }
}

bool selectPerson(std::int64_t person_id, PersonSelection sel, int modulus) {
  if (sel == PersonSelection::kAll) return true;
  const bool test = person_id % modulus == 0;
  return sel == PersonSelection::kTest ? test : !test;
}

std::int64_t timeBlockIndex(double t_s, double block_s) {
  // Clamped before the conversion (a time of 1e300 s has no int64 block): such times are refused
  // by the readers, and the clamp keeps the index defined for every caller.
  const double k = std::floor(t_s / block_s);
  constexpr double kMax = 9.0e18;
  return static_cast<std::int64_t>(std::isnan(k) ? 0.0 : std::clamp(k, -kMax, kMax));
}

bool selectTimeBlock(double t_s, double block_s, int modulus, BlockSide side) {
  std::int64_t r = timeBlockIndex(t_s, block_s) % modulus;
  if (r < 0) r += modulus;
  return (r == 0) == (side == BlockSide::kTest);
}

namespace {

// Millions of samples written once into fresh memory: 2 MiB pages take 512 times fewer page
// faults than 4 KiB ones (expensive in a virtual machine). Only advice: where transparent huge
// pages are off, nothing changes.
void adviseHugePages(void* p, std::size_t bytes) {
  constexpr std::uintptr_t kHuge = std::uintptr_t{1} << 21;
  if (bytes < 4 * kHuge) return;
  const auto a = reinterpret_cast<std::uintptr_t>(p);
  const std::uintptr_t lo = (a + kHuge - 1) & ~(kHuge - 1), hi = (a + bytes) & ~(kHuge - 1);
  if (hi > lo) ::madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_HUGEPAGE);
}

// True if a generic csv file's header names a speed column (its velocities are then read, not
// differentiated); the reader itself reports a malformed header.
bool csvHasSpeed(const std::string& path) {
  LineReader reader(path);
  std::string_view line;
  while (reader.next(line)) {
    if (isBlank(line) || line[0] == '#') continue;
    for (const auto f : splitFields(line, ","))
      if (f == "speed") return true;
    return false;
  }
  return false;
}

// Streams the raw samples (no selection) of every source in order:
// on_source(file_index, per_file_trajectories, velocities_from_positions) before each file (or
// each source file a cache was packed from), then emit(sample, line) per row (line: the row
// number, from 1, in a data cache).
// A file is read as a data cache when its first bytes are the cache's magic line, whatever its
// name; otherwise in options.format.
template <class OnSource, class Emit>
void streamSources(const std::vector<std::string>& files, const DataOptions& options,
                   OnSource&& on_source, Emit&& emit) {
  for (std::size_t file_index = 0; file_index < files.size(); ++file_index) {
    const std::string& file = files[file_index];
    if (isDataCache(file)) {
      // Verified while streamed (one pass over the file); a corrupt cache throws at its end,
      // before any reader returns.
      const DataCache cache(file, DataCache::Verify::kWhileReading);
      const bool sgan = cache.sourceFormat() == DataFormat::kSgan;
      const bool derived = cache.velocitiesFromPositions();
      std::size_t source = static_cast<std::size_t>(-1), row = 0;
      cache.streamSamples(std::size_t{1} << 14,
                          [&](std::size_t k, const VelocitySample* s, std::size_t n) {
                            if (k != source) {
                              on_source(file_index, sgan, derived);
                              source = k;
                            }
                            for (std::size_t i = 0; i < n; ++i) emit(s[i], ++row);
                          });
      continue;
    }
    // sgan scenes reuse pedestrian ids across files: trajectories are per file there.
    on_source(file_index, options.format == DataFormat::kSgan,
              options.format == DataFormat::kSgan ||
                  (options.format == DataFormat::kCsv && !csvHasSpeed(file)));
    switch (options.format) {
      case DataFormat::kAtc:
        readAtc(file, emit);
        break;
      case DataFormat::kSgan:
        for (const auto& p : readSgan(file, options)) emit(p.s, p.line);
        break;
      case DataFormat::kCsv:
        readGenericCsv(file, emit);
        break;
    }
  }
}

// A person (in a generation of sources: every per-file source, an sgan scene, starts one, as
// loadDataset's trajectories do) whose rows might give one time twice. Rows come in runs of one
// person (ATC files are grouped by person); a run whose times increase and whose span lies wholly
// before or after all the person's earlier rows cannot repeat a time. That is what recordings do
// (tracks sorted by time, grouped or interleaved; ATC's hour files in any order: none of the
// shipped recordings has a suspect). Anything else makes the person a suspect, whose rows
// refuseRepeats looks at one by one. Costs one comparison a row and one hash lookup a run.
class RepeatCheck {
 public:
  using Key = std::pair<std::uint32_t, std::int64_t>;  // (generation, person id)

  void newSource(bool per_file) {
    closeRun();
    if (per_file) {
      spans_.clear();
      ++generation_;
    }
  }

  void add(std::int64_t id, double t_s) {
    if (open_ && id == id_) {
      if (t_s > hi_) {
        hi_ = t_s;
      } else {
        suspect_ = true;
        lo_ = std::min(lo_, t_s);
      }
      return;
    }
    closeRun();
    open_ = true;
    suspect_ = false;
    id_ = id;
    lo_ = hi_ = t_s;
  }

  /// The suspects, once every row was added.
  const std::set<Key>& finish() {
    closeRun();
    return suspects_;
  }

 private:
  struct Span {
    double lo, hi;
  };

  void closeRun() {
    if (!open_) return;
    open_ = false;
    const auto found = spans_.try_emplace(id_, Span{lo_, hi_});
    if (!found.second) {
      Span& span = found.first->second;
      if (!(hi_ < span.lo || lo_ > span.hi)) suspect_ = true;
      span.lo = std::min(span.lo, lo_);
      span.hi = std::max(span.hi, hi_);
    }
    if (suspect_) suspects_.emplace(generation_, id_);
  }

  std::unordered_map<std::int64_t, Span> spans_;  // every person's times so far, as one span
  std::set<Key> suspects_;
  std::uint32_t generation_ = 0;
  bool open_ = false, suspect_ = false;  // the current run, and whether it is a suspect's
  std::int64_t id_ = 0;
  double lo_ = 0.0, hi_ = 0.0;
};

// Reads the sources again and throws a ParseError naming both rows if a suspect (RepeatCheck)
// appears twice at one time: the pair whose later row comes first, at that row, "also" the
// earlier. Returns if none does (the suspects' rows were merely out of time order).
void refuseRepeats(const std::vector<std::string>& files, const DataOptions& options,
                   const std::set<RepeatCheck::Key>& suspects) {
  struct Row {
    RepeatCheck::Key key;
    double t_s;
    std::size_t order, file, line;
  };
  std::vector<Row> rows;
  std::uint32_t generation = 0;
  std::size_t file = 0, order = 0;
  RepeatCheck::Key last{0, 0};
  bool last_is_suspect = false, any = false;
  streamSources(
      files, options,
      [&](std::size_t k, bool per_file, bool) {
        file = k;
        if (per_file) ++generation;
      },
      [&](const VelocitySample& s, std::size_t line) {
        const RepeatCheck::Key key{generation, s.person_id};
        if (!any || key != last) {
          any = true;
          last = key;
          last_is_suspect = suspects.count(key) > 0;
        }
        if (last_is_suspect) rows.push_back(Row{key, s.t_s, order, file, line});
        ++order;
      });
  std::sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) {
    return std::tie(a.key, a.t_s, a.order) < std::tie(b.key, b.t_s, b.order);
  });
  const Row *first = nullptr, *second = nullptr;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    if (rows[i].key != rows[i - 1].key || rows[i].t_s != rows[i - 1].t_s) continue;
    if (!second || rows[i].order < second->order) {
      second = &rows[i];
      first = &rows[i - 1];
      while (first != rows.data() && first[-1].key == first->key && first[-1].t_s == first->t_s)
        --first;  // the group's earliest row
    }
  }
  if (!second) return;
  const auto at = [&files](std::size_t f, std::size_t line) {
    return isDataCache(files[f]) ? files[f] + ": row " + std::to_string(line)
                                 : files[f] + ":" + std::to_string(line);
  };
  std::string also;
  if (first->file == second->file)
    also = (isDataCache(files[first->file]) ? "row " : "line ") + std::to_string(first->line);
  else
    also = at(first->file, first->line) +
           (files[first->file] == files[second->file] ? "; the file is given twice" : "");
  throw ParseError(at(second->file, second->line) + ": person " +
                   std::to_string(second->key.second) + " appears twice at the same time, t = " +
                   formatDouble(second->t_s) + " s (also " + also + ")");
}

// streamSources for the readers: on_source(per_file_trajectories, velocities_from_positions),
// emit(sample); a person who appears twice at the same time (two rows of one file, or a file given
// twice) is a ParseError naming both rows, thrown once every row was passed on.
template <class OnSource, class Emit>
void readSources(const std::vector<std::string>& files, const DataOptions& options,
                 OnSource&& on_source, Emit&& emit) {
  RepeatCheck check;
  streamSources(
      files, options,
      [&](std::size_t, bool per_file, bool derived) {
        check.newSource(per_file);
        on_source(per_file, derived);
      },
      [&](const VelocitySample& s, std::size_t) {
        check.add(s.person_id, s.t_s);
        emit(s);
      });
  const auto& suspects = check.finish();
  if (!suspects.empty()) refuseRepeats(files, options, suspects);
}

}  // namespace

SampleCounts forEachSample(const std::vector<std::string>& files, const DataOptions& options,
                           const SampleChunkFn& fn, std::size_t chunk) {
  options.validate();
  if (files.empty()) throw InvalidArgument("no data files given");
  if (chunk == 0) chunk = 1;
  SampleCounts counts;
  std::vector<VelocitySample> buf;
  buf.reserve(chunk);
  readSources(
      files, options, [](bool, bool) {},
      [&](const VelocitySample& s) {
        if (!selectPerson(s.person_id, options.persons, options.person_modulus)) {
          ++counts.excluded_by_persons;
          return;
        }
        if (options.time_block_s && !selectTimeBlock(s.t_s, *options.time_block_s,
                                                     options.block_modulus, options.block_side)) {
          ++counts.excluded_by_time_blocks;
          return;
        }
        if (options.bounds && !options.bounds->contains(s.x_m, s.y_m)) {
          ++counts.excluded_by_bounds;
          return;
        }
        buf.push_back(s);
        if (buf.size() == chunk) {
          counts.samples += buf.size();
          fn(buf.data(), buf.size());
          buf.clear();
        }
      });
  if (!buf.empty()) {
    counts.samples += buf.size();
    fn(buf.data(), buf.size());
  }
  return counts;
}

void packRecordings(const std::vector<std::string>& files, const DataOptions& options,
                    const std::string& out_path) {
  options.validate();
  if (files.empty()) throw InvalidArgument("no data files given");
  std::vector<VelocitySample> samples;
  std::vector<std::uint64_t> segments;
  bool sgan = options.format == DataFormat::kSgan, mixed = false;
  bool first = true, derived = false;
  readSources(
      files, options,
      [&](bool per_file, bool from_positions) {
        derived = derived || from_positions;
        if (!first && per_file != sgan) mixed = true;
        if (first) sgan = per_file;
        first = false;
        segments.push_back(samples.size());
      },
      [&](const VelocitySample& s) { samples.push_back(s); });
  if (mixed)
    throw InvalidArgument(out_path +
                          ": cannot pack sgan scenes together with other recordings (their "
                          "trajectories are per file)");
  writeDataCache(out_path, samples, segments, sgan ? DataFormat::kSgan : options.format, derived);
}

Dataset loadDataset(const std::vector<std::string>& files, const DataOptions& options) {
  options.validate();
  if (files.empty()) throw InvalidArgument("no data files given");
  Dataset ds;
  // Room for every row up front (reserved, not touched: pages the samples do not fill cost no
  // memory), so that the samples are never copied into a larger vector: caches say how many rows
  // they hold, plain text has at least 24 bytes per row; gzip files are left to grow.
  std::size_t rows_bound = 0;
  for (const auto& file : files) {
    std::error_code ec;
    if (isDataCache(file)) {
      rows_bound += dataCacheRows(file);
    } else if (const auto bytes = std::filesystem::file_size(file, ec); !ec) {
      unsigned char magic[2] = {0, 0};
      if (std::FILE* f = std::fopen(file.c_str(), "rb")) {
        if (std::fread(magic, 1, 2, f) != 2) magic[0] = 0;
        std::fclose(f);
      }
      if (!(magic[0] == 0x1f && magic[1] == 0x8b)) rows_bound += bytes / 24 + 1;
    }
  }
  ds.samples.reserve(rows_bound);
  adviseHugePages(ds.samples.data(), rows_bound * sizeof(VelocitySample));
  // Index of each person's trajectory (order of first appearance; the hash map only looks up).
  std::unordered_map<std::int64_t, std::size_t> traj_index;
  std::int64_t last_id = 0;
  std::size_t last_traj = static_cast<std::size_t>(-1);
  bool derived = false;  // the current source's velocities were differentiated from positions
  std::uint32_t source = 0, per_file_sources = 0;
  readSources(
      files, options,
      [&](bool per_file, bool from_positions) {
        if (per_file) traj_index.clear();
        last_traj = static_cast<std::size_t>(-1);
        derived = from_positions;
        source = per_file ? per_file_sources++ : 0;
      },
      [&](const VelocitySample& s) {
        if (!selectPerson(s.person_id, options.persons, options.person_modulus)) {
          ++ds.excluded_by_persons;
          return;
        }
        if (options.time_block_s && !selectTimeBlock(s.t_s, *options.time_block_s,
                                                     options.block_modulus, options.block_side)) {
          ++ds.excluded_by_time_blocks;
          return;
        }
        // Every selected point joins its trajectory, inside the bounds or not: the points are in
        // time order only once sorted, and only then can a trajectory be cut where it leaves the
        // bounds (splitAtBounds).
        if (options.trajectories) {
          if (last_traj == static_cast<std::size_t>(-1) || s.person_id != last_id) {
            auto [it, fresh] = traj_index.emplace(s.person_id, ds.trajectories.size());
            if (fresh) {
              ds.trajectories.push_back(Trajectory{s.person_id, {}});
              ds.trajectories.back().source = source;
            }
            last_id = s.person_id;
            last_traj = it->second;
          }
          Trajectory& tr = ds.trajectories[last_traj];
          tr.points.push_back(TrajectoryPoint{s.t_s, s.x_m, s.y_m, s.speed_mps, s.heading_rad});
          tr.velocities_from_positions = tr.velocities_from_positions || derived;
        }
        if (options.bounds && !options.bounds->contains(s.x_m, s.y_m)) {
          ++ds.excluded_by_bounds;
          return;
        }
        ds.samples.push_back(s);
      });
  for (auto& tr : ds.trajectories)
    std::stable_sort(
        tr.points.begin(), tr.points.end(),
        [](const TrajectoryPoint& a, const TrajectoryPoint& b) { return a.t_s < b.t_s; });
  splitAtGaps(ds, options);
  // After the gap rule, which sees the whole recording (its steps, its gaps), so that its cuts
  // and gap threshold are the same with and without bounds.
  if (options.bounds && options.trajectories) splitAtBounds(ds, *options.bounds);
  return ds;
}

}  // namespace lhmp::io
