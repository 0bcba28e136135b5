#include "voxmatch/core/camera.hpp"

#include <gtest/gtest.h>

#include "test_util.hpp"

#include <opencv2/calib3d.hpp>
#include <random>

namespace voxmatch {
namespace {

Camera pinhole() { return test::pinholeCamera(500); }

Camera distorted() {
  Camera c = pinhole();
  c.distortion_model = DistortionModel::kPlumbBob;
  c.distortion = {-0.28, 0.07, 0.0008, -0.0005, 0.01};
  return c;
}

// The plumb_bob model written out by hand (Brown–Conrady, as in OpenCV's documentation).
Eigen::Vector2d handDistort(const Camera& c, const Eigen::Vector3d& p) {
  const double x = p.x() / p.z();
  const double y = p.y() / p.z();
  const auto& [k1, k2, p1, p2, k3] = c.distortion;
  const double r2 = x * x + y * y;
  const double radial = 1 + k1 * r2 + k2 * r2 * r2 + k3 * r2 * r2 * r2;
  const double xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x);
  const double yd = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
  return {c.K(0, 0) * xd + c.K(0, 2), c.K(1, 1) * yd + c.K(1, 2)};
}

TEST(Camera, ProjectsPinholeByHand) {
  const auto pixel = pinhole().project(Eigen::Vector3d(1.0, 0.5, 5.0));
  ASSERT_TRUE(pixel);
  EXPECT_DOUBLE_EQ(pixel->x(), 420.0);
  EXPECT_DOUBLE_EQ(pixel->y(), 290.0);
}

TEST(Camera, PointsBehindOrOnThePlaneDoNotProject) {
  EXPECT_FALSE(pinhole().project(Eigen::Vector3d(0, 0, -1)));
  EXPECT_FALSE(pinhole().project(Eigen::Vector3d(1, 1, 0)));
  EXPECT_FALSE(distorted().project(Eigen::Vector3d(0, 0, -2)));
}

TEST(Camera, DistortionMatchesTheModelWrittenByHand) {
  const Camera c = distorted();
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(0.3, -0.2, 1.0), Eigen::Vector3d(-0.5, 0.4, 2.0),
                                   Eigen::Vector3d(0.0, 0.0, 3.0)}) {
    const auto pixel = c.project(p);
    ASSERT_TRUE(pixel);
    EXPECT_NEAR((*pixel - handDistort(c, p)).norm(), 0.0, 1e-9);
  }
}

TEST(Camera, ProjectionAgreesWithOpenCv) {
  const Camera c = distorted();
  const std::vector<cv::Point3d> points = {{0.3, -0.2, 1.0}, {-0.7, 0.5, 1.2}, {0.05, 0.6, 2.5}};
  std::vector<cv::Point2d> expected;
  cv::Mat k(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r) {
    for (int col = 0; col < 3; ++col) k.at<double>(r, col) = c.K(r, col);
  }
  cv::projectPoints(points, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), k,
                    std::vector<double>(c.distortion.begin(), c.distortion.end()), expected);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto pixel = c.project(Eigen::Vector3d(points[i].x, points[i].y, points[i].z));
    ASSERT_TRUE(pixel);
    EXPECT_NEAR(pixel->x(), expected[i].x, 1e-9);
    EXPECT_NEAR(pixel->y(), expected[i].y, 1e-9);
  }
}

TEST(Camera, BatchProjectionEqualsSingle) {
  const Camera c = distorted();
  const std::vector<Eigen::Vector3d> points = {{0.1, 0.2, 1.0}, {0, 0, -1}, {-0.3, 0.1, 2.0}};
  const auto batch = c.project(points);
  ASSERT_EQ(batch.size(), 3u);
  EXPECT_FALSE(batch[1]);
  for (std::size_t i : {0u, 2u}) {
    ASSERT_TRUE(batch[i]);
    EXPECT_NEAR((*batch[i] - *c.project(points[i])).norm(), 0.0, 1e-12);
  }
}

TEST(Camera, UnprojectIsTheInverseOfProject) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(20.0, 620.0);
  std::uniform_real_distribution<double> v(20.0, 460.0);
  for (const Camera& c : {pinhole(), distorted()}) {
    for (int i = 0; i < 200; ++i) {
      const Eigen::Vector2d pixel(u(rng), v(rng));
      const Eigen::Vector3d ray = c.unproject(pixel);
      EXPECT_NEAR(ray.norm(), 1.0, 1e-12);
      EXPECT_GT(ray.z(), 0.0);
      const auto back = c.project(3.0 * ray);
      ASSERT_TRUE(back);
      EXPECT_LT((*back - pixel).norm(), 1e-6) << pixel.transpose();
    }
  }
}

TEST(Camera, UndistortRecoversThePinholePixel) {
  const Camera c = distorted();
  const Eigen::Vector3d p(0.4, -0.3, 1.5);
  const Eigen::Vector2d ideal = *pinhole().project(p);
  EXPECT_LT((c.undistort(*c.project(p)) - ideal).norm(), 1e-6);
  EXPECT_EQ(pinhole().undistort(ideal), ideal);
}

