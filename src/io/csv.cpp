#include "voxmatch/io/csv.hpp"

#include <fstream>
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
    const std::size_t stop = quoted ? line.find('"', i) : line.find_first_of(",\"", i);
    const std::size_t end = stop == std::string_view::npos ? line.size() : stop;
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
  requireReadableFile(file);
  std::ifstream in(file, std::ios::binary);
  if (!in) throw DataError(file, 0, "cannot open file");
  CsvTable table;
  table.file_ = file;
  std::string text;
  std::size_t number = 0;
  bool have_header = false;
  while (std::getline(in, text)) {
    ++number;
    if (!text.empty() && text.back() == '\r') text.pop_back();
    if (number == 1 && text.rfind("\xEF\xBB\xBF", 0) == 0) text.erase(0, 3);  // UTF-8 BOM
    checkLineText(text, file, number);
    if (text.find_first_not_of(" \t") == std::string::npos) continue;
    auto fields = splitCsvLine(text);
    if (!fields) throw DataError(file, number, "unterminated quote", text);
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
      continue;
    }
    if (fields->size() != table.header_.size()) {
      throw DataError(file, number,
                      "expected " + std::to_string(table.header_.size()) + " fields, found " +
                          std::to_string(fields->size()),
                      text);
    }
    table.rows_.push_back({number, std::move(*fields)});
  }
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
