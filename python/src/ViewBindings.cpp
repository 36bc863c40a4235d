// lhmp.view (docs/python.md): the page of `lhmp view`, written by the same library function
// (lhmp::viz::writeView), so the CLI and Python produce the same file.

#include <optional>
#include <string>

#include "Common.hpp"
#include "lhmp/io/DataReaders.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/occupancy/OccupancyMap.hpp"
#include "lhmp/viz/HtmlView.hpp"

namespace lhmp::python {
namespace {

std::string optionalPath(const py::object& o, const char* name) {
  return optionalPathArg(o, name).value_or("");
}

py::dict view(const std::shared_ptr<MapHandle>& map, const py::object& out,
              const py::object& occupancy, std::optional<double> utc_offset_h,
              const py::object& per_sample, const py::object& predictions, const py::object& data,
              const py::object& plans, const std::string& data_format, const std::string& title) {
  if (!map || !map->map) throw InvalidArgument("view: map is None");
  const std::string path = pathArg(out, "out");
  {
    std::vector<NamedPath> inputs;
    if (!map->path.empty()) inputs.push_back({"map", map->path});
    if (!occupancy.is_none())
      addOccupancyPaths(inputs, "occupancy", pathArg(occupancy, "occupancy"));
    addInputPaths(inputs, "per_sample", per_sample);
    addInputPaths(inputs, "predictions", predictions);
    addInputPaths(inputs, "data", data);
    addInputPaths(inputs, "plans", plans);
    checkOutputs({{"out", path}}, inputs);
  }
  viz::ViewOptions o;
  o.utc_offset_h = utc_offset_h;
  std::optional<occupancy::OccupancyMap> occ;
  if (!occupancy.is_none())
    occ = occupancy::OccupancyMap::load(optionalPath(occupancy, "occupancy"));
  o.occupancy = occ ? &*occ : nullptr;
  o.per_sample_csv = optionalPath(per_sample, "per_sample");
  o.predictions_csv = optionalPath(predictions, "predictions");
  if (!plans.is_none()) o.plan_csvs = fileList(plans, "plans");
  if (!title.empty()) o.title = title;
  if (!o.predictions_csv.empty() && data.is_none())
    throw InvalidArgument(
        "view: predictions needs data (the recordings predicted on, for the "
        "truth beside the rollouts)");
  if (o.predictions_csv.empty() && !data.is_none())
    throw InvalidArgument("view: data gives the truth of predictions; give predictions too");
  Dataset truth;
  viz::ViewSummary s;
  {
    const auto files = data.is_none() ? std::vector<std::string>() : fileList(data);
    py::gil_scoped_release release;
    if (!files.empty()) {
      io::DataOptions dopt;
      dopt.format = io::parseDataFormat(data_format);
      truth = io::loadDataset(files, dopt);
      o.truth = &truth.trajectories;
    }
    s = viz::writeView(*map->map, o, path);
  }
  py::dict d;
  d["path"] = path;
  d["bytes"] = s.bytes;
  d["frames"] = s.frames;
  d["cell_m"] = s.cell_m;
  d["cells"] = s.cells;
  d["nll_samples"] = s.nll_samples;
  d["trajectories"] = s.trajectories;
  d["trajectories_in"] = s.trajectories_in;
  d["plans"] = s.plans;
  return d;
}

}  // namespace

void bindView(py::module_& m) {
  m.def("view", &view, py::arg("map"), py::arg("out"), py::arg("occupancy") = py::none(),
        py::arg("utc_offset_h") = py::none(), py::arg("per_sample") = py::none(),
        py::arg("predictions") = py::none(), py::arg("data") = py::none(),
        py::arg("plans") = py::none(), py::arg("data_format") = "atc", py::arg("title") = "",
        "Writes the self-contained HTML page of `lhmp view` (the same library function): map, "
        "occupancy (map_server YAML: the walls), utc_offset_h (local clock), per_sample (eval-nll "
        "--per-sample CSV), predictions (predict --csv) with data (the recordings, for the "
        "truth), plans (plan --csv paths). Returns a dict: path, bytes, frames, cell_m, cells, "
        "nll_samples, trajectories, trajectories_in, plans");
}

}  // namespace lhmp::python
