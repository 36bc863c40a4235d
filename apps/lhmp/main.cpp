// lhmp: one command-line tool with subcommands. Every failure prints one clear message and exits
// non-zero.

#include <CLI/CLI.hpp>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <iostream>

#include "Commands.hpp"
#include "CommonOptions.hpp"
#include "lhmp/mod/AtomicFile.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/nemo/NemoMap.hpp"
#include "lhmp/stef/StefMap.hpp"

namespace {

// Results and help go to standard output: a run whose output was lost (a full disk behind
// `> file`, /dev/full) must not exit 0. A closed pipe ends the run by SIGPIPE, as usual.
int checkedExit(int status) {
  errno = 0;  // the reason below is the flush's own
  std::cout.flush();
  const bool lost = !std::cout || std::fflush(stdout) != 0 || std::ferror(stdout);
  if (lost) {
    const int e = errno;
    std::cerr << "lhmp: error: standard output: cannot write"
              << (e != 0 ? std::string(": ") + std::strerror(e) : std::string()) << "\n";
    return status == 0 ? 1 : status;
  }
  return status;
}

int run(int argc, char** argv) {
  CLI::App app{"lhmp — long-term human motion prediction on maps of dynamics"};
  app.require_subcommand(1);
  app.footer(
      "The examples name recordings and the authors' maps under $LHMP_DATA_DIR, the data location "
      "(default: datasets/ in the source tree), where scripts/get-data installs them "
      "(docs/data.md).");
  try {
    // Backends in their own targets register their map formats here (before commands list them).
    lhmp::nemo::registerMapFormats();
    lhmp::stef::registerMapFormats();
    lhmp::app::addEvalNllCommand(app);
    lhmp::app::addCompareNllCommand(app);
    lhmp::app::addConvertCommand(app);
    lhmp::app::addTrainCommand(app);
    lhmp::app::addExportCommand(app);
    lhmp::app::addPredictCommand(app);
    lhmp::app::addCvmNoiseCommand(app);
    lhmp::app::addCalibrateCommand(app);
    lhmp::app::addBuildCommand(app);
    lhmp::app::addPlanCommand(app);
    lhmp::app::addRenderCommand(app);
    lhmp::app::addUpdateCommand(app);
    lhmp::app::addImportTorchCommand(app);
    lhmp::app::addPackCommand(app);
    lhmp::app::addForecasterCommand(app);
    lhmp::app::addViewCommand(app);
    lhmp::app::addCommonFlags(app);  // --quiet on every subcommand
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const lhmp::Error& e) {
    std::cerr << "lhmp: error: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "lhmp: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  lhmp::removeTemporaryFilesOnSignals();  // Ctrl-C leaves no half-written temporary behind
  const int status = run(argc, argv);
  return checkedExit(status);
}
