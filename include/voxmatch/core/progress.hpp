#pragma once
// Progress of long work, on stderr: what every command shows while it runs.

#include <chrono>
#include <cstddef>
#include <mutex>
#include <ostream>
#include <string>

namespace voxmatch {

/// How a ProgressBar shows itself.
enum class ProgressStyle {
  kAuto,     ///< kBar when stderr is a terminal, kSummary otherwise
  kBar,      ///< a bar redrawn in place: done/total, rate, time left
  kSummary,  ///< nothing while running; one line when finished
  kSilent,   ///< nothing at all
};

/// Counts work done out of a known total. With kBar the line
///   `mining [########------------]  120/300 episodes  24.1/s  0:07 left`
/// is redrawn at most ten times a second (and when the total is reached); finish() then ends
/// the line. With kSummary, finish() prints `mining: 300 episodes in 12.4 s (24.2/s)`.
/// `unit` is singular ("episode"); counts other than 1 add an s. advance() may be called from
/// any thread. Output goes to `out` (default std::cerr).
class ProgressBar {
 public:
  ProgressBar(std::string label, std::size_t total, std::string unit,
              ProgressStyle style = ProgressStyle::kAuto, std::ostream* out = nullptr);
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;
  /// Calls finish() when it has not been called (an exception unwinding: the bar's line is
  /// ended so that the error starts on a line of its own, and no summary is printed).
  ~ProgressBar();

  /// `n` more units done.
  void advance(std::size_t n = 1);
  /// `done` units done in all (for work that reports totals, not steps).
  void update(std::size_t done);
  /// The same, with what the work is doing now, shown after the bar (kBar) until replaced.
  void update(std::size_t done, std::string status);
  /// Ends the bar's line (kBar) or prints the summary (kSummary); later calls do nothing.
  void finish();

  /// The line kBar draws, for `done` of the total after `seconds` (no carriage return, no
  /// status).
  [[nodiscard]] std::string barLine(std::size_t done, double seconds) const;
  /// The line kSummary prints (no newline).
  [[nodiscard]] std::string summaryLine(std::size_t done, double seconds) const;

 private:
  void draw(bool force);
  [[nodiscard]] double elapsed() const;

  std::string label_;
  std::size_t total_;
  std::string unit_;
  ProgressStyle style_;
  std::ostream* out_;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_;
  std::size_t done_ = 0;
  std::string status_;
  bool drawn_ = false;
  bool finished_ = false;
  std::mutex mutex_;
};

}  // namespace voxmatch
