#include "lhmp/io/MapIO.hpp"

// Readers and writers of the discrete map files (MapIO.hpp): the published CLiFF-map CSV and XML
// layouts and our own lhmp-discrete format. MapFormats.cpp tells the formats apart and loads maps.

#include <tinyxml2.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <sstream>

#include "DiscreteFormat.hpp"
#include "lhmp/io/TextFile.hpp"
#include "lhmp/mod/Error.hpp"

namespace lhmp::io {
namespace {

using detail::kDiscreteMagic;
using detail::kDiscreteVersion;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Groups rows into locations: rows with the same (x, y) belong to one location, in order of first
// appearance.
class LocationCollector {
 public:
  MapLocation& at(double x, double y) {
    const auto key = std::make_pair(x, y);
    auto it = index_.find(key);
    if (it == index_.end()) {
      it = index_.emplace(key, locations_.size()).first;
      MapLocation loc;
      loc.x_m = x;
      loc.y_m = y;
      locations_.push_back(loc);
    }
    return locations_[it->second];
  }
  std::vector<MapLocation> take() { return std::move(locations_); }

 private:
  std::map<std::pair<double, double>, std::size_t> index_;
  std::vector<MapLocation> locations_;
};

double parseDoubleOrNan(std::string_view text, const std::string& path, std::size_t line,
                        std::size_t field, const char* name) {
  if (text == "nan" || text == "NaN") return kNaN;
  return parseFiniteDouble(text, path, line, field, name);
}

std::string fmtOrNan(double v) { return std::isnan(v) ? "nan" : formatDouble(v); }

// The largest finite count (cliff-python-csv column 10) over every row of the map; 0 if none.
double largestCount(const std::vector<MapLocation>& locations) {
  double max_count = 0.0;
  for (const auto& l : locations)
    for (const auto& c : l.components)
      if (std::isfinite(c.extra[0])) max_count = std::max(max_count, c.extra[0]);
  return max_count;
}

// The ratio columns (matlab 10 and 11, python 10) may hold NaN: an unknown q or p, as Matlab's
// dlmwrite and numpy write it (our writers write "NaN" for a ratio the map does not know).
bool isRatioColumn(bool matlab, std::size_t i) { return matlab ? i >= 9 : i == 9; }

std::vector<MapLocation> readCliffCsv(const std::string& path, bool matlab) {
  const std::size_t ncol = matlab ? 11 : 10;
  LineReader reader(path);
  LocationCollector locs;
  std::string line;
  std::size_t rows = 0;
  while (reader.next(line)) {
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    const std::size_t ln = reader.lineNumber();
    const auto f = splitFields(line, ",");
    if (f.size() != ncol)
      throw ParseError(where(path, ln) + "expected " + std::to_string(ncol) +
                       " comma-separated fields (" +
                       (matlab ? "cliff-matlab-csv: x, y, theta, rho, 4 covariance (theta, rho), "
                                 "weight, two ratios"
                               : "cliff-python-csv: x, y, rho, theta, 4 covariance (rho, theta), "
                                 "weight, count") +
                       "), found " + std::to_string(f.size()));
    double v[11];
    static const char* kMatlabNames[] = {"x",     "y",     "theta",  "rho",     "cov11",  "cov12",
                                         "cov21", "cov22", "weight", "ratio10", "ratio11"};
    static const char* kPythonNames[] = {"x",     "y",     "rho",   "theta",  "cov11",
                                         "cov12", "cov21", "cov22", "weight", "count"};
    for (std::size_t i = 0; i < ncol; ++i) {
      const char* name = matlab ? kMatlabNames[i] : kPythonNames[i];
      v[i] = isRatioColumn(matlab, i) ? parseDoubleOrNan(f[i], path, ln, i + 1, name)
                                      : parseFiniteDouble(f[i], path, ln, i + 1, name);
    }
    MapLocation& loc = locs.at(v[0], v[1]);
    RawComponent c;
    c.weight = v[8];
    if (matlab) {
      c.mean_heading_rad = v[2];
      c.mean_speed_mps = v[3];
      // File covariance is row-major in (θ, ρ) order.
      c.covariance(1, 1) = v[4];
      c.covariance(1, 0) = v[5];
      c.covariance(0, 1) = v[6];
      c.covariance(0, 0) = v[7];
      c.extra[0] = v[9];
      c.extra[1] = v[10];
      if (loc.components.empty()) {
        loc.motion_ratio = v[10];
        loc.observation_ratio = v[9];
      }
    } else {
      c.mean_speed_mps = v[2];
      c.mean_heading_rad = v[3];
      c.covariance(0, 0) = v[4];
      c.covariance(0, 1) = v[5];
      c.covariance(1, 0) = v[6];
      c.covariance(1, 1) = v[7];
      c.extra[0] = v[9];
    }
    loc.components.push_back(c);
    ++rows;
  }
  if (rows == 0) throw ParseError(path + ": no data rows (empty file)");
  auto out = locs.take();
  if (!matlab) {
    // The count column: motion ratio p = the location's count / the largest count on the map.
    const double max_count = largestCount(out);
    for (auto& l : out)
      l.motion_ratio = max_count > 0.0 ? l.components.front().extra[0] / max_count : kNaN;
  }
  return out;
}

bool sameOrBothNan(double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; }

std::string fmtRatio(double v) { return std::isnan(v) ? "NaN" : formatDouble(v); }

std::string countOf(std::size_t n, const char* what) {
  return std::to_string(n) + " " + what + (n == 1 ? "" : "s");
}

// The locations a published CSV file can hold: those with at least one component row (a location
// is only its rows there). Adds the note on the others to `report`.
std::vector<const MapLocation*> locationsWithRows(const std::vector<MapLocation>& locations,
                                                  const char* format, DiscreteWriteReport& report) {
  std::vector<const MapLocation*> kept;
  for (const auto& l : locations)
    if (!l.components.empty()) kept.push_back(&l);
  const std::size_t dropped = locations.size() - kept.size();
  if (dropped > 0)
    report.notes.push_back(std::string(format) + " has no row for a location without components: " +
                           std::to_string(dropped) + " of " +
                           countOf(locations.size(), "location") +
                           " not written (they hold no mixture and never answer a query)");
  report.written = kept.size();
  return kept;
}

// Python counts that reproduce every location's p exactly: the first rows' counts over the largest
// count are the p's (a map read from a cliff-python-csv file, whose p were derived so).
bool countsGiveP(const std::vector<const MapLocation*>& locs) {
  double max_count = 0.0;
  for (const auto* l : locs)
    for (const auto& c : l->components) {
      if (!std::isfinite(c.extra[0]) || c.extra[0] < 0.0) return false;
      max_count = std::max(max_count, c.extra[0]);
    }
  if (!(max_count > 0.0)) return false;
  for (const auto* l : locs)
    if (!sameOrBothNan(l->components.front().extra[0] / max_count, l->motion_ratio)) return false;
  return true;
}

// Matlab ratio columns that give the location's (q, p) as read: the first row's columns 10, 11
// (a map read from a cliff-matlab-csv file). Other rows' columns are then kept as they are.
bool rowsGiveQP(const MapLocation& l) {
  const auto& c = l.components.front();
  return sameOrBothNan(c.extra[0], l.observation_ratio) &&
         sameOrBothNan(c.extra[1], l.motion_ratio);
}

void appendRow(std::string& out, const std::vector<double>& v, std::size_t ratio_from) {
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i) out += ',';
    out += i >= ratio_from ? fmtRatio(v[i]) : formatDouble(v[i]);
  }
  out += '\n';
}

