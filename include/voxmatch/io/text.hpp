#pragma once
// Strict parsing of numbers and whitespace-separated text files, with errors that name the
// file, the 1-based line and the offending text (voxmatch::DataError).

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace YAML {
class Node;  // yaml-cpp's, for the readers that parse YAML (duplicateYamlKey)
}

namespace voxmatch::io {

/// One non-empty, non-comment line of a text file with its 1-based line number.
struct TextLine {
  std::size_t number = 0;
  std::string text;
};

/// The largest input file any reader opens (1 GiB): a bound on the memory one file can take.
inline constexpr std::uintmax_t kMaxInputFileBytes = std::uintmax_t{1} << 30;

/// Checks that `file` (symbolic links followed) is a regular file of at most `max_bytes` and
/// returns its size. Throws DataError naming the file when it is missing, a folder, a FIFO,
/// device or socket (reading those could block or never end), too large, or unreachable (a
/// symbolic link loop, no permission).
std::uintmax_t requireReadableFile(const std::filesystem::path& file,
                                   std::uintmax_t max_bytes = kMaxInputFileBytes);

/// The 0-based offset of the first byte of `text` that is not well-formed UTF-8 (overlong
/// forms, surrogates and code points past U+10FFFF included), or nullopt when it all is.
[[nodiscard]] std::optional<std::size_t> invalidUtf8(std::string_view text);

/// Throws DataError(file, line) when a line (its '\n' and trailing '\r' removed) is not
/// UTF-8 or still holds a carriage return (a file whose lines end in '\r' alone).
void checkLineText(std::string_view text, const std::filesystem::path& file, std::size_t line);

/// Reads a text file (requireReadableFile's checks first). Lines that are empty or contain
/// only whitespace, and lines whose first non-blank character is '#', are skipped; a trailing
/// '\r' is removed. Every line is checked by checkLineText. Throws DataError when the file
/// cannot be read.
[[nodiscard]] std::vector<TextLine> readTextLines(const std::filesystem::path& file);

/// Calls f(number, text) for every line of a text file, in order — blank and '#' lines
/// included, a trailing '\r' removed, each checked by checkLineText — from one read of the
/// whole file (requireReadableFile's checks first) and without a string per line (`text`
/// lives for the call only). A final line without '\n' is a line; nothing after a final '\n'
/// is. Throws DataError when the file cannot be read; an exception from f stops the reading
/// and propagates.
void forEachLine(const std::filesystem::path& file,
                 const std::function<void(std::size_t number, std::string_view text)>& f);

/// Calls f(number, text) for each line readTextLines returns, in order, after the same checks,
/// from one read of the whole file and without a string per line (`text` lives for the call
/// only). An exception from f stops the reading and propagates.
void forEachTextLine(const std::filesystem::path& file,
                     const std::function<void(std::size_t number, std::string_view text)>& f);

/// Whole file as a string, after requireReadableFile's checks; throws DataError when it
/// cannot be read or is not UTF-8 (naming the line of the first bad byte).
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

/// A key given twice in one YAML mapping: its text and the 1-based line of the second one.
struct DuplicateKey {
  std::string key;
  std::size_t line = 0;
};

/// The first key that appears twice in one mapping of the parsed YAML document `root` (nested
/// mappings and sequences included), or nullopt. YAML forbids duplicates, yet yaml-cpp keeps
/// them all (lookups find the first, iteration applies each), so readers reject them.
[[nodiscard]] std::optional<DuplicateKey> duplicateYamlKey(const YAML::Node& root);

/// Splits on runs of spaces and tabs.
[[nodiscard]] std::vector<std::string_view> splitWhitespace(std::string_view text);

/// The same split without allocating: stores the first tokens.size() tokens in `tokens` and
/// returns how many tokens `text` has (more than tokens.size() when they do not all fit).
[[nodiscard]] std::size_t splitWhitespace(std::string_view text,
                                          std::span<std::string_view> tokens);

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
