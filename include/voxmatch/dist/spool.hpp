#pragma once
// Records kept on local disk until they are sent on: what a rank produces while it works and
// hands to rank 0 afterwards, so that its memory does not grow with its share of the dataset.

#include <cstdio>
#include <filesystem>
#include <string>

namespace voxmatch::dist {

/// An anonymous file in the temporary folder (TMPDIR, else /tmp), removed when created, so
/// that nothing is left behind however the process ends. Records are appended, then read back
/// once, in order.
class Spool {
 public:
  /// Throws std::filesystem::filesystem_error when the file cannot be created.
  Spool();
  ~Spool();
  Spool(const Spool&) = delete;
  Spool& operator=(const Spool&) = delete;

  /// Appends one record. Throws std::filesystem::filesystem_error (naming the temporary folder)
  /// when it cannot be written (a full disk).
  void append(const std::string& record);
  /// The next record, in the order they were appended (the first call ends appending). Throws
  /// std::filesystem::filesystem_error when it cannot be read back, std::out_of_range when
  /// every record has been read.
  [[nodiscard]] std::string next();
  [[nodiscard]] std::size_t records() const { return records_; }

 private:
  std::FILE* file_ = nullptr;
  std::filesystem::path folder_;
  std::size_t records_ = 0;
  std::size_t read_ = 0;
  bool reading_ = false;
};

}  // namespace voxmatch::dist
