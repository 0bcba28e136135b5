// voxmatch plot TABLE.csv --x COLUMN --y COLUMN [--series COLUMN] --out CHART.png: a line chart
// of columns of a CSV table (a study's figures), one series per y column or per value.

#include <iostream>
#include <memory>

#include "commands.hpp"
#include "voxmatch/core/error.hpp"
#include "voxmatch/eval/table_chart.hpp"
#include "voxmatch/io/text.hpp"

namespace voxmatch::cli {
namespace {

struct PlotArgs {
  std::filesystem::path table;
  std::filesystem::path out;
  eval::TableChartOptions chart;
  std::vector<std::string> where;
  std::optional<std::string> y_range;
};

int runPlot(PlotArgs& args) {
  for (const std::string& w : args.where) {
    const auto eq = w.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw OptionError("--where", "expected COLUMN=VALUE", w);
    }
    args.chart.where.emplace_back(w.substr(0, eq), w.substr(eq + 1));
  }
  if (args.y_range) {
    const auto colon = args.y_range->find(':');
    if (colon == std::string::npos) throw OptionError("--y-range", "expected LO:HI", *args.y_range);
    const auto number = [&](std::string_view text) {
      try {
        return io::parseDouble(text, "--y-range", 0, "--y-range");
      } catch (const DataError&) {
        throw OptionError("--y-range", "expected LO:HI with finite numbers", *args.y_range);
      }
    };
    args.chart.y_range = {{number(std::string_view(*args.y_range).substr(0, colon)),
                           number(std::string_view(*args.y_range).substr(colon + 1))}};
  }
  args.chart.validate();
  const io::CsvTable table = io::CsvTable::read(args.table);
  const eval::Chart chart = eval::chartFromTable(table, args.chart);
  eval::writeChartPng(args.out, chart);
  std::size_t points = 0;
  for (const eval::Series& s : chart.series) points += s.x.size();
  std::cout << "wrote " << args.out.string() << " (" << chart.series.size() << " series, " << points
            << " points)\n";
  return kExitOk;
}

}  // namespace

void registerPlot(CLI::App& app, Runner& runner) {
  auto args = std::make_shared<PlotArgs>();
  CLI::App* sub = app.add_subcommand(
      "plot", "Draw columns of a CSV table (a study's figures) as a line chart (PNG)");
  sub->add_option("table", args->table, "CSV file with a header row")->required();
  sub->add_option("--x", args->chart.x, "column on the x axis")->required();
  sub->add_option("--y", args->chart.y, "column on the y axis; repeat for several series")
      ->required();
  sub->add_option("--series", args->chart.series,
                  "column whose values split the rows into series (one per value)");
  sub->add_option("--where", args->where,
                  "COLUMN=VALUE: only the rows whose column has this value; repeatable (values "
                  "of one column: any of them)");
  sub->add_option("--out", args->out, "PNG file to write")->required();
  sub->add_option("--title", args->chart.title, "chart title");
  sub->add_option("--x-label", args->chart.x_label, "x axis label (default: the x column)");
  sub->add_option("--y-label", args->chart.y_label, "y axis label (default: the y columns)");
  sub->add_option("--y-range", args->y_range, "LO:HI of the y axis (default: fitted to the data)");
  sub->add_flag("!--no-markers", args->chart.markers, "lines only, no marker at each point");
  sub->callback([args, &runner] { runner = [args] { return runPlot(*args); }; });
}

}  // namespace voxmatch::cli
