#include "voxmatch/sim/birds_eye.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

namespace voxmatch::sim {
namespace {

cv::Mat decode(const std::vector<std::uint8_t>& png) { return cv::imdecode(png, cv::IMREAD_COLOR); }

TEST(BirdsEye, MapsTheFloorNorthUpWithMarginsAndALegend) {
  // 4 m × 2 m at 10 px/m, 5 px margins, 20 px of legend, at least 10 px tall.
  const Eigen::AlignedBox2d extent(Eigen::Vector2d(-1, 1), Eigen::Vector2d(3, 3));
  BirdsEye canvas(extent, 10.0, 5, 20, 10, {235, 235, 235});
  EXPECT_EQ(canvas.px({-1, 3}), Eigen::Vector2i(5, 5));   // north-west corner
  EXPECT_EQ(canvas.px({3, 1}), Eigen::Vector2i(45, 25));  // south-east corner
  EXPECT_EQ(canvas.px({1, 2}), Eigen::Vector2i(25, 15));  // centre
  EXPECT_EQ(canvas.legendX(), 5 + 40 + 5 + 10);
  const cv::Mat image = decode(canvas.png());
  EXPECT_EQ(image.cols, 40 + 2 * 5 + 20);
  EXPECT_EQ(image.rows, 20 + 2 * 5);
  EXPECT_EQ(image.at<cv::Vec3b>(0, 0), cv::Vec3b(235, 235, 235));
  // A short extent is padded to the minimum height.
  BirdsEye tall(extent, 1.0, 0, 0, 50, {0, 0, 0});
  EXPECT_EQ(decode(tall.png()).rows, 50);
}

TEST(BirdsEye, DrawsInTheGivenBgrColours) {
  const Eigen::AlignedBox2d extent(Eigen::Vector2d(0, 0), Eigen::Vector2d(2, 2));
  BirdsEye canvas(extent, 10.0, 0, 0, 0, {255, 255, 255});
  canvas.rectangle({2, 2}, {5, 5}, {10, 20, 30}, -1);
  canvas.lineInPixels({0, 15}, {19, 15}, {1, 2, 3}, 1);
  const cv::Mat image = decode(canvas.png());
  EXPECT_EQ(image.at<cv::Vec3b>(3, 3), cv::Vec3b(10, 20, 30));
  EXPECT_EQ(image.at<cv::Vec3b>(15, 10), cv::Vec3b(1, 2, 3));
  EXPECT_EQ(image.at<cv::Vec3b>(10, 10), cv::Vec3b(255, 255, 255));
}

}  // namespace
}  // namespace voxmatch::sim
