#pragma once
// Option schemas: one description per option of an algorithm — its key, command-line flag,
// type, unit, admissible range and one-line doc — from which the option struct's range
// checks, the YAML configuration reader, the command-line flags with their --help, and the
// run manifest (run.yaml) written beside every output are all derived. Adding an option to
// an algorithm is one entry in its schema.
//
// Values cross the schema as doubles: integers are whole doubles, booleans 0 or 1, and a
// choice the index of its name in `choices`.
//
// Text syntax, the same in configuration files and on the command line: numbers as
// io::parseDouble reads them (integers without a fraction), booleans `true` or `false`, a
// choice by its name.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace voxmatch::io {

enum class OptionType { kNumber, kInteger, kBoolean, kChoice };

/// An admissible interval of values; an end at ±infinity is absent. Every admissible value is
/// finite.
struct OptionRange {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;
  bool hi_open = false;

  [[nodiscard]] bool contains(double value) const;
  /// What an OptionError says of a value outside: "must be in (0, 1]", "must be >= 0",
  /// "must be positive", "must be finite".
  [[nodiscard]] std::string requirement() const;
};

/// What an option is, apart from the struct it lives in.
struct OptionInfo {
  std::string key;   ///< configuration and manifest key, snake_case with its unit: max_depth_m
  std::string flag;  ///< command-line flag without "--"; a boolean also gets --no-<flag>
  OptionType type = OptionType::kNumber;
  std::string unit;  ///< "m", "px", or empty
  std::string doc;   ///< one line, for --help and docs
  OptionRange range;
  std::vector<std::string> choices;  ///< names of a kChoice option
  std::string off_flag;  ///< a boolean's flag for false, without "--" (empty: no-<flag>)
};

/// One option of the struct `Options`.
template <typename Options>
struct OptionSpec : OptionInfo {
  std::function<double(const Options&)> get;
  std::function<void(Options&, double)> set;
};

template <typename Options>
using OptionSchema = std::vector<OptionSpec<Options>>;

/// The spec of `member`, a double, int or bool field of Options (the type follows the field).
template <typename Options, typename T>
OptionSpec<Options> fieldSpec(std::string key, std::string flag, std::string unit, std::string doc,
                              OptionRange range, T Options::*member);

/// The spec of an enum field whose values 0, 1, … are named `choices` (in that order).
template <typename Options, typename Enum>
OptionSpec<Options> choiceSpec(std::string key, std::string flag, std::string doc,
                               std::vector<std::string> choices, Enum Options::*member) {
  static_assert(std::is_enum_v<Enum>, "choiceSpec: an enum field");
  OptionSpec<Options> spec;
  spec.key = std::move(key);
  spec.flag = std::move(flag);
  spec.type = OptionType::kChoice;
  spec.doc = std::move(doc);
  spec.range = {0.0, static_cast<double>(choices.size() - 1)};
  spec.choices = std::move(choices);
  spec.get = [member](const Options& o) { return static_cast<double>(o.*member); };
  spec.set = [member](Options& o, double v) { o.*member = static_cast<Enum>(static_cast<int>(v)); };
  return spec;
}

/// The specs of an inner struct's schema, re-targeted at `Outer` through `inner`.
template <typename Outer, typename Inner>
OptionSchema<Outer> nestedSchema(const OptionSchema<Inner>& schema, Inner Outer::*inner);

/// Text of a value as the readers accept it back (shortest round-trip decimal for numbers).
[[nodiscard]] std::string formatOptionValue(OptionType type,
                                            const std::vector<std::string>& choices, double value);

/// Throws OptionError(key, range.requirement(), value) for the first field of `options`
/// outside its range, in schema order.
template <typename Options>
void checkRanges(const OptionSchema<Options>& schema, const Options& options);

/// Options of one or more schemas bound to the objects they set, grouped in named sections
/// (for example "polygon" and "voxel"): what configuration files, flags and manifests use.
/// A key present in several sections is one option that sets every one of them.
class OptionTable {
 public:
  struct Entry : OptionInfo {
    std::vector<std::string> sections;  ///< where the key is bound, in the order added
    std::vector<std::function<void(double)>> setters;  ///< one per section
    std::vector<std::function<double()>> getters;      ///< one per section
    std::string default_text;  ///< the value of the first binding when bound
  };

  /// Binds every option of `schema` to `target`, which must outlive the table. The empty
  /// section name binds options that are not grouped (they are set from the top level only).
  template <typename Options>
  void add(const std::string& section, const OptionSchema<Options>& schema, Options& target);

  [[nodiscard]] const std::vector<Entry>& entries() const { return entries_; }
  [[nodiscard]] const Entry* find(const std::string& key) const;

