#include "voxmatch/eval/plot.hpp"

#include <plplot/plstream.h>

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <iterator>
#include <mutex>

#include "voxmatch/core/error.hpp"
#include "voxmatch/io/atomic_file.hpp"
#include "voxmatch/io/text.hpp"

namespace voxmatch::eval {
namespace {

// The "tab10" palette.
constexpr std::array<std::array<int, 3>, 10> kPalette = {{{31, 119, 180},
                                                          {255, 127, 14},
                                                          {44, 160, 44},
                                                          {214, 39, 40},
                                                          {148, 103, 189},
                                                          {140, 86, 75},
                                                          {227, 119, 194},
                                                          {127, 127, 127},
                                                          {188, 189, 34},
                                                          {23, 190, 207}}};

// PLplot keeps library-wide state (the current stream, driver tables): one chart at a time.
std::mutex& plplotMutex() {
  static std::mutex m;
  return m;
}

}  // namespace

void Chart::validate() const {
  const auto fmt = [](double v) { return io::formatDouble(v); };
  if (!std::isfinite(x_min) || !std::isfinite(x_max) || !(x_min < x_max)) {
    throw OptionError("x range", "must be finite with x_min < x_max",
                      fmt(x_min) + " .. " + fmt(x_max));
  }
  if (!std::isfinite(y_min) || !std::isfinite(y_max) || !(y_min < y_max)) {
    throw OptionError("y range", "must be finite with y_min < y_max",
                      fmt(y_min) + " .. " + fmt(y_max));
  }
  if (width_px < 200 || width_px > 4000 || height_px < 200 || height_px > 4000) {
    throw OptionError("size", "must be 200 to 4000 px a side",
                      std::to_string(width_px) + "x" + std::to_string(height_px));
  }
  if (series.empty()) throw OptionError("series", "a chart needs at least one series", "0");
  if (series.size() > kPalette.size()) {
    throw OptionError("series", "at most 10 series per chart", std::to_string(series.size()));
  }
  for (const Series& s : series) {
    if (s.x.size() != s.y.size()) {
      throw OptionError("series " + s.label, "x and y must have the same length",
                        std::to_string(s.x.size()) + " vs " + std::to_string(s.y.size()));
    }
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) {
        throw OptionError("series " + s.label, "values must be finite",
                          fmt(s.x[i]) + ", " + fmt(s.y[i]));
      }
    }
  }
}

