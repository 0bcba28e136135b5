#include "voxmatch/mining/polygon_miner.hpp"
#include "voxmatch/mining/detail/floor_polygon.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "voxmatch/core/error.hpp"
#include "voxmatch/core/transform.hpp"

namespace voxmatch::mining {
namespace {

constexpr double kF = 400.0, kCx = 320.0, kCy = 240.0;

Camera pinhole() {
  Camera c;
  c.width_px = 640;
  c.height_px = 480;
  c.K << kF, 0, kCx, 0, kF, kCy, 0, 0, 1;
  return c;
}

// A camera at height h above the origin, looking along world +x, pitched down by θ:
// z_c = (cos θ, 0, −sin θ), x_c = (0, −1, 0), y_c = z_c × x_c = (−sin θ, 0, −cos θ).
Eigen::Isometry3d pitchedDown(double h, double theta) {
  Eigen::Matrix3d r;
  r.col(0) = Eigen::Vector3d(0, -1, 0);
  r.col(1) = Eigen::Vector3d(-std::sin(theta), 0, -std::cos(theta));
  r.col(2) = Eigen::Vector3d(std::cos(theta), 0, -std::sin(theta));
  Eigen::Isometry3d world_from_camera = Eigen::Isometry3d::Identity();
  world_from_camera.linear() = r;
  world_from_camera.translation() = Eigen::Vector3d(0, 0, h);
  return world_from_camera;
}

// The floor point of pixel (u, v) written out by hand: the ray
// d = x_n x_c + y_n y_c + z_c meets z = 0 at t = h / (y_n cos θ + sin θ).
Eigen::Vector2d handFloorPoint(double u, double v, double h, double theta) {
  const double xn = (u - kCx) / kF;
  const double yn = (v - kCy) / kF;
  const double t = h / (yn * std::cos(theta) + std::sin(theta));
  return {t * (std::cos(theta) - yn * std::sin(theta)), -t * xn};
}

std::vector<Eigen::Vector2d> vertices(const FloorPolygon& p) {
  std::vector<Eigen::Vector2d> out;
  for (std::size_t i = 0; i + 1 < p.outer().size(); ++i)
    out.emplace_back(p.outer()[i].x(), p.outer()[i].y());
  return out;
}

PolygonMinerOptions deep(double depth) {
  PolygonMinerOptions o;
  o.max_depth_m = depth;
  return o;
}

TEST(FloorPolygon, InversePerspectiveMappingMatchesTheHandComputedQuadrilateral) {
  const double h = 0.1, theta = 20.0 * M_PI / 180.0;
  const Box box{200, 300, 360, 420};  // below the horizon (v > cy − f tan θ)
  const auto polygon = floorPolygon(pinhole(), pitchedDown(h, theta), box, deep(10.0));
  ASSERT_TRUE(polygon);
  const auto v = vertices(*polygon);
  ASSERT_EQ(v.size(), 4u);
  const Eigen::Vector2d expected[4] = {
      handFloorPoint(200, 300, h, theta), handFloorPoint(360, 300, h, theta),
      handFloorPoint(360, 420, h, theta), handFloorPoint(200, 420, h, theta)};
  for (const auto& e : expected) {
    double best = 1e9;
    for (const auto& p : v) best = std::min(best, (p - e).norm());
    EXPECT_LT(best, 1e-9) << e.transpose();
  }
  // The same through the paper's homography: x_f ∝ (P M)⁻¹ x_i, P = K [R|t], M: floor → world.
  const Eigen::Isometry3d camera_from_world = pitchedDown(h, theta).inverse();
  Eigen::Matrix<double, 3, 4> p = pinhole().K * camera_from_world.matrix().topRows<3>();
  Eigen::Matrix<double, 4, 3> m = Eigen::Matrix<double, 4, 3>::Zero();
  m(0, 0) = 1;
  m(1, 1) = 1;
  m(3, 2) = 1;  // floor at z = 0
  const Eigen::Matrix3d h_inverse = (p * m).inverse();
  const Eigen::Vector3d x = h_inverse * Eigen::Vector3d(360, 420, 1);
  EXPECT_LT((x.head<2>() / x.z() - expected[2]).norm(), 1e-9);
  EXPECT_NEAR(bg::area(*polygon), std::abs(bg::area(*polygon)), 0.0);
  EXPECT_GT(bg::area(*polygon), 0.0);  // counter-clockwise
}

TEST(FloorPolygon, BoxesAcrossTheHorizonAreClippedToTheMaxDepth) {
  const double h = 0.1, theta = 5.0 * M_PI / 180.0;
  // The horizon is at v = cy − f tan θ ≈ 205; this box spans it.
  const Box box{250, 100, 390, 300};
  const auto polygon = floorPolygon(pinhole(), pitchedDown(h, theta), box, deep(0.7));
  ASSERT_TRUE(polygon);
  double farthest = 0.0;
  for (const auto& p : vertices(*polygon)) farthest = std::max(farthest, p.norm());
  EXPECT_LE(farthest, 0.7 + 1e-9);
  EXPECT_GT(farthest, 0.69);  // it reaches the circle
  // The near edge is the bottom edge's floor line, unchanged by clipping.
  const Eigen::Vector2d near_left = handFloorPoint(250, 300, h, theta);
  double best = 1e9;
  for (const auto& p : vertices(*polygon)) best = std::min(best, (p - near_left).norm());
  EXPECT_LT(best, 1e-9);
}

TEST(FloorPolygon, NothingBeyondTheMaxDepthOrAboveTheHorizon) {
  const double h = 0.1, theta = 5.0 * M_PI / 180.0;
  // Bottom edge at v = 230 maps to 0.1 / (−10/400 cos θ + sin θ) ≈ 1.6 m: beyond 0.7 m.
  EXPECT_NEAR(handFloorPoint(320, 230, h, theta).x(), 1.6, 0.1);
  EXPECT_FALSE(floorPolygon(pinhole(), pitchedDown(h, theta), Box{300, 150, 340, 230}, deep(0.7)));
  // Entirely above the horizon.
  EXPECT_FALSE(floorPolygon(pinhole(), pitchedDown(h, theta), Box{300, 50, 340, 150}, deep(50.0)));
  // A camera on or below the floor sees no floor polygon.
  EXPECT_FALSE(
      floorPolygon(pinhole(), pitchedDown(0.0, theta), Box{300, 300, 340, 400}, deep(0.7)));
}

TEST(FloorPolygon, FloorHeightIsAnOption) {
  const double theta = 20.0 * M_PI / 180.0;
  PolygonMinerOptions raised = deep(10.0);
  raised.floor_z_m = 0.5;
  // A camera 0.6 m up over a floor at 0.5 m sees what one 0.1 m up over z = 0 sees, shifted.
  Eigen::Isometry3d high = pitchedDown(0.6, theta);
  const auto a = floorPolygon(pinhole(), high, Box{200, 300, 360, 420}, raised);
  const auto b =
      floorPolygon(pinhole(), pitchedDown(0.1, theta), Box{200, 300, 360, 420}, deep(10.0));
  ASSERT_TRUE(a && b);
  EXPECT_NEAR(bg::area(*a), bg::area(*b), 1e-12);
}

FloorPolygon square(double x, double y, double side, double yaw) {
  FloorPolygon p;
  const double c = std::cos(yaw), s = std::sin(yaw);
  const double corners[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
  for (int i = 0; i <= 4; ++i) {
    const auto& k = corners[i % 4];
    const double dx = 0.5 * side * k[0], dy = 0.5 * side * k[1];
    bg::append(p.outer(), FloorPoint(x + c * dx - s * dy, y + s * dx + c * dy));
  }
  return p;
}

TEST(CandidatePairs, RTreeFindsEveryOverlapThatBruteForceFinds) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> pos(0.0, 5.0), side(0.05, 0.6), yaw(0.0, M_PI);
  std::uniform_int_distribution<int> frame(0, 40);
  std::vector<FloorPolygon> polygons;
  std::vector<std::size_t> frames;
  for (int i = 0; i < 400; ++i) {
    polygons.push_back(square(pos(rng), pos(rng), side(rng), yaw(rng)));
    frames.push_back(static_cast<std::size_t>(frame(rng)));
  }
  for (const int gap : {0, 3}) {
    const auto candidates = candidatePairs(polygons, frames, gap);
    std::vector<std::pair<std::size_t, std::size_t>> from_tree, brute;
    for (const auto& [i, j] : candidates) {
      if (overlap(polygons[i], polygons[j]).intersection_m2 > 0.0) from_tree.emplace_back(i, j);
    }
    for (std::size_t i = 0; i < polygons.size(); ++i) {
      for (std::size_t j = i + 1; j < polygons.size(); ++j) {
        const std::size_t df =
            frames[i] > frames[j] ? frames[i] - frames[j] : frames[j] - frames[i];
        if (df < static_cast<std::size_t>(std::max(1, gap))) continue;
        if (overlap(polygons[i], polygons[j]).intersection_m2 > 0.0) brute.emplace_back(i, j);
      }
    }
    EXPECT_FALSE(brute.empty());
    EXPECT_EQ(from_tree, brute) << "gap " << gap;
    EXPECT_LT(candidates.size(),
              polygons.size() * (polygons.size() - 1) / 20);  // far from all pairs
  }
}

TEST(Overlap, AreaAndIouByHand) {
  // Two unit squares shifted by half a side: intersection 0.5, union 1.5.
  const Overlap o = overlap(square(0, 0, 1, 0), square(0.5, 0, 1, 0));
  EXPECT_NEAR(o.intersection_m2, 0.5, 1e-12);
  EXPECT_NEAR(o.iou, 1.0 / 3.0, 1e-12);
  EXPECT_NEAR(overlap(square(0, 0, 1, 0), square(3, 0, 1, 0)).iou, 0.0, 0.0);
  EXPECT_NEAR(overlap(square(0, 0, 1, 0.3), square(0, 0, 1, 0.3)).iou, 1.0, 1e-12);
}

// Two frames 2 cm apart both looking at the same floor area pair up; a third detection in
// the first frame does not pair with its own frame.
Episode twoViews() {
  Camera c = pinhole();
  c.body_from_camera = pitchedDown(0.1, 20.0 * M_PI / 180.0);
  std::vector<Frame> frames(3);
  for (int i = 0; i < 3; ++i) {
    frames[static_cast<std::size_t>(i)].id = FrameId(i);
    frames[static_cast<std::size_t>(i)].timestamp_s = i;
    frames[static_cast<std::size_t>(i)].world_from_body.translation() =
        Eigen::Vector3d(0.02 * i, 0, 0);
  }
  std::vector<Detection> dets;
  const auto add = [&](std::int64_t id, std::int64_t frame, Box b) {
    Detection d;
    d.id = DetectionId(id);
    d.frame_id = FrameId(frame);
    d.box_px = b;
    d.label = "sock";
    dets.push_back(d);
  };
  add(0, 0, {280, 330, 360, 400});
  add(1, 0, {290, 340, 370, 410});  // same frame as 0
  add(2, 1, {280, 340, 360, 420});
  add(3, 2, {20, 300, 60, 330});  // far to the side: no overlap
  return Episode("e", c, frames, dets);
}

TEST(PolygonMiner, PairsOverlappingBoxesOfDifferentFrames) {
  const auto pairs = PolygonMiner({}).mineEpisode(twoViews());
  ASSERT_FALSE(pairs.empty());
  for (const Pair& p : pairs) {
    EXPECT_NE(p.anchor_frame, p.positive_frame);
    EXPECT_GT(p.score, 0.0);
    EXPECT_LE(p.score, 1.0);
    EXPECT_GT(p.extra, 0.0);
    EXPECT_NE(p.anchor, DetectionId(3));
    EXPECT_NE(p.positive, DetectionId(3));
  }
  const bool zero_two = std::any_of(pairs.begin(), pairs.end(), [](const Pair& p) {
    return p.anchor == DetectionId(0) && p.positive == DetectionId(2);
  });
  EXPECT_TRUE(zero_two);
}

TEST(PolygonMiner, MinIouAndFrameGapFilter) {
  PolygonMinerOptions strict;
  strict.min_iou = 0.999;
  EXPECT_TRUE(PolygonMiner(strict).mineEpisode(twoViews()).empty());
  PolygonMinerOptions gap;
  gap.min_frame_gap = 2;  // frames 0 and 1 are too close
  for (const Pair& p : PolygonMiner(gap).mineEpisode(twoViews())) {
    EXPECT_GE(std::abs(p.anchor_frame.value() - p.positive_frame.value()), 2);
  }
}

TEST(PolygonMiner, FloorBelowBodyFollowsEachFrameOnASlope) {
  const Episode e = twoViews();
  const auto level = PolygonMiner({}).mineEpisode(e);
  ASSERT_FALSE(level.empty());
  // Each frame on its own piece of road: frame i raised by 0.4 i m.
  std::vector<Frame> frames = e.frames();
  for (std::size_t i = 0; i < frames.size(); ++i) {
    frames[i].world_from_body.translation().z() += 0.4 * static_cast<double>(i);
  }
  const Episode slope("e", e.camera(), frames, e.detections());
  PolygonMinerOptions o;
  o.floor_below_body = true;
  const auto followed = PolygonMiner(o).mineEpisode(slope);
  ASSERT_EQ(followed.size(), level.size());
  for (std::size_t i = 0; i < level.size(); ++i) {
    EXPECT_EQ(followed[i].anchor, level[i].anchor);
    EXPECT_EQ(followed[i].positive, level[i].positive);
    EXPECT_NEAR(followed[i].score, level[i].score, 1e-12);
  }
  // Against the world floor the raised frames see a different floor: the pairs change.
  const auto world_floor = PolygonMiner({}).mineEpisode(slope);
  EXPECT_TRUE(world_floor.size() != level.size() ||
              std::abs(world_floor.front().score - level.front().score) > 1e-6);
}

TEST(PolygonMinerOptions, ValidateNamesTheField) {
  PolygonMinerOptions o;
  o.max_depth_m = 0;
  EXPECT_THROW(o.validate(), OptionError);
  o = PolygonMinerOptions();
  o.min_iou = 1.5;
  EXPECT_THROW(o.validate(), OptionError);
  o = PolygonMinerOptions();
  o.min_frame_gap = -1;
  EXPECT_THROW(PolygonMiner{o}, OptionError);
  o = PolygonMinerOptions();
  o.floor_z_m = std::nan("");
  EXPECT_THROW(o.validate(), OptionError);
}

}  // namespace
}  // namespace voxmatch::mining
