#pragma once
// Command-line flags generated from an option table (voxmatch/io/option_schema.hpp): the
// flags, their --help text and their parsing all come from the options' schemas.

#include <CLI/CLI.hpp>
#include <map>
#include <optional>
#include <set>
#include <string>

#include "voxmatch/io/option_schema.hpp"

namespace voxmatch::cli {

/// What the flags of one subcommand were given, by option key, until applied.
struct OptionFlags {
  std::map<std::string, std::optional<std::string>> values;  ///< --FLAG VALUE
  std::map<std::string, std::pair<bool, bool>> switches;     ///< --FLAG, --no-FLAG
  std::map<std::string, std::string> flag_of;                ///< key → flag, without "--"
  std::map<std::string, std::string> off_flag_of;            ///< key → a boolean's flag for false
};

/// Registers on `sub` one flag per option of `table` (only those keyed in `only`, when not
/// empty): --FLAG VALUE
/// (numbers, integers, choices), or --FLAG and --no-FLAG (booleans; OptionInfo::off_flag
/// names the second when it is not no-FLAG); the help shows the
/// option's doc, unit and default. `table` describes the options (its bindings are not used);
/// `flags` must outlive `sub`.
void addOptionFlags(CLI::App& sub, const io::OptionTable& table, OptionFlags& flags,
                    const std::set<std::string>& only = {});

/// Sets every option given on the command line in `table`. Throws OptionError naming the flag
/// for a value that is malformed or out of range, or a boolean given both ways.
void applyOptionFlags(const OptionFlags& flags, io::OptionTable& table);

/// The default memory budget of mining: half the machine's physical memory (bytes).
[[nodiscard]] double defaultMemoryBudget();

/// --max-memory's value: a positive number of bytes with an optional binary unit (K, M, G, T,
/// optionally followed by "iB" or "B": "512M", "8GiB", "1.5G"). Throws OptionError(flag) for
/// anything else, or below 1 MiB.
[[nodiscard]] double parseMemorySize(const std::string& text, const std::string& flag);

/// Registers --max-memory on `sub`, its default (defaultMemoryBudget) in the help.
void addMaxMemoryFlag(CLI::App& sub, std::string& value);

/// The budget --max-memory gives: `value` parsed (parseMemorySize), or defaultMemoryBudget()
/// when the flag was not given (empty).
[[nodiscard]] double memoryBudget(const std::string& value);

}  // namespace voxmatch::cli
