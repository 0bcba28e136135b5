#include "voxmatch/eval/plot.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgcodecs.hpp>

#include "test_util.hpp"
#include "voxmatch/core/error.hpp"

namespace voxmatch::eval {
namespace {

Chart twoCurves() {
  Chart c;
  c.title = "Precision-recall";
  c.x_label = "recall";
  c.y_label = "precision";
  c.series.push_back({"polygon", {0.0, 0.2, 0.4}, {1.0, 0.9, 0.7}, false});
  c.series.push_back({"voxel", {0.0, 0.25, 0.35}, {1.0, 0.97, 0.9}, true});
  return c;
}

bool hasColour(const cv::Mat& image, int r, int g, int b) {
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      const cv::Vec3b p = image.at<cv::Vec3b>(y, x);
      if (p[0] == b && p[1] == g && p[2] == r) return true;
    }
  }
  return false;
}

TEST(Chart, RendersAValidPngOfTheRequestedSizeWithEachSeriesColour) {
  Chart c = twoCurves();
  c.width_px = 640;
  c.height_px = 480;
  const auto png = renderChartPng(c);
  const cv::Mat image = cv::imdecode(png, cv::IMREAD_COLOR);
  ASSERT_FALSE(image.empty());
  EXPECT_EQ(image.cols, 640);
  EXPECT_EQ(image.rows, 480);
  EXPECT_TRUE(hasColour(image, 31, 119, 180));  // first palette colour: polygon
  EXPECT_TRUE(hasColour(image, 255, 127, 14));  // second: voxel
  EXPECT_TRUE(hasColour(image, 255, 255, 255));
}

TEST(Chart, IsDeterministic) {
  EXPECT_EQ(renderChartPng(twoCurves()), renderChartPng(twoCurves()));
}

TEST(Chart, WritesAtomicallyAndRefusesAMissingFolder) {
  test::TempDir dir;
  writeChartPng(dir / "pr.png", twoCurves());
  EXPECT_FALSE(cv::imread((dir / "pr.png").string()).empty());
  EXPECT_THROW(writeChartPng(dir / "missing" / "pr.png", twoCurves()), DataError);
}

TEST(Chart, ValidateRejectsBadCharts) {
  const auto rejects = [](auto change, const std::string& field) {
    Chart c = twoCurves();
    change(c);
    try {
      c.validate();
      ADD_FAILURE() << "accepted a bad " << field;
    } catch (const OptionError& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  rejects([](Chart& c) { c.series.clear(); }, "series");
  rejects([](Chart& c) { c.series[0].y.pop_back(); }, "series polygon");
  rejects([](Chart& c) { c.series[1].x[1] = std::nan(""); }, "series voxel");
  rejects([](Chart& c) { c.x_max = c.x_min; }, "x range");
  rejects([](Chart& c) { c.y_min = -INFINITY; }, "y range");
  rejects([](Chart& c) { c.width_px = 10; }, "size");
  rejects([](Chart& c) { c.series.resize(11, c.series[0]); }, "series");
  EXPECT_THROW((void)renderChartPng(Chart{}), OptionError);
}

TEST(Chart, PrSeriesTakesRecallAsXAndPrecisionAsY) {
  Evaluation e;
  e.pr_curve = {{0.9, 1.0, 0.1}, {0.5, 0.8, 0.3}};
  const Series s = prSeries(e, "voxel");
  EXPECT_EQ(s.label, "voxel");
  EXPECT_EQ(s.x, (std::vector<double>{0.1, 0.3}));
  EXPECT_EQ(s.y, (std::vector<double>{1.0, 0.8}));
}

TEST(Chart, PrChartFitsItsAxesToTheCurvesInTenths) {
  Evaluation a, b;
  a.pr_curve = {{0.9, 1.0, 0.05}, {0.5, 0.84, 0.31}};
  b.pr_curve = {{0.9, 0.97, 0.1}, {0.2, 0.78, 0.42}};
  const Chart c = prChart("PR", {prSeries(a, "polygon"), prSeries(b, "voxel")});
  EXPECT_EQ(c.title, "PR");
  EXPECT_EQ(c.x_label, "pair recall");
  EXPECT_EQ(c.y_label, "pair precision");
  ASSERT_EQ(c.series.size(), 2u);
  EXPECT_DOUBLE_EQ(c.x_min, 0.0);
  EXPECT_DOUBLE_EQ(c.x_max, 0.5);  // recall up to 0.42
  EXPECT_DOUBLE_EQ(c.y_min, 0.7);  // precision down to 0.78
  EXPECT_DOUBLE_EQ(c.y_max, 1.0);
  // Curves that stay high and short: the axes start from recall 0.1 and precision 0.9, and a
  // value on a tenth gets one more step of margin.
  Evaluation tight;
  tight.pr_curve = {{0.9, 1.0, 0.02}, {0.5, 0.99, 0.04}};
  const Chart t = prChart("PR", {prSeries(tight, "voxel")});
  EXPECT_DOUBLE_EQ(t.x_max, 0.2);
  EXPECT_DOUBLE_EQ(t.y_min, 0.8);
  EXPECT_NO_THROW(t.validate());
}

}  // namespace
}  // namespace voxmatch::eval
