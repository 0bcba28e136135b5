#pragma once
// Strict parsing of numbers and whitespace-separated text files, with errors that name the
// file, the 1-based line and the offending text (voxmatch::DataError).

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace voxmatch::io {

/// One non-empty, non-comment line of a text file with its 1-based line number.
struct TextLine {
  std::size_t number = 0;
  std::string text;
};

/// Reads a text file. Lines that are empty or contain only whitespace, and lines whose first
/// non-blank character is '#', are skipped; a trailing '\r' is removed. Throws DataError
/// when the file cannot be opened.
[[nodiscard]] std::vector<TextLine> readTextLines(const std::filesystem::path& file);

/// Whole file as a string; throws DataError when it cannot be opened.
[[nodiscard]] std::string readFile(const std::filesystem::path& file);

/// The deepest nesting of YAML flow collections ([ and {) in `text`, outside quoted scalars
/// and comments, and the 1-based line where it first exceeds `limit` (0 when it never does).
struct FlowNesting {
  int deepest = 0;
  std::size_t line_past_limit = 0;
};
[[nodiscard]] FlowNesting flowNesting(std::string_view text, int limit);

/// The nesting every YAML reader allows before parsing: yaml-cpp and OpenCV's FileStorage
/// recurse once per level (FileStorage overflows the stack at a few tens of thousands).
inline constexpr int kMaxYamlNesting = 64;

/// Splits on runs of spaces and tabs.
[[nodiscard]] std::vector<std::string_view> splitWhitespace(std::string_view text);

/// Splits a comma-separated list, keeping empty items ("" is one empty item, "a," two items)
/// so that callers can reject them.
[[nodiscard]] std::vector<std::string_view> splitCommas(std::string_view text);

/// Parses the whole of `text` as a finite double (surrounding blanks allowed). Throws
/// DataError(file, line, "<what>: malformed number" | "<what>: not finite", text).
[[nodiscard]] double parseDouble(std::string_view text, const std::filesystem::path& file,
                                 std::size_t line, std::string_view what);

/// Parses the whole of `text` as a base-10 signed 64-bit integer; same errors as parseDouble.
[[nodiscard]] std::int64_t parseInt(std::string_view text, const std::filesystem::path& file,
                                    std::size_t line, std::string_view what);

/// Shortest decimal text that reads back as the same double (std::to_chars).
[[nodiscard]] std::string formatDouble(double value);

}  // namespace voxmatch::io
