#include "voxmatch/io/csv.hpp"

#include <algorithm>
#include <unordered_set>

#include "voxmatch/core/error.hpp"
#include "voxmatch/io/text.hpp"

namespace voxmatch::io {

std::optional<std::vector<std::string>> splitCsvLine(std::string_view line) {
  std::vector<std::string> fields;
  fields.reserve(8);
  std::string field;
  bool quoted = false;
  std::size_t i = 0;
  while (i < line.size()) {
    // Up to the next character that means something here, copied at once.
    // (A plain scan: find_first_of would call memchr on its set for every character.)
    std::size_t end = i;
    if (quoted) {
      end = std::min(line.find('"', i), line.size());
    } else {
      while (end < line.size() && line[end] != ',' && line[end] != '"') ++end;
    }
    field.append(line.substr(i, end - i));
    i = end;
    if (i == line.size()) break;
    if (quoted) {
      if (i + 1 < line.size() && line[i + 1] == '"') {  // "" inside quotes: one quote
        field += '"';
        ++i;
      } else {
        quoted = false;
      }
    } else if (line[i] == '"') {
      quoted = true;
    } else {  // ','
      fields.push_back(std::move(field));
      field.clear();
    }
    ++i;
  }
  if (quoted) return std::nullopt;
  fields.push_back(std::move(field));
  return fields;
}

std::string csvField(std::string_view text) {
  const bool needs_quotes = text.find_first_of(",\"\n") != std::string_view::npos ||
                            (!text.empty() && (text.front() == ' ' || text.back() == ' '));
  if (!needs_quotes) return std::string(text);
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
  return out;
}

CsvTable CsvTable::read(const std::filesystem::path& file) {
  CsvTable table;
  table.file_ = file;
  bool have_header = false;
  forEachLine(file, [&](std::size_t number, std::string_view text) {
    if (number == 1 && text.starts_with("\xEF\xBB\xBF")) text.remove_prefix(3);  // UTF-8 BOM
    if (text.find_first_not_of(" \t") == std::string_view::npos) return;
    auto fields = splitCsvLine(text);
    if (!fields) throw DataError(file, number, "unterminated quote", std::string(text));
    if (!have_header) {
      std::unordered_set<std::string> names;
      for (auto& name : *fields) {
        const auto first = name.find_first_not_of(" \t");
        const auto last = name.find_last_not_of(" \t");
        name = first == std::string::npos ? std::string() : name.substr(first, last - first + 1);
        if (!names.insert(name).second) throw DataError(file, number, "duplicate column", name);
      }
      table.header_ = std::move(*fields);
      table.header_line_ = number;
      have_header = true;
      return;
    }
    if (fields->size() != table.header_.size()) {
      throw DataError(file, number,
                      "expected " + std::to_string(table.header_.size()) + " fields, found " +
                          std::to_string(fields->size()),
                      std::string(text));
    }
    table.rows_.push_back({number, std::move(*fields)});
  });
  if (!have_header) throw DataError(file, 0, "empty file: no header row");
  return table;
}

std::optional<std::size_t> CsvTable::findColumn(std::string_view name) const {
  for (std::size_t i = 0; i < header_.size(); ++i) {
    if (header_[i] == name) return i;
  }
  return std::nullopt;
}

std::size_t CsvTable::column(std::string_view name) const {
  const auto index = findColumn(name);
  if (!index) throw DataError(file_, header_line_, "missing column", std::string(name));
  return *index;
}

}  // namespace voxmatch::io