// Undistortion is OpenCV's iteration to convergence, to the bit: random cameras with mild and
// with strong distortion (where the iteration is slow, or stops on the fold-over guard), and
// pixels over and beyond the image.
TEST(Camera, UndistortIsOpenCvsIterationBitForBit) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const cv::TermCriteria criteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-14);
  int compared = 0;
  for (int trial = 0; trial < 40; ++trial) {
    Camera c = pinhole();
    c.K(0, 0) = 300 + 700 * unit(rng);
    c.K(1, 1) = 300 + 700 * unit(rng);
    c.K(0, 2) = 200 + 400 * unit(rng);
    c.K(1, 2) = 150 + 300 * unit(rng);
    const double strength = trial < 20 ? 0.1 : 0.8;
    c.distortion_model = DistortionModel::kPlumbBob;
    c.distortion = {strength * (unit(rng) - 0.5), strength * (unit(rng) - 0.5),
                    0.02 * (unit(rng) - 0.5), 0.02 * (unit(rng) - 0.5),
                    strength * (unit(rng) - 0.5)};
    cv::Mat k(3, 3, CV_64F);
    for (int r = 0; r < 3; ++r) {
      for (int col = 0; col < 3; ++col) k.at<double>(r, col) = c.K(r, col);
    }
    std::vector<cv::Point2d> pixels;
    std::vector<Eigen::Vector2d> ours;
    for (int i = 0; i < 250; ++i) {
      const double x = (1.4 * unit(rng) - 0.2) * 2 * c.K(0, 2);
      const double y = (1.4 * unit(rng) - 0.2) * 2 * c.K(1, 2);
      pixels.emplace_back(x, y);
      ours.emplace_back(x, y);
    }
    std::vector<cv::Point2d> expected;
    cv::undistortPoints(pixels, expected, k,
                        std::vector<double>(c.distortion.begin(), c.distortion.end()),
                        cv::noArray(), k, criteria);
    const std::vector<Eigen::Vector2d> batch = c.undistort(ours);
    for (std::size_t i = 0; i < pixels.size(); ++i) {
      const Eigen::Vector2d single = c.undistort(ours[i]);
      ASSERT_EQ(single.x(), expected[i].x) << "trial " << trial << " pixel " << ours[i].transpose();
      ASSERT_EQ(single.y(), expected[i].y) << "trial " << trial << " pixel " << ours[i].transpose();
      ASSERT_EQ(batch[i], single);
      ++compared;
    }
  }
  EXPECT_EQ(compared, 40 * 250);
}

TEST(Camera, PrincipalPointUnprojectsToTheOpticalAxis) {
  const Eigen::Vector3d ray = distorted().unproject(Eigen::Vector2d(320, 240));
  EXPECT_NEAR((ray - Eigen::Vector3d::UnitZ()).norm(), 0.0, 1e-12);
}

TEST(Camera, ContainsTheImageArea) {
  const Camera c = pinhole();
  EXPECT_TRUE(c.contains({0, 0}));
  EXPECT_TRUE(c.contains({640, 480}));
  EXPECT_FALSE(c.contains({-0.1, 10}));
  EXPECT_FALSE(c.contains({10, 480.5}));
}

TEST(Camera, ValidateAcceptsAGoodCamera) {
  EXPECT_NO_THROW(pinhole().validate());
  EXPECT_NO_THROW(distorted().validate());
}

TEST(Camera, ValidateRejectsInvalidCameras) {
  const auto rejects = [](Camera c, const std::string& what) {
    try {
      c.validate();
      ADD_FAILURE() << "accepted: " << what;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  Camera c = pinhole();
  c.width_px = 0;
  rejects(c, "image size");
  c = pinhole();
  c.K(1, 1) = -500;
  rejects(c, "focal lengths");
  c = pinhole();
  c.K(2, 2) = 2;
  rejects(c, "not of the form");
  c = pinhole();
  c.K(1, 0) = 0.1;
  rejects(c, "not of the form");
  c = pinhole();
  c.K(0, 1) = 0.1;
  rejects(c, "skew is not supported");
  c = pinhole();
  c.K(0, 2) = 900;
  rejects(c, "principal point");
  c = pinhole();
  c.K(0, 0) = std::numeric_limits<double>::quiet_NaN();
  rejects(c, "non-finite");
  c = pinhole();
  c.distortion[0] = 0.1;
  rejects(c, "none with non-zero");
  c = distorted();
  c.distortion[3] = std::numeric_limits<double>::infinity();
  rejects(c, "not finite");
  c = pinhole();
  c.body_from_camera.linear() *= 2.0;
  rejects(c, "rotation");
}

TEST(Camera, DistortionModelNamesRoundTrip) {
  for (const auto model : {DistortionModel::kNone, DistortionModel::kPlumbBob}) {
    EXPECT_EQ(parseDistortionModel(toString(model)), model);
  }
  EXPECT_EQ(parseDistortionModel("radtan"), DistortionModel::kPlumbBob);
  EXPECT_FALSE(parseDistortionModel("equidistant"));
}

}  // namespace
}  // namespace voxmatch
