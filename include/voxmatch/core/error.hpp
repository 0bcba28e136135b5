#pragma once
// Error types. Three tiers (see STYLE.md):
//  - bad options: OptionError, naming the option, the value and the allowed range;
//  - bad files or data: DataError, carrying the file, the 1-based line (0 when the problem is
//    not tied to a line) and the offending value; the CLI prints what() as one line;
//  - broken internal invariants: assertions.

#include <cstddef>
#include <filesystem>
#include <stdexcept>
#include <string>

namespace voxmatch {

/// The most bytes of the value an error echoes (the user's text); the rest is cut and its
/// length said. Messages are cut likewise at kMaxMessageBytes.
inline constexpr std::size_t kMaxEchoedBytes = 200;
inline constexpr std::size_t kMaxMessageBytes = 1000;

class DataError : public std::runtime_error {
 public:
  /// what() reads `file:line: message (value)` on one line (line breaks in message or value
  /// become spaces; the message is cut to kMaxMessageBytes, the value to kMaxEchoedBytes);
  /// `:line` is left out when line == 0 and ` (value)` when value is empty.
  DataError(std::filesystem::path file, std::size_t line, std::string message,
            std::string value = {});

  [[nodiscard]] const std::filesystem::path& file() const { return file_; }
  [[nodiscard]] std::size_t line() const { return line_; }
  [[nodiscard]] const std::string& message() const { return message_; }
  [[nodiscard]] const std::string& value() const { return value_; }

 private:
  std::filesystem::path file_;
  std::size_t line_;
  std::string message_;
  std::string value_;
};

class OptionError : public std::invalid_argument {
 public:
  /// what() reads `option <name>: message (value)`.
  OptionError(std::string option, std::string message, std::string value = {});

  [[nodiscard]] const std::string& option() const { return option_; }

 private:
  std::string option_;
};

}  // namespace voxmatch
