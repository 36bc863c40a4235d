// lhmp view: one self-contained HTML page to look at a map through the day — time slider, flow
// field, coverage and NLL layers, walls, hover readout, prediction fans with their truth, plans
// with their against-flow colouring (issue #39; lhmp/viz/HtmlView.hpp, docs/viz.md).

#include <cmath>
#include <iomanip>
#include <iostream>
#include <optional>

#include "Commands.hpp"
#include "CommonOptions.hpp"
#include "Progress.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/occupancy/OccupancyMap.hpp"
#include "lhmp/viz/HtmlView.hpp"

namespace lhmp::app {
namespace {

struct ViewArgs {
  MapArgs map;
  DataArgs data;
  std::string occupancy;
  std::optional<double> utc_offset_h;
  std::string per_sample, predictions, out, title;
  std::vector<std::string> plans;
};

void run(const ViewArgs& a) {
  if (a.out.empty()) throw InvalidArgument("--out is required");
  if (!a.predictions.empty() && a.data.files.empty())
    throw InvalidArgument("--predictions " + a.predictions +
                          " needs --data: the recordings predicted on, for the truth beside the "
                          "rollouts (lhmp predict --csv has none)");
  if (a.predictions.empty() && !a.data.files.empty())
    throw InvalidArgument("--data gives the truth of --predictions; give --predictions too");
  const auto map = a.map.load();
  std::optional<occupancy::OccupancyMap> occ;
  if (!a.occupancy.empty()) occ = occupancy::OccupancyMap::load(a.occupancy);
  viz::ViewOptions o;
  o.utc_offset_h = a.utc_offset_h;
  o.occupancy = occ ? &*occ : nullptr;
  o.per_sample_csv = a.per_sample;
  o.predictions_csv = a.predictions;
  o.plan_csvs = a.plans;
  if (!a.title.empty()) o.title = a.title;
  Dataset truth;
  if (!a.predictions.empty()) {
    truth = a.data.load();
    o.truth = &truth.trajectories;
  }
  const auto s = viz::writeView(*map, o, a.out);
  info() << "view: " << s.frames << (s.frames == 1 ? " frame (static map), " : " frames, ")
         << s.cells << " cells of " << s.cell_m << " m";
  if (!a.per_sample.empty()) info() << ", NLL of " << s.nll_samples << " samples";
  if (!a.predictions.empty())
    info() << ", " << s.trajectories << " of " << s.trajectories_in << " predicted trajectories";
  if (s.plans) info() << ", " << s.plans << " plan(s)";
  info() << "\n";
  std::cout << a.out << " (" << std::fixed << std::setprecision(2) << s.bytes / 1e6 << " MB)\n";
}

}  // namespace

void addViewCommand(CLI::App& app) {
  auto a = std::make_shared<ViewArgs>();
  auto* cmd = app.add_subcommand(
      "view",
      "One self-contained HTML page of a map through the day: time slider, flow field, coverage "
      "and NLL layers, walls, hover readout, prediction fans, plans (opens offline)");
  cmd->footer(
      "The page's state lives in its URL fragment, e.g. view.html#t=17:00&layer=flow,walls&"
      "traj=PERSON.INDEX&zoom=3&c=X,Y; Leaflet is inlined from Debian's libjs-leaflet "
      "(/usr/share/javascript/leaflet, or $LHMP_LEAFLET_DIR).\n"
      "Example:\n"
      "  lhmp view --map nemo.nemo --occupancy data/atc/map.yaml --utc-offset-h 9 \\\n"
      "    --per-sample nll_nemo.csv --predictions rollouts.csv \\\n"
      "    --data data/atc/atc-1024-20_test.csv.gz --plan plan_nemo.csv --out view.html");
  a->map.add(*cmd);
  a->data.add(*cmd, false);
  cmd->add_option("--occupancy", a->occupancy, "Occupancy map (ROS map_server YAML): the walls");
  addChecked(*cmd, "--utc-offset-h", a->utc_offset_h,
             "Hours added to the data's time for the local clock on the slider (default: the "
             "map's own offset, else 0)",
             Rule::closed(-24, 24));
  cmd->add_option("--per-sample", a->per_sample,
                  "lhmp eval-nll --per-sample CSV: the NLL heat layer");
  cmd->add_option("--predictions", a->predictions,
                  "lhmp predict --csv rollouts: the prediction fans (needs --data for the truth)");
  cmd->add_option(
      "--plan", a->plans,
      "lhmp plan --csv path(s), after one --plan or several; the JSON beside each (same "
      "name, .json) is its summary");
  cmd->add_option("--title", a->title, "Page title (default: lhmp view)");
  outputFile(cmd->add_option("--out", a->out, "Output HTML page"))->required();
  cmd->callback([a] { run(*a); });
}

}  // namespace lhmp::app
