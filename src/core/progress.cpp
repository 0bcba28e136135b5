#include "voxmatch/core/progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <iostream>

namespace voxmatch {
namespace {

std::string formatRate(double per_second) {
  char text[32];
  std::snprintf(text, sizeof(text), per_second >= 100.0 ? "%.0f/s" : "%.1f/s", per_second);
  return text;
}

// m:ss, or h:mm:ss from an hour on.
std::string formatDuration(double seconds) {
  const auto s = static_cast<long long>(std::llround(std::max(0.0, seconds)));
  char text[32];
  if (s >= 3600) {
    std::snprintf(text, sizeof(text), "%lld:%02lld:%02lld", s / 3600, s / 60 % 60, s % 60);
  } else {
    std::snprintf(text, sizeof(text), "%lld:%02lld", s / 60, s % 60);
  }
  return text;
}

}  // namespace

ProgressBar::ProgressBar(std::string label, std::size_t total, std::string unit,
                         ProgressStyle style, std::ostream* out)
    : label_(std::move(label)),
      total_(total),
      unit_(std::move(unit)),
      style_(style),
      out_(out != nullptr ? out : &std::cerr),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {
  if (style_ == ProgressStyle::kAuto) {
    style_ = ::isatty(STDERR_FILENO) != 0 && out == nullptr ? ProgressStyle::kBar
                                                            : ProgressStyle::kSummary;
  }
}

ProgressBar::~ProgressBar() {
  if (finished_) return;
  if (std::uncaught_exceptions() > 0) {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (drawn_) *out_ << '\n' << std::flush;
    finished_ = true;
    return;
  }
  finish();
}

double ProgressBar::elapsed() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

std::string ProgressBar::barLine(std::size_t done, double seconds) const {
  constexpr int kWidth = 24;
  const double fraction =
      total_ == 0 ? 1.0 : std::min(1.0, static_cast<double>(done) / static_cast<double>(total_));
  const int filled = static_cast<int>(fraction * kWidth);
  std::string line = label_ + " [" + std::string(static_cast<std::size_t>(filled), '#') +
                     std::string(static_cast<std::size_t>(kWidth - filled), '-') + "]  " +
                     std::to_string(done) + "/" + std::to_string(total_) + " " + unit_ +
                     (total_ == 1 ? "" : "s");
  if (done > 0 && seconds > 0.0) {
    const double rate = static_cast<double>(done) / seconds;
    line += "  " + formatRate(rate);
    if (done < total_) {
      line += "  " + formatDuration(static_cast<double>(total_ - done) / rate) + " left";
    }
  }
  return line;
}

std::string ProgressBar::summaryLine(std::size_t done, double seconds) const {
  char time[32];
  std::snprintf(time, sizeof(time), "%.1f s", seconds);
  std::string line =
      label_ + ": " + std::to_string(done) + " " + unit_ + (done == 1 ? "" : "s") + " in " + time;
  if (seconds > 0.0 && done > 0) {
    line += " (" + formatRate(static_cast<double>(done) / seconds) + ")";
  }
  return line;
}

void ProgressBar::draw(bool force) {
  if (style_ != ProgressStyle::kBar) return;
  const auto now = std::chrono::steady_clock::now();
  if (!force && drawn_ && now - last_draw_ < std::chrono::milliseconds(100)) return;
  last_draw_ = now;
  drawn_ = true;
  // Clears what a longer earlier line left.
  *out_ << '\r' << barLine(done_, elapsed()) << (status_.empty() ? "" : "  " + status_) << "\x1b[K"
        << std::flush;
}

void ProgressBar::advance(std::size_t n) {
  const std::lock_guard<std::mutex> lock(mutex_);
  if (finished_) return;
  done_ += n;
  draw(done_ >= total_);
}

void ProgressBar::update(std::size_t done) {
  const std::lock_guard<std::mutex> lock(mutex_);
  if (finished_) return;
  done_ = done;
  draw(done_ >= total_);
}

void ProgressBar::update(std::size_t done, std::string status) {
  const std::lock_guard<std::mutex> lock(mutex_);
  if (finished_) return;
  done_ = done;
  status_ = std::move(status);
  draw(done_ >= total_);
}

void ProgressBar::finish() {
  const std::lock_guard<std::mutex> lock(mutex_);
  if (finished_) return;
  finished_ = true;
  if (style_ == ProgressStyle::kBar) {
    if (!drawn_ || done_ < total_) {
      drawn_ = true;
      *out_ << '\r' << barLine(done_, elapsed()) << (status_.empty() ? "" : "  " + status_)
            << "\x1b[K";
    }
    *out_ << '\n' << std::flush;
  } else if (style_ == ProgressStyle::kSummary) {
    *out_ << summaryLine(done_, elapsed()) << '\n' << std::flush;
  }
}

}  // namespace voxmatch
