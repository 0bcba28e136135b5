#include "run_app.hpp"

#include <malloc.h>

#include <cstdlib>
#include <exception>
#include <filesystem>
#include <iostream>

#include "voxmatch/core/error.hpp"
#include "voxmatch/dist/cluster.hpp"

namespace voxmatch::cli {
namespace {

// Prints what `error` says on one line and returns the exit code it means.
int report(const std::exception_ptr& error) {
  try {
    std::rethrow_exception(error);
  } catch (const DataError& e) {
    std::cerr << "error: " << e.what() << '\n';
  } catch (const OptionError& e) {
    std::cerr << "error: " << e.what() << '\n';
  } catch (const dist::ForwardedError& e) {
    if (e.internal()) {
      std::cerr << "internal error: " << e.what() << '\n';
      return kExitInternal;
    }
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

// Every worker allocates and frees the same few megabytes for each episode it reads and mines.
// glibc hands large freed blocks back to the system, and the next episode then faults in fresh
// zeroed pages (on the paper preset a third of `info`'s time and a tenth of `mine`'s). Keeping
// blocks up to 64 MiB in the heap and trimming it only past 256 MiB free keeps them for reuse;
// peak memory is still that of the episodes in flight. GLIBC_TUNABLES, when set, decides.
void keepFreedMemoryForReuse() {
  if (std::getenv("GLIBC_TUNABLES") != nullptr) return;
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
}

}  // namespace

int runApp(CLI::App& app, Runner& runner, int argc, char** argv,
           const std::set<std::string>& scale_out) {
  keepFreedMemoryForReuse();
  dist::Cluster* cluster = nullptr;
  try {
    cluster = &dist::Cluster::world();
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << '\n';
    return kExitBadInput;
  }
  if (!cluster->root()) {
    // Rank 0 speaks for the run.
    std::cout.rdbuf(nullptr);
    std::cerr.rdbuf(nullptr);
  }
  int code = kExitOk;
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    code = app.exit(e) == 0 ? kExitOk : kExitUsage;
    return cluster->finish(code);
  }
  std::exception_ptr error;
  try {
    if (cluster->distributed()) {
      const auto chosen = app.get_subcommands();
      const std::string name = chosen.empty() ? std::string() : chosen.front()->get_name();
      if (!scale_out.count(name)) {
        throw OptionError("mpirun",
                          name +
                              " runs in one process: start it without an MPI "
                              "launcher (mine, evaluate, compare and calibrate scale out)",
                          std::to_string(cluster->size()) + " ranks");
      }
    }
    code = runner();
  } catch (...) {
    error = std::current_exception();
  }
  // Every rank learns whether any failed; the error of the lowest rank that did is reported.
  try {
    cluster->agree("exit", [&] {
      if (error) std::rethrow_exception(error);
    });
  } catch (...) {
    error = std::current_exception();
  }
  if (error) code = report(error);
  return cluster->finish(code);
}

}  // namespace voxmatch::cli
