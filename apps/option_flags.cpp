#include "option_flags.hpp"

#include <unistd.h>

#include <cctype>
#include <cmath>
#include <cstdio>

#include "voxmatch/core/error.hpp"
#include "voxmatch/io/text.hpp"

namespace voxmatch::cli {

void addOptionFlags(CLI::App& sub, const io::OptionTable& table, OptionFlags& flags,
                    const std::set<std::string>& only) {
  for (const io::OptionTable::Entry& e : table.entries()) {
    if (!only.empty() && only.count(e.key) == 0) continue;
    flags.flag_of[e.key] = e.flag;
    const std::string unit = e.unit.empty() ? "" : ", " + e.unit;
    if (e.type == io::OptionType::kBoolean) {
      auto& [on, off] = flags.switches[e.key];
      const std::string off_flag = e.off_flag.empty() ? "no-" + e.flag : e.off_flag;
      flags.off_flag_of[e.key] = off_flag;
      sub.add_flag("--" + e.flag, on, e.doc + " (default " + e.default_text + ")");
      sub.add_flag("--" + off_flag, off, "the opposite of --" + e.flag);
      continue;
    }
    const char* type = e.type == io::OptionType::kNumber    ? "FLOAT"
                       : e.type == io::OptionType::kInteger ? "INT"
                                                            : "TEXT";
    sub.add_option("--" + e.flag, flags.values[e.key],
                   e.doc + unit + " (default " + e.default_text + ")")
        ->type_name(type);
  }
}

void applyOptionFlags(const OptionFlags& flags, io::OptionTable& table) {
  for (const auto& [key, value] : flags.values) {
    if (!value) continue;
    const std::string flag = "--" + flags.flag_of.at(key);
    table.set(key, *value, [&](const std::string& message, const std::string& text) {
      throw OptionError(flag, message, text);
    });
  }
  for (const auto& [key, given] : flags.switches) {
    const auto [on, off] = given;
    if (!on && !off) continue;
    const std::string& flag = flags.flag_of.at(key);
    const std::string& off_flag = flags.off_flag_of.at(key);
    if (on && off) throw OptionError("--" + flag + "/--" + off_flag, "choose one");
    table.set(key, on ? "true" : "false", [&](const std::string& message, const std::string& text) {
      throw OptionError("--" + (on ? flag : off_flag), message, text);
    });
  }
}

double defaultMemoryBudget() {
  const long pages = ::sysconf(_SC_PHYS_PAGES);
  const long page_bytes = ::sysconf(_SC_PAGE_SIZE);
  if (pages <= 0 || page_bytes <= 0) return 4.0 * (1u << 30);  // unknown: 4 GiB
  return 0.5 * static_cast<double>(pages) * static_cast<double>(page_bytes);
}

double parseMemorySize(const std::string& text, const std::string& flag) {
  const auto fail = [&] {
    throw OptionError(flag, "expected a size such as 512M, 8G or 1.5GiB (at least 1M)", text);
  };
  std::size_t end = 0;
  while (end < text.size() &&
         (std::isdigit(static_cast<unsigned char>(text[end])) != 0 || text[end] == '.')) {
    ++end;
  }
  if (end == 0) fail();
  double value = 0.0;
  try {
    value = io::parseDouble(text.substr(0, end), {}, 0, "");
  } catch (const DataError&) {
    fail();
  }
  std::string unit = text.substr(end);
  if (unit.size() >= 2 && unit.substr(unit.size() - 2) == "iB")
    unit.resize(unit.size() - 2);
  else if (unit.size() >= 2 && unit.back() == 'B')
    unit.pop_back();
  static const std::string kUnits = "KMGT";
  double scale = 1.0;
  if (unit.size() == 1 && kUnits.find(unit[0]) != std::string::npos) {
    scale = std::pow(1024.0, static_cast<double>(kUnits.find(unit[0]) + 1));
  } else if (!unit.empty() && unit != "B") {
    fail();
  }
  const double bytes = value * scale;
  if (!std::isfinite(bytes) || bytes < 1024.0 * 1024.0) fail();
  return bytes;
}

double memoryBudget(const std::string& value) {
  return value.empty() ? defaultMemoryBudget() : parseMemorySize(value, "--max-memory");
}

void addMaxMemoryFlag(CLI::App& sub, std::string& value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.1fG", defaultMemoryBudget() / (1u << 30));
  sub.add_option("--max-memory", value,
                 "memory mining may take (e.g. 8G); a run estimated to need more is refused "
                 "before it starts (default half the physical memory, here " +
                     std::string(text) + ")");
}

}  // namespace voxmatch::cli
