// lhmp convert: converts a discrete map between our format and the published CLiFF-map formats.

#include <iostream>

#include "Commands.hpp"
#include "CommonOptions.hpp"
#include "lhmp/io/MapIO.hpp"
#include "lhmp/mod/Error.hpp"

namespace lhmp::app {

void addConvertCommand(CLI::App& app) {
  struct Args {
    std::string in, in_format, to, out;
  };
  auto a = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "convert",
      "Convert a discrete map: lhmp-discrete | cliff-matlab-csv | cliff-python-csv | cliff-xml");
  cmd->footer(
      "Every format holds the mixtures; what a target cannot hold of p, q or the locations is "
      "named on stderr\n(docs/formats.md, \"Converting\").\n"
      "Example:\n  lhmp convert --map $LHMP_DATA_DIR/atc/mods/cliff_map_atc_planning.xml \\\n"
      "    --to lhmp-discrete --out atc_planning.lhmp");
  cmd->add_option("--map", a->in, "Input map file")->required();
  cmd->add_option("--map-format", a->in_format, "Input format (default: detect from the file)");
  cmd->add_option("--to", a->to, "Output format")->required();
  outputFile(cmd->add_option("--out", a->out, "Output file (written atomically)"))->required();
  cmd->callback([a] {
    std::string fmt = a->in_format;
    std::vector<MapLocation> locs;
    if (fmt.empty() || fmt == "auto") {
      const auto map = io::loadMap(a->in, "");
      const auto* d = dynamic_cast<const DiscreteMap*>(map.get());
      if (!d)
        throw InvalidArgument(a->in + ": convert handles discrete maps only (this is a " +
                              map->typeName() + ")");
      locs = d->locations();
    } else {
      locs = io::readDiscreteLocations(a->in, fmt);
    }
    const io::DiscreteWriteReport r = io::writeDiscreteLocations(a->out, a->to, locs);
    // What the target format cannot hold is said even with --quiet: it is part of the result.
    for (const auto& note : r.notes) std::cerr << "convert: note: " << note << "\n";
    std::cout << "wrote " << r.written;
    if (r.written != locs.size()) std::cout << " of " << locs.size();
    std::cout << " locations to " << a->out << " (" << a->to << ")\n";
  });
}

}  // namespace lhmp::app