std::vector<std::uint8_t> renderChartPng(const Chart& chart) {
  chart.validate();
  const std::lock_guard<std::mutex> lock(plplotMutex());
  // PLplot writes to a file name and exits the process on a file it cannot open: draw into a
  // private temporary folder, then read the bytes back.
  const std::filesystem::path folder =
      std::filesystem::temp_directory_path() / ("voxmatch-plot-" + std::to_string(::getpid()));
  std::filesystem::create_directories(folder);
  const std::filesystem::path temporary = folder / "chart.png";
  {
    plstream pls;
    pls.sdev("pngcairo");
    pls.sfnam(temporary.c_str());
    const std::string geometry =
        std::to_string(chart.width_px) + "x" + std::to_string(chart.height_px);
    pls.setopt("geometry", geometry.c_str());
    pls.scolbg(255, 255, 255);
    pls.scol0(1, 0, 0, 0);  // axes and labels in black
    for (std::size_t i = 0; i < chart.series.size(); ++i) {
      const auto& c = kPalette[i];
      pls.scol0(static_cast<PLINT>(2 + i), c[0], c[1], c[2]);
    }
    pls.scol0(15, 210, 210, 210);  // grid
    pls.init();
    pls.col0(1);
    pls.env(chart.x_min, chart.x_max, chart.y_min, chart.y_max, 0, 0);
    pls.col0(15);
    pls.width(0.5);
    pls.box("g", 0.0, 0, "g", 0.0, 0);
    pls.col0(1);
    pls.width(1.0);
    pls.box("bc", 0.0, 0, "bc", 0.0, 0);  // the frame again, over the grid
    pls.lab(chart.x_label.c_str(), chart.y_label.c_str(), chart.title.c_str());
    for (std::size_t i = 0; i < chart.series.size(); ++i) {
      const Series& s = chart.series[i];
      pls.col0(static_cast<PLINT>(2 + i));
      pls.width(2.0);
      if (s.x.size() >= 2) {
        pls.line(static_cast<PLINT>(s.x.size()), s.x.data(), s.y.data());
      }
      if (s.markers || s.x.size() == 1) {
        pls.poin(static_cast<PLINT>(s.x.size()), s.x.data(), s.y.data(), 17);
      }
    }
    // Legend.
    const auto n = static_cast<PLINT>(chart.series.size());
    std::vector<PLINT> opt(n), text_colors(n), line_colors(n), line_styles(n, 1), symbol_colors(n),
        symbol_numbers(n, 1), box_colors(n, 0), box_patterns(n, 0);
    std::vector<PLFLT> line_widths(n, 2.0), symbol_scales(n, 1.0), box_scales(n, 0.0),
        box_line_widths(n, 0.0);
    std::vector<const char*> text(n), symbols(n, "#(728)");
    for (PLINT i = 0; i < n; ++i) {
      const Series& s = chart.series[static_cast<std::size_t>(i)];
      opt[static_cast<std::size_t>(i)] = PL_LEGEND_LINE | (s.markers ? PL_LEGEND_SYMBOL : 0);
      text_colors[static_cast<std::size_t>(i)] = 1;
      line_colors[static_cast<std::size_t>(i)] = symbol_colors[static_cast<std::size_t>(i)] = 2 + i;
      text[static_cast<std::size_t>(i)] = s.label.c_str();
    }
    PLFLT legend_width = 0.0, legend_height = 0.0;
    pls.col0(1);
    pls.legend(&legend_width, &legend_height, PL_LEGEND_BACKGROUND | PL_LEGEND_BOUNDING_BOX,
               PL_POSITION_BOTTOM | PL_POSITION_LEFT | PL_POSITION_INSIDE, 0.03, 0.03, 0.08, 0, 1,
               1, 0, 0, n, opt.data(), 1.0, 1.0, 2.0, 0.0, text_colors.data(), text.data(),
               box_colors.data(), box_patterns.data(), box_scales.data(), box_line_widths.data(),
               line_colors.data(), line_styles.data(), line_widths.data(), symbol_colors.data(),
               symbol_scales.data(), symbol_numbers.data(), symbols.data());
  }  // the stream's destructor finishes and closes the file
  std::vector<std::uint8_t> png;
  {
    std::ifstream in(temporary, std::ios::binary);
    png.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  std::error_code ignored;
  std::filesystem::remove_all(folder, ignored);
  if (png.empty()) throw DataError(temporary, 0, "PLplot's pngcairo device wrote nothing");
  return png;
}

void writeChartPng(const std::filesystem::path& file, const Chart& chart) {
  const std::vector<std::uint8_t> png = renderChartPng(chart);
  io::writeFileAtomically(file,
                          std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
}

Series prSeries(const Evaluation& evaluation, const std::string& label) {
  Series s;
  s.label = label;
  for (const CurvePoint& p : evaluation.pr_curve) {
    s.x.push_back(p.recall);
    s.y.push_back(p.precision);
  }
  return s;
}

Chart prChart(std::string title, std::vector<Series> curves) {
  Chart chart;
  chart.title = std::move(title);
  chart.x_label = "pair recall";
  chart.y_label = "pair precision";
  double max_recall = 0.1, min_precision = 0.9;
  for (const Series& s : curves) {
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      max_recall = std::max(max_recall, s.x[i]);
      min_precision = std::min(min_precision, s.y[i]);
    }
  }
  chart.x_max = std::min(1.0, std::ceil(max_recall * 10.0 + 1e-9) / 10.0);
  chart.y_min = std::max(0.0, std::floor(min_precision * 10.0 - 1e-9) / 10.0);
  chart.series = std::move(curves);
  return chart;
}

}  // namespace voxmatch::eval
