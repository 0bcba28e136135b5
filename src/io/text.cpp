#include "voxmatch/io/text.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>
#include <unordered_set>

#include "voxmatch/core/error.hpp"

namespace voxmatch::io {
namespace {

// Spaces, tabs and carriage returns: what trim strips and what separates whitespace tokens.
bool blank(char c) { return c == ' ' || c == '\t' || c == '\r'; }

std::string_view trim(std::string_view text) {
  // A plain scan: find_first_not_of would call memchr on its set for every character.
  std::size_t first = 0;
  std::size_t end = text.size();
  while (first < end && blank(text[first])) ++first;
  while (end > first && blank(text[end - 1])) --end;
  return text.substr(first, end - first);
}

std::ifstream openOrThrow(const std::filesystem::path& file) {
  requireReadableFile(file);
  std::ifstream in(file, std::ios::binary);
  if (!in) throw DataError(file, 0, "cannot open file");
  return in;
}

// YAML spells NaN and infinity .nan and .inf (any case).
bool isYamlNonFinite(std::string_view text) {
  if (text.size() != 4 || text.front() != '.') return false;
  char lower[3];
  for (int i = 0; i < 3; ++i) {
    lower[i] = static_cast<char>(std::tolower(static_cast<unsigned char>(text[i + 1])));
  }
  const std::string_view word(lower, 3);
  return word == "nan" || word == "inf";
}

}  // namespace

std::uintmax_t requireReadableFile(const std::filesystem::path& file, std::uintmax_t max_bytes) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status status = fs::status(file, ec);
  if (status.type() == fs::file_type::not_found) throw DataError(file, 0, "file not found");
  if (ec) throw DataError(file, 0, "cannot read the file", ec.message());
  if (fs::is_directory(status)) throw DataError(file, 0, "is a folder, not a file");
  if (!fs::is_regular_file(status)) {
    throw DataError(file, 0, "not a regular file (a FIFO, device or socket cannot be read)");
  }
  const std::uintmax_t bytes = fs::file_size(file, ec);
  if (ec) throw DataError(file, 0, "cannot read the file", ec.message());
  if (bytes > max_bytes) {
    throw DataError(file, 0,
                    "file too large (at most " + std::to_string(max_bytes) + " bytes are read)",
                    std::to_string(bytes) + " bytes");
  }
  return bytes;
}

std::optional<std::size_t> invalidUtf8(std::string_view text) {
  const auto* bytes = reinterpret_cast<const unsigned char*>(text.data());
  const std::size_t n = text.size();
  std::size_t i = 0;
  while (i < n) {
    // ASCII, the common case, eight bytes at a time.
    if (i + 8 <= n) {
      std::uint64_t word = 0;
      std::memcpy(&word, bytes + i, 8);
      if ((word & 0x8080808080808080ull) == 0) {
        i += 8;
        continue;
      }
    }
    const unsigned char c = bytes[i];
    if (c < 0x80) {
      ++i;
      continue;
    }
    std::size_t length = 0;
    unsigned char low = 0x80, high = 0xBF;  // the allowed range of the second byte
    if (c >= 0xC2 && c <= 0xDF) {
      length = 2;
    } else if (c >= 0xE0 && c <= 0xEF) {
      length = 3;
      if (c == 0xE0) low = 0xA0;   // no overlong forms
      if (c == 0xED) high = 0x9F;  // no surrogates
    } else if (c >= 0xF0 && c <= 0xF4) {
      length = 4;
      if (c == 0xF0) low = 0x90;
      if (c == 0xF4) high = 0x8F;  // at most U+10FFFF
    } else {
      return i;
    }
    if (i + length > n || bytes[i + 1] < low || bytes[i + 1] > high) return i;
    for (std::size_t k = 2; k < length; ++k) {
      if ((bytes[i + k] & 0xC0u) != 0x80u) return i;
    }
    i += length;
  }
  return std::nullopt;
}

