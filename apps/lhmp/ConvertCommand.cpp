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
      "Example:\n  lhmp convert --map $LHMP_DATA_DIR/atc/mods/cliff_map_atc_planning.xml \\\n"
      "    --to lhmp-discrete --out atc_planning.lhmp");
  cmd->add_option("--map", a->in, "Input map file")->required();
  cmd->add_option("--map-format", a->in_format, "Input format (default: detect from the file)");
  cmd->add_option("--to", a->to, "Output format")->required();
  outputFile(cmd->add_option("--out", a->out, "Output file (written atomically)"))->required();
  cmd->callback([a] {
    std::string fmt = a->in_format;
    if (fmt.empty() || fmt == "auto") {
      const auto map = io::loadMap(a->in, "");
      const auto* d = dynamic_cast<const DiscreteMap*>(map.get());
      if (!d)
        throw InvalidArgument(a->in + ": convert handles discrete maps only (this is a " +
                              map->typeName() + ")");
      io::writeDiscreteLocations(a->out, a->to, d->locations());
      std::cout << "wrote " << d->locations().size() << " locations to " << a->out << "\n";
      return;
    }
    const auto locs = io::readDiscreteLocations(a->in, fmt);
    io::writeDiscreteLocations(a->out, a->to, locs);
    std::cout << "wrote " << locs.size() << " locations to " << a->out << "\n";
  });
}

}  // namespace lhmp::app
