#include "voxmatch/io/text.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include "voxmatch/core/error.hpp"

namespace voxmatch::io {
namespace {

std::string_view trim(std::string_view text) {
  const auto first = text.find_first_not_of(" \t\r");
  if (first == std::string_view::npos) return {};
  const auto last = text.find_last_not_of(" \t\r");
  return text.substr(first, last - first + 1);
}

std::ifstream openOrThrow(const std::filesystem::path& file) {
  if (!std::filesystem::exists(file)) throw DataError(file, 0, "file not found");
  if (std::filesystem::is_directory(file)) throw DataError(file, 0, "is a folder, not a file");
  std::ifstream in(file, std::ios::binary);
  if (!in) throw DataError(file, 0, "cannot open file");
  return in;
}

// YAML spells NaN and infinity .nan and .inf (any case).
bool isYamlNonFinite(std::string_view text) {
  std::string lower(text);
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return lower == ".nan" || lower == ".inf";
}

}  // namespace

std::vector<TextLine> readTextLines(const std::filesystem::path& file) {
  std::ifstream in = openOrThrow(file);
  std::vector<TextLine> lines;
  std::string text;
  std::size_t number = 0;
  while (std::getline(in, text)) {
    ++number;
    if (!text.empty() && text.back() == '\r') text.pop_back();
    const std::string_view content = trim(text);
    if (content.empty() || content.front() == '#') continue;
    lines.push_back({number, std::move(text)});
  }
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

std::string readFile(const std::filesystem::path& file) {
  std::ifstream in = openOrThrow(file);
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

std::vector<std::string_view> splitWhitespace(std::string_view text) {
  std::vector<std::string_view> tokens;
  std::size_t i = 0;
  while (i < text.size()) {
    while (i < text.size() && (text[i] == ' ' || text[i] == '\t' || text[i] == '\r')) ++i;
    const std::size_t start = i;
    while (i < text.size() && text[i] != ' ' && text[i] != '\t' && text[i] != '\r') ++i;
    if (i > start) tokens.push_back(text.substr(start, i - start));
  }
  return tokens;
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