void checkLineText(std::string_view text, const std::filesystem::path& file, std::size_t line) {
  if (const auto at = invalidUtf8(text)) {
    throw DataError(file, line,
                    "invalid UTF-8 (byte " + std::to_string(*at + 1) +
                        " of the line); files must be UTF-8 text");
  }
  if (text.find('\r') != std::string_view::npos) {
    throw DataError(file, line,
                    "carriage return inside a line: lines must end in \\n or \\r\\n (a file "
                    "with \\r alone, old Mac style, must be converted)");
  }
}

void forEachLine(const std::filesystem::path& file,
                 const std::function<void(std::size_t number, std::string_view text)>& f) {
  const std::uintmax_t size = requireReadableFile(file);
  std::ifstream in(file, std::ios::binary);
  if (!in) throw DataError(file, 0, "cannot open file");
  // The whole file in one buffer; it may have grown since its size was taken.
  std::string text;
  const std::size_t chunk = std::max<std::size_t>(static_cast<std::size_t>(size) + 1, 1 << 16);
  while (true) {
    const std::size_t before = text.size();
    text.resize(before + chunk);
    in.read(text.data() + before, static_cast<std::streamsize>(chunk));
    const auto got = static_cast<std::size_t>(in.gcount());
    text.resize(before + got);
    if (text.size() > kMaxInputFileBytes) {
      throw DataError(
          file, 0,
          "file too large (at most " + std::to_string(kMaxInputFileBytes) + " bytes are read)");
    }
    if (got < chunk) break;
  }
  if (in.bad()) throw DataError(file, 0, "cannot read file");
  std::size_t number = 0;
  std::size_t begin = 0;
  while (begin < text.size()) {
    const std::size_t newline = text.find('\n', begin);
    const std::size_t end = newline == std::string::npos ? text.size() : newline;
    std::string_view line(text.data() + begin, end - begin);
    begin = end + 1;
    ++number;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    checkLineText(line, file, number);
    f(number, line);
  }
}

void forEachTextLine(const std::filesystem::path& file,
                     const std::function<void(std::size_t number, std::string_view text)>& f) {
  forEachLine(file, [&](std::size_t number, std::string_view line) {
    const std::string_view content = trim(line);
    if (!content.empty() && content.front() != '#') f(number, line);
  });
}

std::vector<TextLine> readTextLines(const std::filesystem::path& file) {
  std::vector<TextLine> lines;
  forEachTextLine(file, [&](std::size_t number, std::string_view text) {
    lines.push_back({number, std::string(text)});
  });
  return lines;
}