// What every discrete reader requires of a row, checked before a writer writes (the writers wrote
// NaN positions and speeds their own readers then refused): a finite position, weight, mean and
// covariance per component. p, q and the extra columns may be NaN (unknown).
void requireWritable(const std::string& path, const std::vector<MapLocation>& locations) {
  for (std::size_t i = 0; i < locations.size(); ++i) {
    const MapLocation& l = locations[i];
    const auto bad = [&](const std::string& what, double v) {
      throw InvalidArgument(path + ": cannot write location " + std::to_string(i) + " (x " +
                            formatDouble(l.x_m) + ", y " + formatDouble(l.y_m) + "): " + what +
                            " = " + formatDouble(v) + "; must be finite (the readers refuse it)");
    };
    if (!std::isfinite(l.x_m)) bad("x", l.x_m);
    if (!std::isfinite(l.y_m)) bad("y", l.y_m);
    for (std::size_t k = 0; k < l.components.size(); ++k) {
      const RawComponent& c = l.components[k];
      const std::string ck = "component " + std::to_string(k) + " ";
      if (!std::isfinite(c.weight)) bad(ck + "weight", c.weight);
      if (!std::isfinite(c.mean_speed_mps)) bad(ck + "mean speed", c.mean_speed_mps);
      if (!std::isfinite(c.mean_heading_rad)) bad(ck + "mean heading", c.mean_heading_rad);
      for (int e = 0; e < 4; ++e)
        if (!std::isfinite(c.covariance(e / 2, e % 2)))
          bad(ck + "covariance", c.covariance(e / 2, e % 2));
    }
  }
}

