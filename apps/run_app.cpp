#include "run_app.hpp"

#include <exception>
#include <filesystem>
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
  } catch (const std::filesystem::filesystem_error& e) {
    // What the file system refuses (a symbolic link loop, no permission, a full disk) is the
    // environment's or the user's, never an internal error.
    const std::filesystem::path& where = e.path1().empty() ? e.path2() : e.path1();
    std::cerr << "error: " << DataError(where, 0, e.code().message()).what() << '\n';
  } catch (const std::exception& e) {
    std::cerr << "internal error: " << e.what() << '\n';
    return kExitInternal;
  }
  return kExitBadInput;
}

}  // namespace voxmatch::cli