FlowNesting flowNesting(std::string_view text, int limit) {
  FlowNesting result;
  int depth = 0;
  std::size_t line = 1;
  char quote = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n') ++line;
    if (quote != 0) {
      if (c == '\\' && quote == '"') {
        if (i + 1 < text.size() && text[i + 1] == '\n') ++line;
        ++i;
      } else if (c == quote) {
        quote = 0;
      }
      continue;
    }
    if (c == '#') {
      while (i + 1 < text.size() && text[i + 1] != '\n') ++i;
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '[' || c == '{') {
      result.deepest = std::max(result.deepest, ++depth);
      if (depth > limit && result.line_past_limit == 0) result.line_past_limit = line;
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
  return result;
}

namespace {

std::optional<DuplicateKey> duplicateKeyIn(const YAML::Node& node, int depth) {
  if (depth > 2 * kMaxYamlNesting) return std::nullopt;  // block nesting: bounded regardless
  if (node.IsMap()) {
    std::unordered_set<std::string> keys;
    for (const auto& item : node) {
      if (item.first.IsScalar() && !keys.insert(item.first.Scalar()).second) {
        return DuplicateKey{item.first.Scalar(),
                            static_cast<std::size_t>(item.first.Mark().line + 1)};
      }
      if (auto inner = duplicateKeyIn(item.second, depth + 1)) return inner;
    }
  } else if (node.IsSequence()) {
    for (const auto& item : node) {
      if (auto inner = duplicateKeyIn(item, depth + 1)) return inner;
    }
  }
  return std::nullopt;
}

}  // namespace

std::optional<DuplicateKey> duplicateYamlKey(const YAML::Node& root) {
  return duplicateKeyIn(root, 0);
}

std::string readFile(const std::filesystem::path& file) {
  std::ifstream in = openOrThrow(file);
  std::ostringstream buffer;
  buffer << in.rdbuf();
  std::string text = buffer.str();
  if (text.size() > kMaxInputFileBytes) {  // grew while being read
    throw DataError(
        file, 0,
        "file too large (at most " + std::to_string(kMaxInputFileBytes) + " bytes are read)");
  }
  if (const auto at = invalidUtf8(text)) {
    const auto line = 1 + static_cast<std::size_t>(std::count(
                              text.begin(), text.begin() + static_cast<std::ptrdiff_t>(*at), '\n'));
    throw DataError(file, line, "invalid UTF-8; files must be UTF-8 text");
  }
  return text;
}

namespace {

// Calls f(token) for each run of characters other than spaces, tabs and carriage returns.
template <typename F>
void forEachWhitespaceToken(std::string_view text, F&& f) {
  std::size_t i = 0;
  while (i < text.size()) {
    while (i < text.size() && blank(text[i])) ++i;
    const std::size_t start = i;
    while (i < text.size() && !blank(text[i])) ++i;
    if (i > start) f(text.substr(start, i - start));
  }
}

}  // namespace

std::vector<std::string_view> splitWhitespace(std::string_view text) {
  std::vector<std::string_view> tokens;
  forEachWhitespaceToken(text, [&](std::string_view token) { tokens.push_back(token); });
  return tokens;
}

std::size_t splitWhitespace(std::string_view text, std::span<std::string_view> tokens) {
  std::size_t count = 0;
  forEachWhitespaceToken(text, [&](std::string_view token) {
    if (count < tokens.size()) tokens[count] = token;
    ++count;
  });
  return count;
}

std::vector<std::string_view> splitCommas(std::string_view text) {
  std::vector<std::string_view> items;
  std::size_t begin = 0;
  while (true) {
    const std::size_t end = std::min(text.find(',', begin), text.size());
    items.push_back(text.substr(begin, end - begin));
    if (end == text.size()) return items;
    begin = end + 1;
  }
}

double parseDouble(std::string_view text, const std::filesystem::path& file, std::size_t line,
                   std::string_view what) {
  const std::string_view t = trim(text);
  std::string_view digits = t;
  if (!digits.empty() && digits.front() == '+') digits.remove_prefix(1);
  if (digits.size() != t.size() && !digits.empty() && digits.front() == '-') digits = t;  // "+-3"
  std::string_view unsigned_digits = digits;
  if (!unsigned_digits.empty() && unsigned_digits.front() == '-') unsigned_digits.remove_prefix(1);
  if (isYamlNonFinite(unsigned_digits)) {
    throw DataError(file, line, std::string(what) + ": not finite", std::string(t));
  }
  double value = 0.0;
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
  if (digits.empty() || ec != std::errc() || end != digits.data() + digits.size()) {
    throw DataError(file, line, std::string(what) + ": malformed number", std::string(t));
  }
  if (!std::isfinite(value)) {
    throw DataError(file, line, std::string(what) + ": not finite", std::string(t));
  }
  return value;
}

std::int64_t parseInt(std::string_view text, const std::filesystem::path& file, std::size_t line,
                      std::string_view what) {
  const std::string_view t = trim(text);
  std::string_view digits = t;
  if (!digits.empty() && digits.front() == '+') digits.remove_prefix(1);
  if (digits.size() != t.size() && !digits.empty() && digits.front() == '-') digits = t;  // "+-3"
  std::int64_t value = 0;
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
  if (digits.empty() || ec != std::errc() || end != digits.data() + digits.size()) {
    throw DataError(file, line, std::string(what) + ": malformed integer", std::string(t));
  }
  return value;
}

std::string formatDouble(double value) {
  char buffer[64];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, end);
}

}  // namespace voxmatch::io
