#include "voxmatch/eval/comparison.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "test_util.hpp"
#include "voxmatch/core/error.hpp"

namespace voxmatch::eval {
namespace {

using test::TempDir;
using ::testing::HasSubstr;

TEST(StudyGrid, PolygonRunsIgnoreVoxelSizesAndCarving) {
  StudyGrid grid;
  grid.max_depths_m = {0.5, 0.7};
  grid.voxel_sizes_m = {0.02, 0.04};
  grid.carve = {true, false};
  const auto runs = grid.expand("home");
  // Per depth: one polygon run and 2 × 2 voxel runs.
  ASSERT_EQ(runs.size(), 10u);
  std::set<std::string> ids;
  std::size_t polygon = 0;
  for (const RunSetting& r : runs) {
    EXPECT_TRUE(ids.insert(r.id()).second) << r.id();
    EXPECT_EQ(r.dataset, "home");
    if (r.method == "polygon") {
      ++polygon;
      EXPECT_FALSE(r.voxel_size_m);
      EXPECT_FALSE(r.carve);
    } else {
      EXPECT_TRUE(r.voxel_size_m && r.carve);
    }
  }
  EXPECT_EQ(polygon, 2u);
  EXPECT_EQ(runs[0].id(), "home_polygon_d0.50");
  EXPECT_EQ(runs[1].id(), "home_voxel_d0.50_v0.020_carve");
  EXPECT_EQ(runs[2].id(), "home_voxel_d0.50_v0.020_nocarve");
  EXPECT_EQ(runs[2].variant(), "voxel 2 cm no carving");
  EXPECT_EQ(runs[0].variant(), "polygon");
  EXPECT_DOUBLE_EQ(runs[5].max_depth_m, 0.7);
}

TEST(StudyGrid, ValidateNamesTheList) {
  const auto rejects = [](auto change, const std::string& option) {
    StudyGrid g;
    change(g);
    try {
      g.validate();
      ADD_FAILURE() << "accepted a bad " << option;
    } catch (const OptionError& e) {
      EXPECT_EQ(e.option(), option);
    }
  };
  rejects([](StudyGrid& g) { g.methods = {}; }, "methods");
  rejects([](StudyGrid& g) { g.methods = {"voxel", "lidar"}; }, "methods");
  rejects([](StudyGrid& g) { g.methods = {"voxel", "voxel"}; }, "methods");
  rejects([](StudyGrid& g) { g.max_depths_m = {0.5, 0.5}; }, "max_depth_m");
  rejects([](StudyGrid& g) { g.max_depths_m = {0.0}; }, "max_depth_m");
  rejects([](StudyGrid& g) { g.max_depths_m = {}; }, "max_depth_m");
  rejects([](StudyGrid& g) { g.voxel_sizes_m = {-0.02}; }, "voxel_size_m");
  rejects([](StudyGrid& g) { g.voxel_sizes_m = {2.0}; }, "voxel_size_m");
  rejects([](StudyGrid& g) { g.carve = {}; }, "carve");
  rejects([](StudyGrid& g) { g.carve = {true, true}; }, "carve");
}

TEST(ParseNumberList, ListsAndRangesWithTheStopIncluded) {
  EXPECT_EQ(parseNumberList("0.5,0.7", "x"), (std::vector<double>{0.5, 0.7}));
  EXPECT_EQ(parseNumberList("30", "x"), (std::vector<double>{30.0}));
  // The paper's study: 0.5 to 1.0 m in 0.1 m steps, six values, exactly as typed.
  EXPECT_EQ(parseNumberList("0.5:1.0:0.1", "x"),
            (std::vector<double>{0.5, 0.6, 0.7, 0.8, 0.9, 1.0}));
  EXPECT_EQ(parseNumberList("0.2:0.5:0.1", "x"), (std::vector<double>{0.2, 0.3, 0.4, 0.5}));
  EXPECT_EQ(parseNumberList("1:1:1", "x"), (std::vector<double>{1.0}));
  for (const char* bad : {"", "0.5,", ",0.5", "0.5,abc", "nan", "1:0:0.1", "0:1:0", "0:1:-1",
                          "0:1000:0.5", "0.5:x:0.1"}) {
    EXPECT_THROW((void)parseNumberList(bad, "--max-depths"), OptionError) << bad;
  }
  try {
    (void)parseNumberList("0.5,abc", "--max-depths");
  } catch (const OptionError& e) {
    EXPECT_EQ(e.option(), "--max-depths");
    EXPECT_THAT(e.what(), HasSubstr("abc"));
  }
}

TEST(StudyConfig, ReadsDatasetsAndTheGrid) {
  TempDir dir;
  test::writeText(dir / "study.yaml",
                  "datasets:\n"
                  "  - {name: homes, preset: demo, seed: 7, clutter: [sparse, cluttered]}\n"
                  "  - name: kitti\n"
                  "    path: data/kitti\n"
                  "    mine_config: road.yaml\n"
                  "methods: [voxel]\n"
                  "max_depth_m: \"0.5:0.7:0.1\"\n"
                  "voxel_size_m: [0.02, 0.04]\n"
                  "carve: [true, false]\n"
                  "target_precision: 0.9\n");
  const StudyConfig c = readStudyConfig(dir / "study.yaml");
  ASSERT_EQ(c.datasets.size(), 3u);
  EXPECT_EQ(c.datasets[0].name, "homes_sparse");
  EXPECT_EQ(c.datasets[1].name, "homes_cluttered");
  EXPECT_EQ(*c.datasets[1].clutter, "cluttered");
  EXPECT_EQ(*c.datasets[1].seed, 7u);
  EXPECT_EQ(c.datasets[1].preset, "demo");
  EXPECT_EQ(c.datasets[2].path, dir / "data/kitti");  // relative to the study file
  EXPECT_EQ(*c.datasets[2].mine_config, dir / "road.yaml");
  EXPECT_EQ(c.grid.methods, (std::vector<std::string>{"voxel"}));
  EXPECT_EQ(c.grid.max_depths_m, (std::vector<double>{0.5, 0.6, 0.7}));
  EXPECT_EQ(c.grid.voxel_sizes_m, (std::vector<double>{0.02, 0.04}));
  EXPECT_EQ(c.grid.carve, (std::vector<bool>{true, false}));
  EXPECT_DOUBLE_EQ(c.target_precision, 0.9);
  // The datasets may be left to the command line.
  test::writeText(dir / "grid.yaml", "max_depth_m: [0.5]\n");
  EXPECT_TRUE(readStudyConfig(dir / "grid.yaml").datasets.empty());
}

TEST(StudyConfig, BadFilesNameTheFileAndLine) {
  TempDir dir;
  const auto rejects = [&](const std::string& text, const std::string& where,
                           const std::string& message) {
    test::writeText(dir / "s.yaml", text);
    EXPECT_DATA_ERROR((void)readStudyConfig(dir / "s.yaml"), where, message);
  };
  rejects("datasets: [{preset: tiny}]\nmax_depth: [0.5]\n", "s.yaml:2", "unknown key");
  rejects("datasets: [{preset: tiny, colour: red}]\n", "s.yaml:1", "unknown dataset key");
  rejects("datasets: {preset: tiny}\n", "s.yaml:1", "expected a list");
  rejects("datasets: [tiny]\n", "s.yaml:1", "must be a map");
  rejects("datasets: []\n", "s.yaml:1", "empty");
  rejects("datasets: [{preset: tiny}]\nmax_depth_m: [0.5, x]\n", "s.yaml:2", "malformed number");
  rejects("datasets: [{preset: tiny}]\nmax_depth_m: \"1:0:1\"\n", "s.yaml:2", "stop");
  rejects("datasets: [{preset: tiny}]\ncarve: [maybe]\n", "s.yaml:2", "true or false");
  rejects("datasets: [{preset: tiny, seed: -1}]\n", "s.yaml:1", "seed");
  rejects("datasets: [{preset: tiny\n", "s.yaml", "malformed YAML");
  // A list or a map as a key (yaml-cpp's "bad conversion" before), at the top or in a dataset.
  rejects("datasets: [{preset: tiny}]\n? [a, b]\n: 1\n", "s.yaml:2", "expected a key name");
  rejects("datasets: [{preset: tiny, {a: b}: 1}]\n", "s.yaml:1", "expected a key name");
  // A key given twice (yaml-cpp would keep the last).
  rejects("datasets: [{preset: tiny}]\nmethods: [voxel]\nmethods: [polygon]\n", "s.yaml:3",
          "key given twice (methods)");
  rejects("datasets: [{preset: tiny, homes: 2, homes: 3}]\n", "s.yaml:1",
          "key given twice (homes)");
  // Integers beyond a home count are refused, not truncated to 32 bits.
  rejects("datasets: [{preset: tiny, homes: 4294967297}]\n", "s.yaml:1",
          "homes: must be in [1, 100000] (4294967297)");
  // Semantic errors name the file (and the key's line where the key is a top-level one).
  const auto invalid = [&](const std::string& text, const std::string& message) {
    test::writeText(dir / "s.yaml", text);
    EXPECT_DATA_ERROR((void)readStudyConfig(dir / "s.yaml"), "s.yaml", message);
  };
  test::writeText(dir / "s.yaml", "datasets: [{preset: tiny}]\n\nmax_depth_m: [200]\n");
  EXPECT_DATA_ERROR((void)readStudyConfig(dir / "s.yaml"), "s.yaml:3",
                    "option max_depth_m: must be in (0, 100] (200)");
  invalid("datasets: [{preset: huge}]\n", "preset must be tiny, demo or paper");
  invalid("datasets: [{preset: tiny, path: x}]\n", "exactly one of path and preset");
  invalid("datasets: [{path: x, seed: 3}]\n", "presets only");
  invalid("datasets: [{preset: tiny, clutter: messy}]\n", "clutter must be");
  invalid("datasets: [{preset: tiny}, {preset: tiny}]\n", "name used twice");
  invalid("datasets: [{preset: tiny, name: 'a b'}]\n", "a name needs");
  invalid("datasets: [{preset: tiny, homes: 0}]\n", "homes: must be in [1, 100000]");
  invalid("datasets: [{preset: tiny}]\nmethods: [voxel, voxel]\n", "listed twice");
  invalid("datasets: [{preset: tiny}]\ntarget_precision: 1.5\n", "[0, 1]");
}

// A hand-made evaluation: the reports must carry exactly these figures.
RunResult result(const std::string& method, double depth, double precision, double seconds) {
  RunResult r;
  r.setting.dataset = "home";
  r.setting.method = method;
  r.setting.max_depth_m = depth;
  if (method == "voxel") {
    r.setting.voxel_size_m = 0.02;
    r.setting.carve = true;
  }
  r.evaluation.method = method;
  r.evaluation.episodes = 1;
  r.evaluation.detections = 200;
  r.evaluation.pairs = 100;
  r.evaluation.right_pairs = static_cast<std::size_t>(precision * 100.0);
  r.evaluation.truth_pairs = 1000;
  r.evaluation.precision = precision;
  r.evaluation.recall = 0.1 * depth;
  r.evaluation.macro_precision = precision - 0.05;
  r.evaluation.pr_curve = {{0.9, 1.0, 0.01}, {0.0, precision, r.evaluation.recall}};
  r.seconds = seconds;
  r.peak_rss_mib = 100.0;
  r.pairs_file = "runs/" + r.setting.id() + "/pairs.csv";
  return r;
}

std::vector<RunResult> twoDepths() {
  return {result("polygon", 0.5, 0.8, 1.0), result("voxel", 0.5, 0.95, 2.0),
          result("polygon", 0.7, 0.75, 1.0), result("voxel", 0.7, 0.9, 4.0)};
}

TEST(Comparison, CsvHasOneRowPerRunWithTheEvaluationsFigures) {
  const auto results = twoDepths();
  std::istringstream in(comparisonCsv(results));
  std::string header, line;
  std::getline(in, header);
  EXPECT_THAT(header, HasSubstr("dataset,method,max_depth_m,voxel_size_m,carve,seconds,"));
  std::vector<std::string> rows;
  while (std::getline(in, line)) rows.push_back(line);
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_THAT(rows[0], HasSubstr("home,polygon,0.5,,,1.000,100.0,200.0,"));
  EXPECT_THAT(rows[1], HasSubstr("home,voxel,0.5,0.02,true,2.000,100.0,100.0,"));
  EXPECT_THAT(rows[3], HasSubstr(",0.9,"));  // precision, shortest round-trip form
}

TEST(Comparison, JsonCarriesEveryMetricAndTheCurve) {
  const auto results = twoDepths();
  const auto j = nlohmann::json::parse(comparisonJson(results, 0.95));
  ASSERT_EQ(j["runs"].size(), 4u);
  EXPECT_EQ(j["runs"][1]["id"], "home_voxel_d0.50_v0.020_carve");
  EXPECT_DOUBLE_EQ(j["runs"][1]["metrics"]["precision"].get<double>(), 0.95);
  EXPECT_TRUE(j["runs"][0]["voxel_size_m"].is_null());
  EXPECT_EQ(j["runs"][3]["pr_curve"].size(), 2u);
  EXPECT_DOUBLE_EQ(j["target_precision"].get<double>(), 0.95);
}

TEST(Comparison, MarkdownTableAndTheThreeDAgainstTwoDLines) {
  const auto md = comparisonMarkdown(twoDepths(), 0.95);
  EXPECT_THAT(md, HasSubstr("## home"));
  EXPECT_THAT(md, HasSubstr("| polygon | 0.5 | 100 | 0.800 |"));
  EXPECT_THAT(md, HasSubstr("| voxel 2 cm | 0.7 | 100 | 0.900 |"));
  EXPECT_THAT(md, HasSubstr("at 0.7 m, voxel 2 cm against polygon: precision 0.900 vs 0.750"));
  EXPECT_THAT(md, HasSubstr("4.00× the time"));
}

TEST(Comparison, ChartsPerDepthAndAgainstDepth) {
  const auto charts = comparisonCharts(twoDepths());
  std::vector<std::string> names;
  for (const auto& [name, chart] : charts) {
    names.push_back(name);
    EXPECT_NO_THROW(chart.validate()) << name;
  }
  EXPECT_EQ(names, (std::vector<std::string>{
                       "pr_home_d0.50.png", "pr_home_d0.70.png", "precision_vs_depth_home.png",
                       "recall_vs_depth_home.png", "balanced_precision_vs_depth_home.png"}));
  const Chart& precision = charts[2].second;
  ASSERT_EQ(precision.series.size(), 2u);
  EXPECT_EQ(precision.series[1].label, "voxel 2 cm");
  EXPECT_EQ(precision.series[1].x, (std::vector<double>{0.5, 0.7}));
  EXPECT_EQ(precision.series[1].y, (std::vector<double>{0.95, 0.9}));
  // One depth: no charts against depth.
  const std::vector<RunResult> one = {result("polygon", 0.7, 0.8, 1.0)};
  EXPECT_EQ(comparisonCharts(one).size(), 1u);
}

}  // namespace
}  // namespace voxmatch::eval
