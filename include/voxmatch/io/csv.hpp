#pragma once
// Comma-separated tables with a header row, as used by frames.csv and detections.csv.
// Fields may be double-quoted (RFC 4180: "" inside quotes is one quote); no field spans lines.

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace voxmatch::io {

class CsvTable {
 public:
  struct Row {
    std::size_t line = 0;  ///< 1-based line in the file
    std::vector<std::string> fields;
  };

  /// Reads a file. Throws DataError when it is missing, has no header, a header names a
  /// column twice, a row has a different number of fields than the header, or a quote is
  /// left open. Empty lines are skipped.
  [[nodiscard]] static CsvTable read(const std::filesystem::path& file);

  [[nodiscard]] const std::filesystem::path& file() const { return file_; }
  [[nodiscard]] const std::vector<std::string>& header() const { return header_; }
  [[nodiscard]] const std::vector<Row>& rows() const { return rows_; }

  /// Column index of a header name; std::nullopt when absent.
  [[nodiscard]] std::optional<std::size_t> findColumn(std::string_view name) const;
  /// Column index of a required header name; throws DataError(file, 1, "missing column").
  [[nodiscard]] std::size_t column(std::string_view name) const;

 private:
  std::filesystem::path file_;
  std::vector<std::string> header_;
  std::size_t header_line_ = 1;
  std::vector<Row> rows_;
};

/// Splits one CSV line into fields; std::nullopt when a quote is left open.
[[nodiscard]] std::optional<std::vector<std::string>> splitCsvLine(std::string_view line);

/// A field quoted when it holds a comma, a quote or surrounding blanks.
[[nodiscard]] std::string csvField(std::string_view text);

}  // namespace voxmatch::io
