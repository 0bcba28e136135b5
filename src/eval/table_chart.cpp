#include "voxmatch/eval/table_chart.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>

#include "voxmatch/core/error.hpp"
#include "voxmatch/io/text.hpp"

namespace voxmatch::eval {

void TableChartOptions::validate() const {
  if (x.empty()) throw OptionError("x", "needs the name of the x column");
  if (y.empty()) throw OptionError("y", "needs at least one y column");
  for (const std::string& c : y) {
    if (c.empty()) throw OptionError("y", "a column name must not be empty");
  }
  for (const auto& [column, value] : where) {
    if (column.empty()) throw OptionError("where", "expected COLUMN=VALUE", "=" + value);
  }
  if (y_range && !(std::isfinite(y_range->first) && std::isfinite(y_range->second) &&
                   y_range->first < y_range->second)) {
    throw OptionError("y range", "must be finite with lo < hi",
                      io::formatDouble(y_range->first) + ":" + io::formatDouble(y_range->second));
  }
}

Chart chartFromTable(const io::CsvTable& table, const TableChartOptions& o) {
  o.validate();
  const std::size_t x = table.column(o.x);
  std::vector<std::size_t> ys;
  for (const std::string& c : o.y) ys.push_back(table.column(c));
  const bool split = !o.series.empty();
  const std::size_t by = split ? table.column(o.series) : 0;
  // Filters by column: a row passes when, for every filtered column, it holds one of its values.
  std::vector<std::pair<std::size_t, std::vector<std::string>>> filters;
  for (const auto& [column, value] : o.where) {
    const std::size_t c = table.column(column);
    const auto it =
        std::find_if(filters.begin(), filters.end(), [&](const auto& f) { return f.first == c; });
    if (it == filters.end()) {
      filters.push_back({c, {value}});
    } else {
      it->second.push_back(value);
    }
  }

  std::vector<std::string> groups;  // series values in order of first appearance
  struct Point {
    double x, y;
  };
  std::vector<std::vector<std::vector<Point>>> points;  // [y column][group]
  points.resize(ys.size());
  std::size_t kept = 0;
  for (const io::CsvTable::Row& row : table.rows()) {
    const bool pass = std::all_of(filters.begin(), filters.end(), [&](const auto& f) {
      return std::find(f.second.begin(), f.second.end(), row.fields[f.first]) != f.second.end();
    });
    if (!pass) continue;
    ++kept;
    std::size_t g = 0;
    if (split) {
      const auto it = std::find(groups.begin(), groups.end(), row.fields[by]);
      g = static_cast<std::size_t>(it - groups.begin());
      if (it == groups.end()) groups.push_back(row.fields[by]);
    } else if (groups.empty()) {
      groups.emplace_back();
    }
    const double xv = io::parseDouble(row.fields[x], table.file(), row.line, o.x);
    for (std::size_t k = 0; k < ys.size(); ++k) {
      const std::string& field = row.fields[ys[k]];
      if (field.empty()) continue;
      if (points[k].size() < groups.size()) points[k].resize(groups.size());
      points[k][g].push_back({xv, io::parseDouble(field, table.file(), row.line, o.y[k])});
    }
  }
  if (kept == 0) throw DataError(table.file(), 0, "no row passes the filters");

  Chart chart;
  chart.title = o.title;
  chart.x_label = o.x_label.empty() ? o.x : o.x_label;
  if (o.y_label.empty()) {
    for (std::size_t k = 0; k < o.y.size(); ++k) chart.y_label += (k ? ", " : "") + o.y[k];
  } else {
    chart.y_label = o.y_label;
  }
  constexpr double kInf = std::numeric_limits<double>::infinity();
  double x_lo = kInf, x_hi = -kInf, y_lo = kInf, y_hi = -kInf;
  for (std::size_t k = 0; k < ys.size(); ++k) {
    for (std::size_t g = 0; g < points[k].size(); ++g) {
      std::vector<Point>& p = points[k][g];
      if (p.empty()) continue;
      std::stable_sort(p.begin(), p.end(),
                       [](const Point& a, const Point& b) { return a.x < b.x; });
      Series s;
      if (!split) {
        s.label = o.y[k];
      } else if (ys.size() == 1) {
        s.label = groups[g];
      } else {
        s.label = groups[g] + ": " + o.y[k];
      }
      s.markers = o.markers;
      for (const Point& q : p) {
        s.x.push_back(q.x);
        s.y.push_back(q.y);
        x_lo = std::min(x_lo, q.x);
        x_hi = std::max(x_hi, q.x);
        y_lo = std::min(y_lo, q.y);
        y_hi = std::max(y_hi, q.y);
      }
      chart.series.push_back(std::move(s));
    }
  }
  if (chart.series.empty()) throw DataError(table.file(), 0, "no value to plot in the y columns");
  if (x_lo == x_hi) {
    x_lo -= 0.5;
    x_hi += 0.5;
  }
  if (o.y_range) {
    std::tie(chart.y_min, chart.y_max) = *o.y_range;
  } else {
    const double pad = y_hi > y_lo ? 0.05 * (y_hi - y_lo) : 0.5;
    chart.y_min = y_lo - pad;
    chart.y_max = y_hi + pad;
  }
  chart.x_min = x_lo;
  chart.x_max = x_hi;
  chart.validate();
  return chart;
}

}  // namespace voxmatch::eval