DiscreteWriteReport writeCliffCsv(const std::string& path,
                                  const std::vector<MapLocation>& locations, bool matlab) {
  requireWritable(path, locations);
  DiscreteWriteReport report;
  const auto locs =
      locationsWithRows(locations, matlab ? "cliff-matlab-csv" : "cliff-python-csv", report);
  std::string out;
  if (matlab) {
    // Column 10 is q, column 11 is p (what the reader takes from a location's first row).
    for (const auto* l : locs) {
      const bool keep_rows = rowsGiveQP(*l);
      for (const auto& c : l->components) {
        const auto& C = c.covariance;
        appendRow(out,
                  {l->x_m, l->y_m, c.mean_heading_rad, c.mean_speed_mps, C(1, 1), C(1, 0), C(0, 1),
                   C(0, 0), c.weight, keep_rows ? c.extra[0] : l->observation_ratio,
                   keep_rows ? c.extra[1] : l->motion_ratio},
                  9);
      }
    }
  } else {
    // Column 10 is a count; the reader's p is a location's count over the map's largest. Counts
    // that give p are kept; otherwise every row of a location gets its p as the count, so that p
    // reads back relative to the largest p.
    const bool keep_counts = countsGiveP(locs);
    double max_p = 0.0;
    std::size_t with_p = 0, with_q = 0;
    for (const auto* l : locs) {
      if (std::isfinite(l->motion_ratio)) max_p = std::max(max_p, l->motion_ratio);
      with_p += std::isfinite(l->motion_ratio);
      with_q += std::isfinite(l->observation_ratio);
    }
    if (!keep_counts && max_p > 0.0 && max_p != 1.0)
      report.notes.push_back(
          "cliff-python-csv holds p only relative to the map's largest (a count over the largest "
          "count): p is written as the count and reads back divided by " +
          formatDouble(max_p) + ", the largest p of the map");
    if (!keep_counts && max_p == 0.0 && with_p > 0)
      report.notes.push_back(
          "cliff-python-csv holds p only relative to the map's largest: no location has a p > 0, "
          "so p reads back unknown");
    if (with_q > 0)
      report.notes.push_back("cliff-python-csv has no q column: the observation ratio q of " +
                             countOf(with_q, "location") + " is not written (reads back unknown)");
    for (const auto* l : locs)
      for (const auto& c : l->components) {
        const auto& C = c.covariance;
        appendRow(out,
                  {l->x_m, l->y_m, c.mean_speed_mps, c.mean_heading_rad, C(0, 0), C(0, 1), C(1, 0),
                   C(1, 1), c.weight, keep_counts ? c.extra[0] : l->motion_ratio},
                  9);
      }
  }
  writeFileAtomically(path, out);
  return report;
}

