#include "lhmp/io/DataReaders.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <unordered_map>

#include "lhmp/io/TextFile.hpp"
#include "lhmp/mod/Angles.hpp"
#include "lhmp/mod/Error.hpp"

namespace lhmp::io {
namespace {

bool isBlank(const std::string& line) { return line.find_first_not_of(" \t") == std::string::npos; }

std::int64_t parsePersonId(std::string_view text, const std::string& path, std::size_t line,
                           std::size_t field) {
  const double v = parseFiniteDouble(text, path, line, field, "person_id");
  if (v != std::floor(v) || std::abs(v) > 9.0e15)
    throw ParseError(where(path, line) + "field " + std::to_string(field) + " (person_id): '" +
                     std::string(text) + "' is not an integer");
  return static_cast<std::int64_t>(v);
}

void checkSpeed(double speed, const std::string& path, std::size_t line, std::size_t field) {
  if (speed < 0.0)
    throw ParseError(where(path, line) + "field " + std::to_string(field) +
                     " (speed): " + formatDouble(speed) + " is negative; speeds must be >= 0");
}

// Rows of one file before velocities are known: (t, id, x, y).
struct PositionRow {
  double t_s;
  std::int64_t id;
  double x, y;
  std::size_t line;
};

// Finite-difference velocities per person (central inside a track, one-sided at its ends);
// single-point tracks are dropped. Returns samples in row order.
std::vector<VelocitySample> differentiate(const std::vector<PositionRow>& rows,
                                          const std::string& path) {
  std::unordered_map<std::int64_t, std::vector<std::size_t>> by_person;
  for (std::size_t i = 0; i < rows.size(); ++i) by_person[rows[i].id].push_back(i);
  std::vector<char> keep(rows.size(), 0);
  std::vector<VelocitySample> out(rows.size());
  for (auto& [id, idx] : by_person) {
    std::stable_sort(idx.begin(), idx.end(),
                     [&](std::size_t a, std::size_t b) { return rows[a].t_s < rows[b].t_s; });
    if (idx.size() < 2) continue;
    for (std::size_t k = 1; k < idx.size(); ++k)
      if (rows[idx[k]].t_s == rows[idx[k - 1]].t_s)
        throw ParseError(where(path, rows[idx[k]].line) + "person " + std::to_string(id) +
                         " appears twice at the same time (also line " +
                         std::to_string(rows[idx[k - 1]].line) + ")");
    for (std::size_t k = 0; k < idx.size(); ++k) {
      const std::size_t a = idx[k == 0 ? 0 : k - 1];
      const std::size_t b = idx[k + 1 == idx.size() ? k : k + 1];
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
  std::vector<VelocitySample> kept;
  kept.reserve(rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i)
    if (keep[i]) kept.push_back(out[i]);
  return kept;
}

std::vector<VelocitySample> readAtc(const std::string& path) {
  LineReader reader(path);
  std::vector<VelocitySample> out;
  std::string line;
  while (reader.next(line)) {
    if (isBlank(line)) continue;
    const auto f = splitFields(line, ",");
    const std::size_t ln = reader.lineNumber();
    if (f.size() != 6)
      throw ParseError(where(path, ln) +
                       "expected 6 comma-separated fields (t, person_id, x, y, "
                       "speed, heading), found " +
                       std::to_string(f.size()));
    VelocitySample s;
    s.t_s = parseFiniteDouble(f[0], path, ln, 1, "t");
    s.person_id = parsePersonId(f[1], path, ln, 2);
    s.x_m = parseFiniteDouble(f[2], path, ln, 3, "x");
    s.y_m = parseFiniteDouble(f[3], path, ln, 4, "y");
    s.speed_mps = parseFiniteDouble(f[4], path, ln, 5, "speed");
    checkSpeed(s.speed_mps, path, ln, 5);
    s.heading_rad = wrapTo2Pi(parseFiniteDouble(f[5], path, ln, 6, "heading"));
    out.push_back(s);
  }
  if (out.empty()) throw ParseError(path + ": no data rows (empty file)");
  return out;
}

std::vector<VelocitySample> readSgan(const std::string& path, const DataOptions& o) {
  LineReader reader(path);
  std::vector<PositionRow> rows;
  std::string line;
  const double s_per_frame = o.sgan_step_s / o.sgan_frame_step;
  while (reader.next(line)) {
    if (isBlank(line)) continue;
    const auto f = splitFields(line, " \t", true);
    const std::size_t ln = reader.lineNumber();
    if (f.size() != 4)
      throw ParseError(where(path, ln) +
                       "expected 4 tab-separated fields (frame, ped, x, y), found " +
                       std::to_string(f.size()));
    const double frame = parseFiniteDouble(f[0], path, ln, 1, "frame");
    PositionRow r;
    r.t_s = frame * s_per_frame;
    r.id = parsePersonId(f[1], path, ln, 2);
    r.x = parseFiniteDouble(f[2], path, ln, 3, "x");
    r.y = parseFiniteDouble(f[3], path, ln, 4, "y");
    r.line = ln;
    rows.push_back(r);
  }
  if (rows.empty()) throw ParseError(path + ": no data rows (empty file)");
  return differentiate(rows, path);
}

std::vector<VelocitySample> readGenericCsv(const std::string& path) {
  LineReader reader(path);
  std::string line;
  std::size_t header_line = 0;
  while (reader.next(line)) {
    if (!isBlank(line) && line[0] != '#') {
      header_line = reader.lineNumber();
      break;
    }
  }
  if (header_line == 0) throw ParseError(path + ": empty file (expected a header line)");
  const auto header = splitFields(line, ",");
  std::map<std::string, std::size_t> col;
  for (std::size_t i = 0; i < header.size(); ++i) {
    const std::string name(header[i]);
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
  std::vector<VelocitySample> samples;
  std::vector<PositionRow> rows;
  while (reader.next(line)) {
    if (isBlank(line) || line[0] == '#') continue;
    const auto f = splitFields(line, ",");
    const std::size_t ln = reader.lineNumber();
    if (f.size() != header.size())
      throw ParseError(where(path, ln) + "expected " + std::to_string(header.size()) +
                       " fields as in the header, found " + std::to_string(f.size()));
    auto num = [&](const char* name) {
      return parseFiniteDouble(f[col[name]], path, ln, col[name] + 1, name);
    };
    if (has_speed) {
      VelocitySample s;
      s.t_s = num("t");
      s.person_id = parsePersonId(f[col["person_id"]], path, ln, col["person_id"] + 1);
      s.x_m = num("x");
      s.y_m = num("y");
      s.speed_mps = num("speed");
      checkSpeed(s.speed_mps, path, ln, col["speed"] + 1);
      s.heading_rad = wrapTo2Pi(num("heading"));
      samples.push_back(s);
    } else {
      PositionRow r{num("t"), parsePersonId(f[col["person_id"]], path, ln, col["person_id"] + 1),
                    num("x"), num("y"), ln};
      rows.push_back(r);
    }
  }
  if (!has_speed) samples = differentiate(rows, path);
  if (samples.empty()) throw ParseError(path + ": no data rows");
  return samples;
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
  if (time_block_s && !(std::isfinite(*time_block_s) && *time_block_s > 0.0))
    throw InvalidArgument("time_block_s = " + formatDouble(*time_block_s) +
                          "; must be finite and > 0");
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
  return static_cast<std::int64_t>(std::floor(t_s / block_s));
}

bool selectTimeBlock(double t_s, double block_s, int modulus, BlockSide side) {
  std::int64_t r = timeBlockIndex(t_s, block_s) % modulus;
  if (r < 0) r += modulus;
  return (r == 0) == (side == BlockSide::kTest);
}

Dataset loadDataset(const std::vector<std::string>& files, const DataOptions& options) {
  options.validate();
  if (files.empty()) throw InvalidArgument("no data files given");
  Dataset ds;
  std::map<std::int64_t, std::size_t> traj_index;
  for (const auto& file : files) {
    std::vector<VelocitySample> samples;
    switch (options.format) {
      case DataFormat::kAtc:
        samples = readAtc(file);
        break;
      case DataFormat::kSgan:
        samples = readSgan(file, options);
        break;
      case DataFormat::kCsv:
        samples = readGenericCsv(file);
        break;
    }
    // sgan scenes reuse pedestrian ids across files: trajectories are per file there.
    if (options.format == DataFormat::kSgan) traj_index.clear();
    for (const auto& s : samples) {
      if (!selectPerson(s.person_id, options.persons, options.person_modulus)) {
        ++ds.excluded_by_persons;
        continue;
      }
      if (options.time_block_s && !selectTimeBlock(s.t_s, *options.time_block_s,
                                                   options.block_modulus, options.block_side)) {
        ++ds.excluded_by_time_blocks;
        continue;
      }
      auto [it, fresh] = traj_index.emplace(s.person_id, ds.trajectories.size());
      if (fresh) ds.trajectories.push_back(Trajectory{s.person_id, {}});
      ds.trajectories[it->second].points.push_back(
          TrajectoryPoint{s.t_s, s.x_m, s.y_m, s.speed_mps, s.heading_rad});
      if (options.bounds && !options.bounds->contains(s.x_m, s.y_m)) {
        ++ds.excluded_by_bounds;
        continue;
      }
      ds.samples.push_back(s);
    }
  }
  for (auto& tr : ds.trajectories)
    std::stable_sort(
        tr.points.begin(), tr.points.end(),
        [](const TrajectoryPoint& a, const TrajectoryPoint& b) { return a.t_s < b.t_s; });
  return ds;
}

}  // namespace lhmp::io
