#include "voxmatch/io/option_schema.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstdint>
#include <sstream>

#include "voxmatch/core/error.hpp"
#include "voxmatch/io/text.hpp"

namespace voxmatch::io {
namespace {

constexpr std::uintmax_t kMaxFileBytes = 1 << 20;
// The entry of `key` in a table's entries (const or not), or null.
template <typename Entries>
auto lookup(Entries& entries, const std::string& key) -> decltype(&entries.front()) {
  for (auto& e : entries) {
    if (e.key == key) return &e;
  }
  return nullptr;
}

}  // namespace

bool OptionRange::contains(double value) const {
  if (!std::isfinite(value)) return false;
  if (lo_open ? !(value > lo) : !(value >= lo)) return false;
  if (hi_open ? !(value < hi) : !(value <= hi)) return false;
  return true;
}

std::string OptionRange::requirement() const {
  const bool has_lo = std::isfinite(lo);
  const bool has_hi = std::isfinite(hi);
  if (has_lo && has_hi) {
    return std::string("must be in ") + (lo_open ? "(" : "[") + formatDouble(lo) + ", " +
           formatDouble(hi) + (hi_open ? ")" : "]");
  }
  if (has_lo) {
    if (lo == 0.0 && lo_open) return "must be positive";
    return std::string("must be ") + (lo_open ? "> " : ">= ") + formatDouble(lo);
  }
  if (has_hi) return std::string("must be ") + (hi_open ? "< " : "<= ") + formatDouble(hi);
  return "must be finite";
}

std::string formatOptionValue(OptionType type, const std::vector<std::string>& choices,
                              double value) {
  switch (type) {
    case OptionType::kBoolean:
      return value != 0.0 ? "true" : "false";
    case OptionType::kInteger:
      return std::isfinite(value) ? std::to_string(static_cast<std::int64_t>(value))
                                  : formatDouble(value);
    case OptionType::kChoice: {
      const auto i = static_cast<std::size_t>(value);
      return value >= 0.0 && i < choices.size() ? choices[i] : formatDouble(value);
    }
    case OptionType::kNumber:
      break;
  }
  return formatDouble(value);
}

void throwOutOfRange(const std::string& key, const OptionRange& range, OptionType type,
                     double value) {
  throw OptionError(key, range.requirement(), formatOptionValue(type, {}, value));
}

const OptionTable::Entry* OptionTable::find(const std::string& key) const {
  return lookup(entries_, key);
}

void OptionTable::set(const std::string& key, const std::string& text, const ErrorFn& error,
                      const std::string& section) {
  const auto fail = [&](const std::string& message) {
    error(message, text);
    throw std::logic_error("OptionTable::set: the error function must throw");
  };
  Entry* entry = lookup(entries_, key);
  if (entry == nullptr) fail("unknown option");
  origins_.erase(key);
  const std::vector<std::string>& sections = entry->sections;
  const std::size_t only =
      section.empty()
          ? sections.size()
          : static_cast<std::size_t>(std::find(sections.begin(), sections.end(), section) -
                                     sections.begin());
  if (!section.empty() && only == sections.size()) fail("not an option of " + section);
  double value = 0.0;
  switch (entry->type) {
    case OptionType::kBoolean:
      if (text == "true") {
        value = 1.0;
      } else if (text == "false") {
        value = 0.0;
      } else {
        fail("expected true or false");
      }
      break;
    case OptionType::kChoice: {
      const auto& choices = entry->choices;
      const auto it = std::find(choices.begin(), choices.end(), text);
      if (it == choices.end()) {
        std::string names;
        for (std::size_t i = 0; i < choices.size(); ++i) {
          names += (i == 0 ? "" : i + 1 == choices.size() ? " or " : ", ") + choices[i];
        }
        fail("must be " + names);
      }
      value = static_cast<double>(it - choices.begin());
      break;
    }
    case OptionType::kInteger: {
      std::int64_t n = 0;
      try {
        n = parseInt(text, {}, 0, "");
      } catch (const DataError& e) {
        fail(e.message().substr(2));  // parseInt's message reads ": malformed number"
      }
      if (n < std::numeric_limits<int>::min() || n > std::numeric_limits<int>::max()) {
        fail(entry->range.requirement() + ", and an integer option holds at most ±2147483647");
      }
      value = static_cast<double>(n);
      break;
    }
    case OptionType::kNumber:
      try {
        value = parseDouble(text, {}, 0, "");
      } catch (const DataError& e) {
        fail(e.message().substr(2));  // parseDouble's message reads ": malformed number"
      }
      break;
  }
  if (!entry->range.contains(value)) fail(entry->range.requirement());
  for (std::size_t i = 0; i < entry->setters.size(); ++i) {
    if (only == entry->sections.size() || i == only) entry->setters[i](value);
  }
}

void OptionTable::readYaml(const std::filesystem::path& file) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) {
    throw DataError(file, 0, "not a regular file");
  }
  const std::uintmax_t bytes = std::filesystem::file_size(file, ec);
  if (ec || bytes > kMaxFileBytes) {
    throw DataError(file, 0, "an options file must be at most 1 MiB", std::to_string(bytes));
  }
  const std::string text = readFile(file);
  if (const FlowNesting nesting = flowNesting(text, kMaxYamlNesting); nesting.line_past_limit) {
    throw DataError(file, nesting.line_past_limit,
                    "nested more than " + std::to_string(kMaxYamlNesting) + " levels deep");
  }
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw DataError(file, static_cast<std::size_t>(e.mark.line + 1), "malformed YAML", e.msg);
  }
  if (const auto duplicate = duplicateYamlKey(root)) {
    throw DataError(file, duplicate->line, "option given twice", duplicate->key);
  }
  if (root.IsNull()) return;
  if (!root.IsMap()) throw DataError(file, 1, "expected a YAML map of options");
  std::vector<std::string> sections;
  for (const Entry& e : entries_) {
    for (const std::string& s : e.sections) {
      if (!s.empty() && std::find(sections.begin(), sections.end(), s) == sections.end()) {
        sections.push_back(s);
      }
    }
  }
  const auto apply = [&](const YAML::Node& map, const std::string& section) {
    for (const auto& item : map) {
      const auto line = static_cast<std::size_t>(item.first.Mark().line + 1);
      if (!item.first.IsScalar()) throw DataError(file, line, "expected an option name");
      const std::string key = item.first.Scalar();
      const YAML::Node& value = item.second;
      if (section.empty() && std::find(sections.begin(), sections.end(), key) != sections.end()) {
        if (!value.IsMap()) throw DataError(file, line, key + ": expected a map");
        continue;  // applied after the top level
      }
      if (find(key) == nullptr) {
        std::string known;
        for (const Entry& e : entries_) known += (known.empty() ? "" : ", ") + e.key;
        throw DataError(file, line, "unknown option (" + known + ")", key);
      }
      if (!value.IsScalar()) throw DataError(file, line, key + ": expected a value");
      set(
          key, value.Scalar(),
          [&](const std::string& message, const std::string& text) {
            throw DataError(file, line, key + ": " + message, text);
          },
          section);
      origins_[key] = {file, line};
    }
  };
  apply(root, {});
  for (const std::string& section : sections) {
    if (root[section]) apply(root[section], section);
  }
}

void OptionTable::validateNamingTheFile(const std::function<void()>& validate) const {
  try {
    validate();
  } catch (const OptionError& e) {
    const auto it = origins_.find(e.option());
    if (it == origins_.end()) throw;
    throw DataError(it->second.first, it->second.second, e.what());
  }
}

std::string OptionTable::manifest(const std::string& section) const {
  std::ostringstream out;
  for (const Entry& e : entries_) {
    const auto it = std::find(e.sections.begin(), e.sections.end(), section);
    if (it == e.sections.end()) continue;
    const double value = e.getters[static_cast<std::size_t>(it - e.sections.begin())]();
    out << e.key << ": " << formatOptionValue(e.type, e.choices, value) << "\n";
  }
  return out.str();
}

}  // namespace voxmatch::io
