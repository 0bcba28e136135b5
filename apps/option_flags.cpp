#include "option_flags.hpp"

#include "voxmatch/core/error.hpp"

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

}  // namespace voxmatch::cli
