// voxmatch-ssl: the learning subcommands of voxmatch (train, linear-eval), on libtorch.
// `voxmatch train …` and `voxmatch linear-eval …` run this executable.

#include "commands.hpp"
#include "run_app.hpp"

int main(int argc, char** argv) {
  using namespace voxmatch;
  CLI::App app{"voxmatch: self-supervised learning on mined positives"};
  app.name("voxmatch");
  app.require_subcommand(1);
  app.set_version_flag("--version", "voxmatch 0.1.0");
  cli::Runner runner;
  cli::registerTrain(app, runner);
  cli::registerLinearEval(app, runner);
  return cli::runApp(app, runner, argc, argv);
}
