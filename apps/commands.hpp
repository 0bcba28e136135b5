#pragma once
// Subcommands of the `voxmatch` CLI. Each registers its options on the app and, when chosen,
// leaves in `runner` the function that does the work and returns the exit code. Errors are
// thrown (voxmatch::DataError, voxmatch::OptionError) and reported by main().

#include <CLI/CLI.hpp>
#include <functional>

namespace voxmatch::cli {

using Runner = std::function<int()>;

/// Exit codes shared by every subcommand (documented in docs/cli.md).
inline constexpr int kExitOk = 0;
inline constexpr int kExitBadInput = 1;   ///< a file, its data or an option is invalid
inline constexpr int kExitUsage = 2;      ///< the command line could not be parsed
inline constexpr int kExitInternal = 70;  ///< a bug: please report it

void registerInfo(CLI::App& app, Runner& runner);
void registerImportKitti(CLI::App& app, Runner& runner);
void registerSimulate(CLI::App& app, Runner& runner);
void registerMine(CLI::App& app, Runner& runner);
void registerEvaluate(CLI::App& app, Runner& runner);
void registerCalibrate(CLI::App& app, Runner& runner);
void registerCompare(CLI::App& app, Runner& runner);
void registerCrops(CLI::App& app, Runner& runner);
void registerTrain(CLI::App& app, Runner& runner);
void registerLinearEval(CLI::App& app, Runner& runner);
void registerPlot(CLI::App& app, Runner& runner);

}  // namespace voxmatch::cli
