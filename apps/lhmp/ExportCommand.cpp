// lhmp export: samples a NeMo map at one time, on a regular grid or at the locations of a discrete
// map, into the published CLiFF-map formats (as the NeMo authors did for their figures and for
// their prediction runs); the file reads back through eval-nll and predict like any discrete map.

#include <cmath>
#include <iostream>

#include "Commands.hpp"
#include "CommonOptions.hpp"
#include "lhmp/io/MapIO.hpp"
#include "lhmp/io/TextFile.hpp"
#include "lhmp/mod/DiscreteMap.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/nemo/NemoMap.hpp"

namespace lhmp::app {
namespace {

// The largest grid export samples: 5e7 points (render's heat maps have the same limit).
constexpr double kMaxGridPoints = 5e7;

struct ExportArgs {
  std::string map_path;
  std::string format = "cliff-python-csv";
  double step_m = 1.0;
  std::vector<double> bounds;
  std::string locations_from;
  std::string locations_format;
  bool step_set = false;
  bool locations_format_set = false;
  double time_s = NAN;
  std::string out;
  int threads = 0;
};

void run(const ExportArgs& a) {
  if (!(a.step_m > 0) || !std::isfinite(a.step_m))
    throw InvalidArgument("--step = " + io::formatDouble(a.step_m) + "; must be finite and > 0");
  if (!std::isfinite(a.time_s)) throw InvalidArgument("--time must be a finite time [s]");
  if (a.format != "cliff-python-csv" && a.format != "cliff-matlab-csv" && a.format != "cliff-xml" &&
      a.format != "lhmp-discrete")
    throw InvalidArgument("--format = " + a.format +
                          "; known: cliff-python-csv, cliff-matlab-csv, cliff-xml, lhmp-discrete");
  if (a.locations_format_set && a.locations_from.empty())
    throw InvalidArgument("--locations-format = '" + a.locations_format +
                          "'; names the format of --locations-from, which is not given");
  const auto map = nemo::loadNemoMap(a.map_path, a.threads);
  const nemo::Normalization& nz = map->model().normalization;
  std::vector<QueryPoint> pts;
  std::vector<MapLocation> locs;  // positions (and p, q) of the output locations
  std::string where;
  if (!a.locations_from.empty()) {
    if (!a.bounds.empty() || a.step_set)
      throw InvalidArgument("--locations-from replaces the grid; drop --bounds and --step");
    const auto src = io::loadMap(a.locations_from, a.locations_format);
    const auto* dm = dynamic_cast<const DiscreteMap*>(src.get());
    if (!dm)
      throw InvalidArgument("--locations-from " + a.locations_from + ": a " + src->typeName() +
                            " map has no locations; give a discrete map (a CLiFF-map file)");
    for (const auto& l : dm->locations()) {
      MapLocation o;
      o.x_m = l.x_m;
      o.y_m = l.y_m;
      o.motion_ratio = l.motion_ratio;
      o.observation_ratio = l.observation_ratio;
      locs.push_back(std::move(o));
      pts.push_back({l.x_m, l.y_m, a.time_s});
    }
    where = "the locations of " + a.locations_from;
  } else {
    Bounds b{nz.x_min, nz.x_max, nz.y_min, nz.y_max};
    if (!a.bounds.empty()) {
      if (a.bounds.size() != 4)
        throw InvalidArgument("--bounds takes 4 values: XMIN XMAX YMIN YMAX");
      b = {a.bounds[0], a.bounds[1], a.bounds[2], a.bounds[3]};
      if (!(b.x_max > b.x_min) || !(b.y_max > b.y_min))
        throw InvalidArgument("--bounds: need XMIN < XMAX and YMIN < YMAX");
    }
    // Counted in double first: a huge extent or a tiny step must not overflow an integer.
    const double nx_d = std::floor((b.x_max - b.x_min) / a.step_m + 1e-9) + 1;
    const double ny_d = std::floor((b.y_max - b.y_min) / a.step_m + 1e-9) + 1;
    if (!(nx_d * ny_d <= kMaxGridPoints))
      throw InvalidArgument("--step = " + io::formatDouble(a.step_m) + " over --bounds " +
                            io::formatDouble(b.x_min) + " " + io::formatDouble(b.x_max) + " " +
                            io::formatDouble(b.y_min) + " " + io::formatDouble(b.y_max) +
                            " gives a grid of " + io::formatDouble(nx_d) + " x " +
                            io::formatDouble(ny_d) + " = " + io::formatDouble(nx_d * ny_d) +
                            " points; at most 5e7: choose a larger --step or smaller --bounds");
    const auto nx = static_cast<long>(nx_d);
    const auto ny = static_cast<long>(ny_d);
    pts.reserve(static_cast<std::size_t>(nx * ny));
    for (long i = 0; i < nx; ++i)
      for (long j = 0; j < ny; ++j) {
        pts.push_back({b.x_min + i * a.step_m, b.y_min + j * a.step_m, a.time_s});
        MapLocation l;
        l.x_m = pts.back().x_m;
        l.y_m = pts.back().y_m;
        // p: the model's coverage there (its training samples in that cell and hour over the
        // 95th percentile of the non-empty cells' counts, capped at 1), if it has one.
        if (const auto c = map->intensity(l.x_m, l.y_m, a.time_s)) l.motion_ratio = *c;
        locs.push_back(std::move(l));
      }
    where = std::to_string(nx) + " × " + std::to_string(ny) + " grid, step " +
            io::formatDouble(a.step_m) + " m";
  }
  const auto mixtures = map->queryBatch(pts);
  std::size_t no_answer = 0;  // outside the model's bounds: kept without components
  for (std::size_t k = 0; k < pts.size(); ++k) {
    MapLocation& l = locs[k];
    if (!mixtures[k]) {
      ++no_answer;
      continue;
    }
    for (const auto& c : mixtures[k]->components()) {
      RawComponent r;
      r.weight = c.weight;
      r.mean_speed_mps = c.mean(0);
      r.mean_heading_rad = c.mean(1);
      r.covariance = c.covariance;
      l.components.push_back(r);
    }
  }
  if (no_answer == locs.size())
    throw InvalidArgument("export: none of the " + std::to_string(locs.size()) + " locations (" +
                          where + ") lies inside the model's bounds (x " +
                          io::formatDouble(nz.x_min) + " .. " + io::formatDouble(nz.x_max) +
                          ", y " + io::formatDouble(nz.y_min) + " .. " +
                          io::formatDouble(nz.y_max) + " m): nothing to write");
  const io::DiscreteWriteReport r = io::writeDiscreteLocations(a.out, a.format, locs);
  for (const auto& note : r.notes) std::cerr << "export: note: " << note << "\n";
  std::cout << "export: " << r.written << " locations (" << where
            << ") at t = " << io::formatDouble(a.time_s) << " written to " << a.out << " ("
            << a.format << ")";
  if (no_answer > 0)
    std::cout << "; " << no_answer << " outside the model's bounds have no components (no "
              << "information there)" << (r.written < locs.size() ? ", not written" : ", kept");
  std::cout << "\n";
}

}  // namespace

void addExportCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "export",
      "Sample a NeMo model at one time, on a grid or at a CLiFF-map's locations, into a CLiFF-map "
      "file.\nExample: lhmp export "
      "--map nemo_atc.nemo --format cliff-python-csv --step 1.0 --time 1351065600 --out nemo.csv");
  auto a = std::make_shared<ExportArgs>();
  cmd->add_option("--map", a->map_path, "NeMo model file")->required();
  cmd->add_option("--format", a->format,
                  "cliff-python-csv (default) | cliff-matlab-csv | cliff-xml | lhmp-discrete");
  addChecked(*cmd, "--step", a->step_m, "Grid step [m] (default 1.0)", Rule::positive())
      ->each([a](const std::string&) { a->step_set = true; });
  addChecked(*cmd, "--bounds", a->bounds, "XMIN XMAX YMIN YMAX [m] (default: the model's bounds)",
             Rule::finite())
      ->expected(4);
  cmd->add_option("--locations-from", a->locations_from,
                  "Sample at the locations of this discrete map (copying their motion and "
                  "observation ratios p, q) instead of on a grid");
  cmd->add_option("--locations-format", a->locations_format,
                  "Format of --locations-from (default: detected; only with --locations-from)")
      ->each([a](const std::string&) { a->locations_format_set = true; });
  addChecked(*cmd, "--time", a->time_s, "Time [s] in the data's time base", Rule::finite())
      ->required();
  outputFile(cmd->add_option("--out", a->out, "Output file"))->required();
  addChecked(*cmd, "--threads", a->threads, "Worker threads (default 0 = all cores)",
             Rule::nonNegative().because("0 = all cores"));
  cmd->callback([a] { run(*a); });
}

}  // namespace lhmp::app
