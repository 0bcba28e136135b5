#pragma once
// Line charts as PNG files, drawn with PLplot (its pngcairo device): precision–recall curves
// and metric-against-parameter charts. Output is byte-identical for identical input.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "voxmatch/eval/metrics.hpp"

namespace voxmatch::eval {

struct Series {
  std::string label;
  std::vector<double> x;
  std::vector<double> y;
  bool markers = false;  ///< draw a marker at every point as well as the line
};

struct Chart {
  std::string title;
  std::string x_label;
  std::string y_label;
  double x_min = 0.0;
  double x_max = 1.0;
  double y_min = 0.0;
  double y_max = 1.0;
  std::vector<Series> series;
  int width_px = 800;
  int height_px = 600;

  /// Throws OptionError naming the field: a non-finite or empty axis range, a size outside
  /// [200, 4000] px, no series, a series whose x and y differ in length or hold non-finite
  /// values, more than 10 series.
  void validate() const;
};

/// PNG bytes of the chart: series coloured from a fixed palette, a grid, the legend bottom
/// left. Validates the chart. Thread-safe (charts are drawn one at a time).
[[nodiscard]] std::vector<std::uint8_t> renderChartPng(const Chart& chart);

/// Writes renderChartPng() to `file` atomically; throws DataError when it cannot.
void writeChartPng(const std::filesystem::path& file, const Chart& chart);

/// The precision–recall curve of an evaluation as a series (recall on x), named `label`.
[[nodiscard]] Series prSeries(const Evaluation& evaluation, const std::string& label);

/// A precision–recall chart of `curves` (prSeries): pair recall on x from 0, pair precision
/// on y up to 1, the other ends fitted to the curves in steps of 0.1: from recall 0.1 and
/// precision 0.9 outwards, a value on a tenth getting one more step of margin.
[[nodiscard]] Chart prChart(std::string title, std::vector<Series> curves);

}  // namespace voxmatch::eval
