#pragma once
// Writing outputs so that a failed run leaves nothing half-written: files go to a temporary
// name beside the target and are renamed into place; folders are staged the same way.

#include <filesystem>
#include <fstream>
#include <string_view>
#include <vector>

namespace voxmatch::io {

/// Writes `content` to `<file>.tmp-<unique>` in the same folder, flushes, and renames it onto
/// `file` (atomic on POSIX file systems). Throws DataError when the folder does not exist or
/// writing fails; the temporary file is removed on failure.
void writeFileAtomically(const std::filesystem::path& file, std::string_view content);

/// Writes `content` to `file` directly, for the many small files (crops, frames) of a folder
/// that a StagedFolder moves into place whole: a failure fails the stage, so no rename per
/// file is needed. Throws DataError when the file cannot be written; a partly written file is
/// removed.
void writeStagedFile(const std::filesystem::path& file, std::string_view content);

/// A file written piece by piece into a folder that a StagedFolder moves into place whole
/// (streaming outputs). Throws DataError naming the file when it cannot be created or a write
/// fails; a file not closed is removed by the destructor, so that a failure leaves nothing.
class StagedFileStream {
 public:
  explicit StagedFileStream(std::filesystem::path file);
  StagedFileStream(const StagedFileStream&) = delete;
  StagedFileStream& operator=(const StagedFileStream&) = delete;
  ~StagedFileStream();
  void append(std::string_view content);
  /// Flushes and closes; throws when any write has failed.
  void close();

 private:
  std::filesystem::path file_;
  std::ofstream out_;
  bool closed_ = false;
};

/// Whether `a` and `b`, made absolute and resolved (symbolic links, `.` and `..`), are the same
/// path or one lies inside the other. Paths that do not exist are resolved as far as they do.
[[nodiscard]] bool pathsOverlap(const std::filesystem::path& a, const std::filesystem::path& b);

/// An input of a command, for requireOutputApart: what it is ("the dataset") and where.
struct InputPath {
  std::string_view what;
  std::filesystem::path path;
};

/// Throws OptionError(out_option) when `out` is, contains or lies inside one of the inputs that
/// exist: an output never replaces or writes into what a command reads, --force included.
/// Inputs with an empty path are skipped.
void requireOutputApart(std::string_view out_option, const std::filesystem::path& out,
                        const std::vector<InputPath>& inputs);

/// A folder built under a temporary name and moved onto its target by commit(). The
/// destructor removes the temporary folder when commit() was not reached.
class StagedFolder {
 public:
  /// Creates `<target>.tmp-<unique>` next to target. Throws DataError when target exists and
  /// `replace_existing` is false, or when the parent folder cannot be written.
  StagedFolder(std::filesystem::path target, bool replace_existing);
  ~StagedFolder();
  StagedFolder(const StagedFolder&) = delete;
  StagedFolder& operator=(const StagedFolder&) = delete;

  /// Where to write the contents before commit().
  [[nodiscard]] const std::filesystem::path& path() const { return staging_; }

  /// Replaces target (when allowed) with the staged folder.
  void commit();

 private:
  std::filesystem::path target_;
  std::filesystem::path staging_;
  bool replace_existing_;
  bool committed_ = false;
};

}  // namespace voxmatch::io
