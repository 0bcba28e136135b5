// voxmatch: one binary, one subcommand per file in apps/.

#include <glog/logging.h>

#include <exception>
#include <iostream>

#include "commands.hpp"
#include "voxmatch/core/error.hpp"

int main(int argc, char** argv) {
  using namespace voxmatch;
  // Ceres reports through glog; the CLI reports every problem itself, in one line.
  FLAGS_minloglevel = google::GLOG_FATAL;
  google::InitGoogleLogging(argv[0]);
  CLI::App app{"voxmatch: mine multi-perspective positive pairs from robot camera logs"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "voxmatch 0.1.0");
  cli::Runner runner;
  cli::registerInfo(app, runner);
  cli::registerImportKitti(app, runner);
  cli::registerSimulate(app, runner);
  cli::registerMine(app, runner);
  cli::registerEvaluate(app, runner);
  cli::registerCalibrate(app, runner);
  cli::registerCompare(app, runner);
  cli::registerCrops(app, runner);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? cli::kExitOk : cli::kExitUsage;
  }
  try {
    return runner();
  } catch (const DataError& e) {
    std::cerr << "error: " << e.what() << '\n';
  } catch (const OptionError& e) {
    std::cerr << "error: " << e.what() << '\n';
  } catch (const std::exception& e) {
    std::cerr << "internal error: " << e.what() << '\n';
    return cli::kExitInternal;
  }
  return cli::kExitBadInput;
}
