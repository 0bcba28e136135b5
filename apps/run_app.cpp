#include "run_app.hpp"

#include <exception>
#include <iostream>

#include "voxmatch/core/error.hpp"

namespace voxmatch::cli {

int runApp(CLI::App& app, Runner& runner, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kExitOk : kExitUsage;
  }
  try {
    return runner();
  } catch (const DataError& e) {
    std::cerr << "error: " << e.what() << '\n';
  } catch (const OptionError& e) {
    std::cerr << "error: " << e.what() << '\n';
  } catch (const std::exception& e) {
    std::cerr << "internal error: " << e.what() << '\n';
    return kExitInternal;
  }
  return kExitBadInput;
}

}  // namespace voxmatch::cli
