// voxmatch: one binary, one subcommand per file in apps/. The learning subcommands (train,
// linear-eval) live in the voxmatch-ssl executable beside it, which links libtorch, so that
// the other subcommands start without loading it; voxmatch hands those command lines over.

#include <glog/logging.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <string_view>

#include "commands.hpp"
#include "run_app.hpp"

namespace {

// Replaces this process with voxmatch-ssl (beside this executable) for the same arguments.
int handOver(char** argv) {
  std::error_code ec;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
  const auto helper = (ec ? std::filesystem::path(argv[0]) : self).parent_path() / "voxmatch-ssl";
  argv[0] = const_cast<char*>(helper.c_str());
  ::execv(helper.c_str(), argv);
  std::cerr << "error: " << helper.string() << ": cannot run the learning commands ("
            << std::strerror(errno) << "; voxmatch-ssl is installed beside voxmatch)\n";
  return voxmatch::cli::kExitBadInput;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace voxmatch;
  if (argc >= 2 &&
      (std::string_view(argv[1]) == "train" || std::string_view(argv[1]) == "linear-eval")) {
    return handOver(argv);
  }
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
  cli::registerPlot(app, runner);
  // Listed here for --help; handed over to voxmatch-ssl above.
  app.add_subcommand("train", "Self-supervised training on the crops of a dataset (libtorch)");
  app.add_subcommand("linear-eval",
                     "Linear evaluation of a trained model on a dataset's held-out sessions");
  return cli::runApp(app, runner, argc, argv, {"mine", "evaluate", "compare", "calibrate"});
}