  /// Parses `text` for option `key` and sets it in every section (or only in `section` when
  /// not empty). A value of the wrong syntax, outside the option's range or, for an integer,
  /// beyond ±2³¹ calls `error(message, text)`, which must throw, with a message that does not
  /// name the option ("must be in (0, 1]", "malformed number", "expected true or false"); so
  /// does an unknown key ("unknown option") or a section that does not bind it.
  using ErrorFn = std::function<void(const std::string& message, const std::string& value)>;
  void set(const std::string& key, const std::string& text, const ErrorFn& error,
           const std::string& section = {});

  /// Applies a YAML file of options: keys at the top level set every section that binds them;
  /// a top-level key naming a section holds a map of that section's keys. Throws DataError
  /// naming the file and line of malformed YAML, an unknown key (listing the known ones), a
  /// value that is not a scalar or not valid. The file must be a regular file of at most
  /// 1 MiB, nested at most 64 levels deep.
  void readYaml(const std::filesystem::path& file);

  /// Runs `validate` (the options' cross-field checks); when it throws OptionError for an
  /// option whose value came from a file read by readYaml (and was not set again since),
  /// throws DataError(file, line, what()) instead, so that the error names where the value is.
  void validateNamingTheFile(const std::function<void()>& validate) const;

  /// "key: value" lines (YAML) of the options bound in `section` (the empty name: those bound
  /// without a section), in table order, with their current values there.
  [[nodiscard]] std::string manifest(const std::string& section) const;

 private:
  std::vector<Entry> entries_;
  /// key -> the file and line readYaml took its value from, while it is unchanged
  std::map<std::string, std::pair<std::filesystem::path, std::size_t>> origins_;
};

// --- implementation -------------------------------------------------------------------------

template <typename Options, typename T>
OptionSpec<Options> fieldSpec(std::string key, std::string flag, std::string unit, std::string doc,
                              OptionRange range, T Options::*member) {
  OptionSpec<Options> spec;
  spec.key = std::move(key);
  spec.flag = std::move(flag);
  spec.unit = std::move(unit);
  spec.doc = std::move(doc);
  spec.range = range;
  if constexpr (std::is_same_v<T, bool>) {
    spec.type = OptionType::kBoolean;
    spec.get = [member](const Options& o) { return o.*member ? 1.0 : 0.0; };
    spec.set = [member](Options& o, double v) { o.*member = v != 0.0; };
  } else if constexpr (std::is_same_v<T, int>) {
    spec.type = OptionType::kInteger;
    spec.get = [member](const Options& o) { return static_cast<double>(o.*member); };
    spec.set = [member](Options& o, double v) { o.*member = static_cast<int>(v); };
  } else {
    static_assert(std::is_same_v<T, double>, "fieldSpec: a double, int or bool field");
    spec.get = [member](const Options& o) { return o.*member; };
    spec.set = [member](Options& o, double v) { o.*member = v; };
  }
  return spec;
}

template <typename Outer, typename Inner>
OptionSchema<Outer> nestedSchema(const OptionSchema<Inner>& schema, Inner Outer::*inner) {
  OptionSchema<Outer> out;
  for (const OptionSpec<Inner>& s : schema) {
    OptionSpec<Outer> o;
    static_cast<OptionInfo&>(o) = s;
    o.get = [get = s.get, inner](const Outer& x) { return get(x.*inner); };
    o.set = [set = s.set, inner](Outer& x, double v) { set(x.*inner, v); };
    out.push_back(std::move(o));
  }
  return out;
}

/// Throws OptionError(key, range.requirement(), the value's text).
[[noreturn]] void throwOutOfRange(const std::string& key, const OptionRange& range, OptionType type,
                                  double value);

template <typename Options>
void checkRanges(const OptionSchema<Options>& schema, const Options& options) {
  for (const OptionSpec<Options>& s : schema) {
    const double value = s.get(options);
    if (!s.range.contains(value)) throwOutOfRange(s.key, s.range, s.type, value);
  }
}

template <typename Options>
void OptionTable::add(const std::string& section, const OptionSchema<Options>& schema,
                      Options& target) {
  for (const OptionSpec<Options>& s : schema) {
    auto setter = [set = s.set, &target](double v) { set(target, v); };
    auto getter = [get = s.get, &target] { return get(target); };
    const auto same = std::find_if(entries_.begin(), entries_.end(),
                                   [&](const Entry& e) { return e.key == s.key; });
    if (same != entries_.end()) {
      same->sections.push_back(section);
      same->setters.push_back(std::move(setter));
      same->getters.push_back(std::move(getter));
      continue;
    }
    Entry e;
    static_cast<OptionInfo&>(e) = s;
    e.sections = {section};
    e.setters.push_back(std::move(setter));
    e.default_text = formatOptionValue(s.type, s.choices, getter());
    e.getters.push_back(std::move(getter));
    entries_.push_back(std::move(e));
  }
}

}  // namespace voxmatch::io