// ---- XML ----

const tinyxml2::XMLElement* child(const tinyxml2::XMLElement* e, const char* name) {
  return e ? e->FirstChildElement(name) : nullptr;
}

double xmlNumber(const tinyxml2::XMLElement* e, const std::string& path, const char* what,
                 bool allow_empty) {
  if (!e) {
    if (allow_empty) return kNaN;
    throw ParseError(path + ": missing <" + what + ">");
  }
  const char* text = e->GetText();
  const int line = e->GetLineNum();
  if (!text || std::string_view(text).find_first_not_of(" \t\r\n") == std::string_view::npos) {
    if (allow_empty) return kNaN;
    throw ParseError(where(path, line) + "<" + what + "> is empty, expected a number");
  }
  std::string_view t(text);
  while (!t.empty() && std::isspace(static_cast<unsigned char>(t.front()))) t.remove_prefix(1);
  while (!t.empty() && std::isspace(static_cast<unsigned char>(t.back()))) t.remove_suffix(1);
  return parseFiniteDouble(t, path, line, 1, what);
}

}  // namespace

std::vector<MapLocation> readCliffMatlabCsv(const std::string& path) {
  return readCliffCsv(path, true);
}
std::vector<MapLocation> readCliffPythonCsv(const std::string& path) {
  return readCliffCsv(path, false);
}
DiscreteWriteReport writeCliffMatlabCsv(const std::string& path,
                                        const std::vector<MapLocation>& l) {
  return writeCliffCsv(path, l, true);
}
DiscreteWriteReport writeCliffPythonCsv(const std::string& path,
                                        const std::vector<MapLocation>& l) {
  return writeCliffCsv(path, l, false);
}

std::vector<MapLocation> readCliffXml(const std::string& path) {
  const std::string text = readWholeFile(path);
  tinyxml2::XMLDocument doc;
  if (doc.Parse(text.data(), text.size()) != tinyxml2::XML_SUCCESS)
    throw ParseError(where(path, static_cast<std::size_t>(std::max(doc.ErrorLineNum(), 0))) +
                     "malformed XML (" + doc.ErrorStr() + ")");
  const auto* map = doc.FirstChildElement("map");
  if (!map) throw ParseError(path + ": no <map> root element (not a CLiFF-map XML file)");
  const auto* locations = map->FirstChildElement("locations");
  if (!locations) throw ParseError(where(path, map->GetLineNum()) + "<map> has no <locations>");
  std::vector<MapLocation> out;
  for (const auto* loc = locations->FirstChildElement("location"); loc;
       loc = loc->NextSiblingElement("location")) {
    MapLocation l;
    const auto* pose = child(loc, "pose");
    if (!pose) throw ParseError(where(path, loc->GetLineNum()) + "<location> has no <pose>");
    l.x_m = xmlNumber(child(pose, "x"), path, "pose/x", false);
    l.y_m = xmlNumber(child(pose, "y"), path, "pose/y", false);
    l.motion_ratio = xmlNumber(child(loc, "p"), path, "p", true);
    l.observation_ratio = xmlNumber(child(loc, "q"), path, "q", true);
    for (const auto* d = loc->FirstChildElement("distribution"); d;
         d = d->NextSiblingElement("distribution")) {
      RawComponent c;
      c.extra[0] = xmlNumber(child(d, "Cluster"), path, "Cluster", true);
      c.weight = xmlNumber(child(d, "P"), path, "P", false);
      const auto* m = child(d, "M");
      if (!m) throw ParseError(where(path, d->GetLineNum()) + "<distribution> has no <M>");
      c.mean_heading_rad = xmlNumber(child(m, "th"), path, "M/th", false);
      c.mean_speed_mps = xmlNumber(child(m, "r"), path, "M/r", false);
      const auto* cov = child(d, "Cov");
      if (!cov) throw ParseError(where(path, d->GetLineNum()) + "<distribution> has no <Cov>");
      // (θ, ρ) order in the file.
      c.covariance(1, 1) = xmlNumber(child(cov, "e_11"), path, "Cov/e_11", false);
      c.covariance(1, 0) = xmlNumber(child(cov, "e_12"), path, "Cov/e_12", false);
      c.covariance(0, 1) = xmlNumber(child(cov, "e_21"), path, "Cov/e_21", false);
      c.covariance(0, 0) = xmlNumber(child(cov, "e_22"), path, "Cov/e_22", false);
      l.components.push_back(c);
    }
    out.push_back(std::move(l));
  }
  if (out.empty()) throw ParseError(path + ": <locations> holds no <location>");
  return out;
}

