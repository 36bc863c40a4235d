#pragma once
// Each `lhmp` subcommand lives in its own file and registers itself here. A command adds its
// options to the CLI11 subcommand and sets its callback; errors are thrown as lhmp::Error.

#include <CLI/CLI.hpp>

namespace lhmp::app {

void addEvalNllCommand(CLI::App& app);
void addCompareNllCommand(CLI::App& app);
void addConvertCommand(CLI::App& app);
void addTrainCommand(CLI::App& app);
void addExportCommand(CLI::App& app);
void addPredictCommand(CLI::App& app);
void addCvmNoiseCommand(CLI::App& app);
void addCalibrateCommand(CLI::App& app);
void addBuildCommand(CLI::App& app);
void addPlanCommand(CLI::App& app);
void addRenderCommand(CLI::App& app);
void addUpdateCommand(CLI::App& app);
void addImportTorchCommand(CLI::App& app);
void addPackCommand(CLI::App& app);
void addForecasterCommand(CLI::App& app);
void addViewCommand(CLI::App& app);

}  // namespace lhmp::app
