#include "voxmatch/core/error.hpp"

#include <utility>

namespace voxmatch {
namespace {

// An error is printed as one line: line breaks inside a message or value become spaces, and a
// text longer than `limit` is cut (at a UTF-8 character boundary) and says so.
std::string oneLine(std::string text, std::size_t limit) {
  if (text.size() > limit) {
    std::size_t cut = limit;
    while (cut > 0 && (static_cast<unsigned char>(text[cut]) & 0xC0u) == 0x80u) --cut;
    const std::size_t total = text.size();
    text.resize(cut);
    text.append("… [").append(std::to_string(total)).append(" bytes in all]");
  }
  for (char& c : text) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  const auto last = text.find_last_not_of(' ');
  text.erase(last == std::string::npos ? 0 : last + 1);
  return text;
}

std::string formatDataError(const std::filesystem::path& file, std::size_t line,
                            const std::string& message, const std::string& value) {
  // Appended piece by piece: GCC 12 warns falsely (-Wrestrict) on `"x" + std::string`.
  std::string text = file.string();
  if (line > 0) text.append(":").append(std::to_string(line));
  text.append(": ").append(oneLine(message, kMaxMessageBytes));
  if (!value.empty()) text.append(" (").append(oneLine(value, kMaxEchoedBytes)).append(")");
  return text;
}

std::string formatOptionError(const std::string& option, const std::string& message,
                              const std::string& value) {
  std::string text = "option ";
  text.append(option).append(": ").append(oneLine(message, kMaxMessageBytes));
  if (!value.empty()) text.append(" (").append(oneLine(value, kMaxEchoedBytes)).append(")");
  return text;
}

}  // namespace

DataError::DataError(std::filesystem::path file, std::size_t line, std::string message,
                     std::string value)
    : std::runtime_error(formatDataError(file, line, message, value)),
      file_(std::move(file)),
      line_(line),
      message_(std::move(message)),
      value_(std::move(value)) {}

OptionError::OptionError(std::string option, std::string message, std::string value)
    : std::invalid_argument(formatOptionError(option, message, value)),
      option_(std::move(option)) {}

}  // namespace voxmatch
