#pragma once
// What both executables do with a parsed command line: run the chosen subcommand and turn
// its errors into one line on stderr and an exit code (docs/cli.md).

#include <CLI/CLI.hpp>
#include <set>
#include <string>

#include "commands.hpp"

namespace voxmatch::cli {

/// Parses argv into `app` and runs what the chosen subcommand left in `runner`. Under an MPI
/// launcher with several ranks (dist::Cluster) every rank runs the subcommand, only rank 0
/// prints (the others' stdout and stderr are discarded), and every rank exits with rank 0's
/// code; a subcommand not in `scale_out` is refused there with one error line
/// (docs/scale-out.md).
[[nodiscard]] int runApp(CLI::App& app, Runner& runner, int argc, char** argv,
                         const std::set<std::string>& scale_out = {});

}  // namespace voxmatch::cli
