#pragma once
// A line chart of columns of a CSV table (`voxmatch plot`): the figures a study script writes
// as CSV, drawn without a plotting stack.

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "voxmatch/eval/plot.hpp"
#include "voxmatch/io/csv.hpp"

namespace voxmatch::eval {

struct TableChartOptions {
  std::string x;               ///< the column on the x axis
  std::vector<std::string> y;  ///< the columns on the y axis, one series each (at least one)
  /// A column whose values split the rows into series (one per value, in order of first
  /// appearance); empty: none.
  std::string series;
  /// Only the rows whose column equals the value (as text): a row passes when every column
  /// named here holds one of the values given for it (several values of one column: any).
  std::vector<std::pair<std::string, std::string>> where;
  std::string title;
  std::string x_label;  ///< empty: the x column's name
  std::string y_label;  ///< empty: the y columns' names, comma-separated
  /// The y axis; nullopt: the data's range widened by 5 % of it on each side.
  std::optional<std::pair<double, double>> y_range;
  bool markers = true;

  /// Throws OptionError: no x column, no y column, an empty column name, a y range that is not
  /// finite with lo < hi.
  void validate() const;
};

/// The chart of `table`: for each y column and each value of the series column (or each y
/// column alone), the points (x, y) of the rows that pass `where`, sorted by x (stable). A row
/// whose y field is empty has no point in that series; the series is named by its value, its
/// y column, or "value: column" when there are several of both. The x axis spans the points
/// (±0.5 around a single x). Throws DataError(table file, 1, ...) for a column the table does
/// not have, DataError(file, line, ...) for a field that is not a finite number, and
/// DataError(file, 0, ...) when no row passes the filters; OptionError (Chart::validate) for more
/// than 10 series.
[[nodiscard]] Chart chartFromTable(const io::CsvTable& table, const TableChartOptions& options);

}  // namespace voxmatch::eval
