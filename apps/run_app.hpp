#pragma once
// What both executables do with a parsed command line: run the chosen subcommand and turn
// its errors into one line on stderr and an exit code (docs/cli.md).

#include <CLI/CLI.hpp>

#include "commands.hpp"

namespace voxmatch::cli {

/// Parses argv into `app` and runs what the chosen subcommand left in `runner`.
[[nodiscard]] int runApp(CLI::App& app, Runner& runner, int argc, char** argv);

}  // namespace voxmatch::cli