DiscreteWriteReport writeCliffXml(const std::string& path,
                                  const std::vector<MapLocation>& locations) {
  requireWritable(path, locations);
  double x_min = INFINITY, x_max = -INFINITY, y_min = INFINITY, y_max = -INFINITY;
  for (const auto& l : locations) {
    x_min = std::min(x_min, l.x_m);
    x_max = std::max(x_max, l.x_m);
    y_min = std::min(y_min, l.y_m);
    y_max = std::max(y_max, l.y_m);
  }
  std::ostringstream o;
  o << "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n<map version=\"0.1\">\n   <parameters>\n";
  auto tag = [&](int indent, const char* name, double v) {
    o << std::string(indent, ' ') << "<" << name;
    if (std::isnan(v))
      o << "/>\n";
    else
      o << ">" << formatDouble(v) << "</" << name << ">\n";
  };
  tag(6, "x_min", locations.empty() ? 0 : x_min);
  tag(6, "x_max", locations.empty() ? 0 : x_max);
  tag(6, "y_min", locations.empty() ? 0 : y_min);
  tag(6, "y_max", locations.empty() ? 0 : y_max);
  tag(6, "step", 1);
  tag(6, "radious", 1);
  tag(6, "wind", 0);
  o << "   </parameters>\n   <locations>\n";
  for (std::size_t i = 0; i < locations.size(); ++i) {
    const auto& l = locations[i];
    o << "      <location>\n";
    tag(9, "id", static_cast<double>(i + 1));
    tag(9, "p", l.motion_ratio);
    tag(9, "q", l.observation_ratio);
    o << "         <pose>\n";
    tag(12, "x", l.x_m);
    tag(12, "y", l.y_m);
    o << "         </pose>\n";
    for (const auto& c : l.components) {
      o << "         <distribution>\n";
      tag(12, "Cluster", c.extra[0]);
      tag(12, "P", c.weight);
      o << "            <M>\n";
      tag(15, "th", c.mean_heading_rad);
      tag(15, "r", c.mean_speed_mps);
      o << "            </M>\n            <Cov>\n";
      tag(15, "e_11", c.covariance(1, 1));
      tag(15, "e_12", c.covariance(1, 0));
      tag(15, "e_21", c.covariance(0, 1));
      tag(15, "e_22", c.covariance(0, 0));
      o << "            </Cov>\n         </distribution>\n";
    }
    o << "      </location>\n";
  }
  o << "   </locations>\n   <locations_sparse/>\n</map>\n";
  writeFileAtomically(path, o.str());
  DiscreteWriteReport report;
  report.written = locations.size();
  return report;
}

// ---- Our discrete format ----

