#include "voxmatch/eval/table_chart.hpp"

#include <gtest/gtest.h>

#include "test_util.hpp"
#include "voxmatch/core/error.hpp"

namespace voxmatch::eval {
namespace {

using test::TempDir;

io::CsvTable tableOf(const TempDir& dir, const std::string& text) {
  const auto file = dir / "table.csv";
  test::writeText(file, text);
  return io::CsvTable::read(file);
}

constexpr const char* kStudy =
    "positives,labels,top1,balanced\n"
    "voxel,100,0.5,0.52\n"
    "voxel,1,0.3,\n"
    "none,1,0.2,0.21\n"
    "voxel,10,0.4,0.41\n"
    "none,100,0.25,0.27\n";

TEST(TableChart, OneSeriesPerValueSortedByX) {
  TempDir dir;
  TableChartOptions o;
  o.x = "labels";
  o.y = {"top1"};
  o.series = "positives";
  const Chart c = chartFromTable(tableOf(dir, kStudy), o);
  ASSERT_EQ(c.series.size(), 2u);
  EXPECT_EQ(c.series[0].label, "voxel");  // first appearance
  EXPECT_EQ(c.series[0].x, (std::vector<double>{1, 10, 100}));
  EXPECT_EQ(c.series[0].y, (std::vector<double>{0.3, 0.4, 0.5}));
  EXPECT_EQ(c.series[1].label, "none");
  EXPECT_EQ(c.series[1].x, (std::vector<double>{1, 100}));
  EXPECT_EQ(c.x_label, "labels");
  EXPECT_EQ(c.y_label, "top1");
  EXPECT_DOUBLE_EQ(c.x_min, 1.0);
  EXPECT_DOUBLE_EQ(c.x_max, 100.0);
  // The data's y range, 0.2 to 0.5, widened by 5 % of it on each side.
  EXPECT_NEAR(c.y_min, 0.185, 1e-12);
  EXPECT_NEAR(c.y_max, 0.515, 1e-12);
}

TEST(TableChart, SeveralColumnsFiltersAndEmptyFields) {
  TempDir dir;
  TableChartOptions o;
  o.x = "labels";
  o.y = {"top1", "balanced"};
  o.where = {{"positives", "voxel"}};
  o.y_range = {{0.0, 1.0}};
  const Chart c = chartFromTable(tableOf(dir, kStudy), o);
  ASSERT_EQ(c.series.size(), 2u);
  EXPECT_EQ(c.series[0].label, "top1");
  EXPECT_EQ(c.series[1].label, "balanced");
  // The empty balanced field of the 1 % row has no point.
  EXPECT_EQ(c.series[1].x, (std::vector<double>{10, 100}));
  EXPECT_EQ(c.y_label, "top1, balanced");
  EXPECT_EQ(c.y_min, 0.0);
  EXPECT_EQ(c.y_max, 1.0);
  // Two values of one column: either passes.
  o.where = {{"positives", "voxel"}, {"positives", "none"}, {"labels", "100"}};
  const Chart either = chartFromTable(tableOf(dir, kStudy), o);
  ASSERT_EQ(either.series.size(), 2u);
  EXPECT_EQ(either.series[0].x, (std::vector<double>{100, 100}));
  // Both columns and a series: "value: column".
  o.where.clear();
  o.series = "positives";
  const Chart both = chartFromTable(tableOf(dir, kStudy), o);
  ASSERT_EQ(both.series.size(), 4u);
  EXPECT_EQ(both.series[0].label, "voxel: top1");
  EXPECT_EQ(both.series[3].label, "none: balanced");
  EXPECT_FALSE(renderChartPng(both).empty());
}

TEST(TableChart, BadColumnsValuesAndFiltersAreErrorsNamingTheFile) {
  TempDir dir;
  const io::CsvTable table = tableOf(dir, kStudy);
  TableChartOptions o;
  o.x = "labels";
  o.y = {"accuracy"};
  try {
    (void)chartFromTable(table, o);
    ADD_FAILURE() << "accepted an unknown column";
  } catch (const DataError& e) {
    EXPECT_EQ(e.line(), 1u);
    EXPECT_NE(std::string(e.what()).find("accuracy"), std::string::npos) << e.what();
  }
  o.y = {"top1"};
  o.x = "positives";  // not a number
  try {
    (void)chartFromTable(table, o);
    ADD_FAILURE() << "accepted a text x";
  } catch (const DataError& e) {
    EXPECT_EQ(e.line(), 2u);
    EXPECT_NE(std::string(e.what()).find("voxel"), std::string::npos) << e.what();
  }
  o.x = "labels";
  o.where = {{"positives", "truth"}};
  EXPECT_THROW((void)chartFromTable(table, o), DataError);
  o.where.clear();
  o.y_range = {{1.0, 1.0}};
  EXPECT_THROW((void)chartFromTable(table, o), OptionError);
  o.y_range.reset();
  o.y.clear();
  EXPECT_THROW((void)chartFromTable(table, o), OptionError);
  // More series than the palette: one per value of a column of eleven values.
  std::string many = "k,x,y\n";
  for (int i = 0; i < 11; ++i) many += std::to_string(i) + ",1,2\n";
  TableChartOptions m;
  m.x = "x";
  m.y = {"y"};
  m.series = "k";
  EXPECT_THROW((void)chartFromTable(tableOf(dir, many), m), OptionError);
  // A non-finite value.
  TableChartOptions f;
  f.x = "x";
  f.y = {"y"};
  EXPECT_THROW((void)chartFromTable(tableOf(dir, "x,y\n1,inf\n"), f), DataError);
}

}  // namespace
}  // namespace voxmatch::eval