std::vector<MapLocation> readLhmpDiscrete(const std::string& path) {
  LineReader reader(path);
  std::string line;
  if (!reader.next(line) || line.rfind(kDiscreteMagic, 0) != 0)
    throw ParseError(where(path, 1) + "not an lhmp discrete map (expected first line '" +
                     kDiscreteMagic + " " + std::to_string(kDiscreteVersion) + "')");
  const std::string ver = line.substr(std::strlen(kDiscreteMagic));
  const bool v1 = ver == " 1";
  if (!v1 && ver != " " + std::to_string(kDiscreteVersion))
    throw ParseError(where(path, 1) + "unsupported lhmp-discrete-map version '" + ver +
                     "'; this build reads versions 1 and " + std::to_string(kDiscreteVersion));
  std::vector<MapLocation> out;
  std::size_t expected_components = 0, total_components = 0, end_line = 0;
  while (reader.next(line)) {
    if (line.empty() || line[0] == '#') continue;
    const std::size_t ln = reader.lineNumber();
    if (end_line != 0)
      throw ParseError(where(path, ln) + "a record after the end record of line " +
                       std::to_string(end_line));
    const auto f = splitFields(line, ",");
    if (f[0] == "E" && !v1) {  // E,<locations>,<components>: the file's last record
      if (expected_components != 0)
        throw ParseError(where(path, ln) + "previous location lacks " +
                         std::to_string(expected_components) + " component line(s)");
      if (f.size() != 3)
        throw ParseError(where(path, ln) +
                         "end line needs 3 fields (E,locations,components), found " +
                         std::to_string(f.size()));
      const double nl = parseFiniteDouble(f[1], path, ln, 2, "locations");
      const double nc = parseFiniteDouble(f[2], path, ln, 3, "components");
      if (nl != static_cast<double>(out.size()) || nc != static_cast<double>(total_components))
        throw ParseError(where(path, ln) + "the end line counts " + std::string(f[1]) +
                         " location(s) and " + std::string(f[2]) +
                         " component(s); the file holds " + std::to_string(out.size()) + " and " +
                         std::to_string(total_components) + " (a damaged file?)");
      end_line = ln;
    } else if (f[0] == "L") {
      if (expected_components != 0)
        throw ParseError(where(path, ln) + "previous location lacks " +
                         std::to_string(expected_components) + " component line(s)");
      if (f.size() != 6)
        throw ParseError(where(path, ln) + "location line needs 6 fields (L,x,y,p,q,n), found " +
                         std::to_string(f.size()));
      MapLocation l;
      l.x_m = parseFiniteDouble(f[1], path, ln, 2, "x");
      l.y_m = parseFiniteDouble(f[2], path, ln, 3, "y");
      l.motion_ratio = parseDoubleOrNan(f[3], path, ln, 4, "p");
      l.observation_ratio = parseDoubleOrNan(f[4], path, ln, 5, "q");
      const double n = parseFiniteDouble(f[5], path, ln, 6, "n");
      if (n < 0 || n != std::floor(n) || n > 1e6)
        throw ParseError(where(path, ln) + "field 6 (n): must be a count of components");
      expected_components = static_cast<std::size_t>(n);
      out.push_back(std::move(l));
    } else if (f[0] == "C") {
      if (out.empty() || expected_components == 0)
        throw ParseError(where(path, ln) + "component line without a location expecting it");
      if (f.size() != 10)
        throw ParseError(where(path, ln) +
                         "component line needs 10 fields (C,w,mu_rho,mu_theta,c_rr,c_rt,c_tr,"
                         "c_tt,extra1,extra2), found " +
                         std::to_string(f.size()) + "");
      static const char* kNames[] = {"C",    "weight", "mu_rho", "mu_theta", "c_rr",
                                     "c_rt", "c_tr",   "c_tt",   "extra1",   "extra2"};
      RawComponent c;
      c.weight = parseFiniteDouble(f[1], path, ln, 2, kNames[1]);
      c.mean_speed_mps = parseFiniteDouble(f[2], path, ln, 3, kNames[2]);
      c.mean_heading_rad = parseFiniteDouble(f[3], path, ln, 4, kNames[3]);
      c.covariance(0, 0) = parseFiniteDouble(f[4], path, ln, 5, kNames[4]);
      c.covariance(0, 1) = parseFiniteDouble(f[5], path, ln, 6, kNames[5]);
      c.covariance(1, 0) = parseFiniteDouble(f[6], path, ln, 7, kNames[6]);
      c.covariance(1, 1) = parseFiniteDouble(f[7], path, ln, 8, kNames[7]);
      c.extra[0] = parseDoubleOrNan(f[8], path, ln, 9, kNames[8]);
      c.extra[1] = parseDoubleOrNan(f[9], path, ln, 10, kNames[9]);
      out.back().components.push_back(c);
      --expected_components;
      ++total_components;
    } else {
      throw ParseError(where(path, ln) + "field 1: expected " +
                       (v1 ? "'L' or 'C'" : "'L', 'C' or 'E'") + ", found '" + std::string(f[0]) +
                       "'");
    }
  }
  if (expected_components != 0)
    throw ParseError(path + ": file ends before the last location's " +
                     std::to_string(expected_components) + " component line(s) (truncated?)");
  if (!v1 && end_line == 0)
    throw ParseError(path + ": file ends without its end line 'E,<locations>,<components>' after " +
                     std::to_string(out.size()) + " location(s) (truncated?)");
  return out;
}

DiscreteWriteReport writeLhmpDiscrete(const std::string& path,
                                      const std::vector<MapLocation>& locations) {
  requireWritable(path, locations);
  std::string o = std::string(kDiscreteMagic) + " " + std::to_string(kDiscreteVersion) + "\n";
  o += "# L,x_m,y_m,motion_ratio_p,observation_ratio_q,n_components\n";
  o += "# C,weight,mean_speed_mps,mean_heading_rad,cov_rr,cov_rt,cov_tr,cov_tt,extra1,extra2\n";
  o += "# E,locations,components (the last record)\n";
  std::size_t components = 0;
  for (const auto& l : locations) {
    components += l.components.size();
    o += "L," + formatDouble(l.x_m) + "," + formatDouble(l.y_m) + "," + fmtOrNan(l.motion_ratio) +
         "," + fmtOrNan(l.observation_ratio) + "," + std::to_string(l.components.size()) + "\n";
    for (const auto& c : l.components) {
      o += "C," + formatDouble(c.weight) + "," + formatDouble(c.mean_speed_mps) + "," +
           formatDouble(c.mean_heading_rad) + "," + formatDouble(c.covariance(0, 0)) + "," +
           formatDouble(c.covariance(0, 1)) + "," + formatDouble(c.covariance(1, 0)) + "," +
           formatDouble(c.covariance(1, 1)) + "," + fmtOrNan(c.extra[0]) + "," +
           fmtOrNan(c.extra[1]) + "\n";
    }
  }
  o += "E," + std::to_string(locations.size()) + "," + std::to_string(components) + "\n";
  writeFileAtomically(path, o);
  DiscreteWriteReport report;
  report.written = locations.size();
  return report;
}

std::vector<MapLocation> readDiscreteLocations(const std::string& path, const std::string& format) {
  if (format == "lhmp-discrete") return readLhmpDiscrete(path);
  if (format == "cliff-matlab-csv") return readCliffMatlabCsv(path);
  if (format == "cliff-python-csv") return readCliffPythonCsv(path);
  if (format == "cliff-xml") return readCliffXml(path);
  throw InvalidArgument("discrete map format '" + format +
                        "' is unknown; known: lhmp-discrete, cliff-matlab-csv, cliff-python-csv, "
                        "cliff-xml");
}

DiscreteWriteReport writeDiscreteLocations(const std::string& path, const std::string& format,
                                           const std::vector<MapLocation>& locations) {
  if (format == "lhmp-discrete") return writeLhmpDiscrete(path, locations);
  if (format == "cliff-matlab-csv") return writeCliffMatlabCsv(path, locations);
  if (format == "cliff-python-csv") return writeCliffPythonCsv(path, locations);
  if (format == "cliff-xml") return writeCliffXml(path, locations);
  throw InvalidArgument("discrete map format '" + format +
                        "' is unknown; known: lhmp-discrete, cliff-matlab-csv, cliff-python-csv, "
                        "cliff-xml");
}

}  // namespace lhmp::io
