#include "voxmatch/mining/frustum.hpp"

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <array>
#include <cmath>
#include <optional>
#include <random>
#include <set>

#include "voxmatch/core/transform.hpp"

namespace voxmatch::mining {
namespace {

Camera camera(bool distorted) {
  Camera c;
  c.width_px = 640;
  c.height_px = 480;
  c.K << 320, 0, 320, 0, 320, 240, 0, 0, 1;
  if (distorted) {
    c.distortion_model = DistortionModel::kPlumbBob;
    c.distortion = {-0.04, 0.008, 0, 0, 0};
  }
  return c;
}

// Camera at `eye`, heading `yaw` about +z, pitched down by `pitch` (camera z forward).
Eigen::Isometry3d pose(const Eigen::Vector3d& eye, double yaw, double pitch) {
  const Eigen::Matrix3d body = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                                Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()))
                                   .toRotationMatrix();
  Eigen::Matrix3d camera_axes;  // camera x = −body y, y = −body z, z = body x
  camera_axes << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  return makeRigid(Eigen::Quaterniond(body * camera_axes), eye);
}

struct Less {
  bool operator()(const VoxelIndex& a, const VoxelIndex& b) const {
    return std::tie(a.x(), a.y(), a.z()) < std::tie(b.x(), b.y(), b.z());
  }
};

TEST(Frustum, ColumnEnumerationEqualsBruteForce) {
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double sizes[4] = {0.01, 0.02, 0.05, 0.1};
  for (int trial = 0; trial < 60; ++trial) {
    FrustumBounds b;
    b.voxel_size_m = sizes[trial % 4];
    b.max_depth_m = 0.3 + 0.9 * u(rng);
    b.near_m = 0.02 + 0.1 * u(rng);
    b.floor_slab = trial % 3 != 0;
    b.floor_z_m = 0.01 * (u(rng) - 0.5);
    b.slab_height_m = 0.1 + 0.3 * u(rng);
    const Eigen::Vector3d eye(2 * u(rng) - 1, 2 * u(rng) - 1, 0.05 + 0.4 * u(rng));
    const Camera c = camera(trial % 2 == 0);
    const double x0 = 600 * u(rng), y0 = 440 * u(rng);
    const Box box{x0, y0, x0 + 5 + (635 - x0) * u(rng), y0 + 5 + (475 - y0) * u(rng)};
    Frustum f = makeFrustum(c, pose(eye, 6.28 * u(rng), -0.5 + 0.6 * u(rng)), box);
    // Every other trial also bounded by the floor contact (far side only, or both sides).
    if (trial % 2 == 1) {
      boundByFloorContact(f, b.floor_z_m, 0.05 + 0.3 * u(rng),
                          trial % 4 == 1 ? std::optional<double>(0.1 * u(rng)) : std::nullopt);
    }
    std::set<VoxelIndex, Less> enumerated;
    for (const auto& v : voxelsInFrustum(f, b)) {
      EXPECT_TRUE(enumerated.insert(v).second) << "voxel enumerated twice";
    }
    // Brute force over every voxel of the bounding box (z within ±3 m of the eye).
    std::set<VoxelIndex, Less> brute;
    const double s = b.voxel_size_m;
    const int r = static_cast<int>(std::ceil(b.max_depth_m / s)) + 1;
    const int ci = static_cast<int>(std::floor(eye.x() / s)),
              cj = static_cast<int>(std::floor(eye.y() / s));
    const int k0 = static_cast<int>(std::floor((b.floor_slab ? b.floor_z_m : eye.z() - 3) / s)) - 1;
    const int k1 = static_cast<int>(std::ceil(
                       (b.floor_slab ? b.floor_z_m + b.slab_height_m : eye.z() + 3) / s)) +
                   1;
    for (int i = ci - r; i <= ci + r; ++i) {
      for (int j = cj - r; j <= cj + r; ++j) {
        for (int k = k0; k <= k1; ++k) {
          const VoxelIndex v(i, j, k);
          if (insideBounded(f, b, voxelCenter(v, s))) brute.insert(v);
        }
      }
    }
    EXPECT_EQ(enumerated, brute) << "trial " << trial << ": " << enumerated.size() << " vs "
                                 << brute.size();
  }
}

// The footprint scan finds exactly the square scan's columns, in its order, on frusta of
// every kind: looking level, up, straight down, boxes from a hair to the whole image (and of
// zero width), eyes near and far from the origin, with and without the slab and the contact.
TEST(Frustum, FootprintScanFindsTheSquareScansColumns) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double sizes[4] = {0.01, 0.02, 0.05, 0.2};
  const double pitches[6] = {-1.5707963267948966, -1.2, -0.4, 0.0, 0.6, 1.5707963267948966};
  using Column = std::array<int, 4>;
  std::size_t columns = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    FrustumBounds b;
    b.voxel_size_m = sizes[trial % 4];
    b.max_depth_m = 0.2 + 2.0 * u(rng);
    b.near_m = trial % 5 == 0 ? 0.0 : 0.3 * u(rng) * b.max_depth_m;
    b.floor_slab = trial % 3 != 0;
    b.floor_z_m = 0.05 * (u(rng) - 0.5);
    b.slab_height_m = 0.05 + 0.5 * u(rng);
    const double far = trial % 7 == 0 ? 1000.0 : 2.0;
    const Eigen::Vector3d eye(far * (2 * u(rng) - 1), far * (2 * u(rng) - 1), -0.2 + 1.5 * u(rng));
    const Camera c = camera(trial % 2 == 0);
    const double x0 = 640 * u(rng), y0 = 480 * u(rng);
    const double w = trial % 11 == 0 ? 0.0 : (trial % 4 == 0 ? 0.01 : 640 - x0) * u(rng);
    const double h = trial % 13 == 0 ? 0.0 : (trial % 4 == 1 ? 0.01 : 480 - y0) * u(rng);
    const Box box{x0, y0, x0 + w, y0 + h};
    const double pitch = trial % 2 == 0 ? pitches[(trial / 2) % 6] : -1.6 + 3.2 * u(rng);
    Frustum f = makeFrustum(c, pose(eye, 6.28 * u(rng), pitch), box);
    if (trial % 3 == 1) {
      boundByFloorContact(f, b.floor_z_m, 0.02 + 0.5 * u(rng),
                          trial % 2 == 0 ? std::optional<double>(0.2 * u(rng)) : std::nullopt);
    }
    std::vector<Column> square, footprint;
    forEachColumnInFrustum<ColumnScan::kSquare>(f, b, [&](int i, int j, int k0, int k1) {
      square.push_back({i, j, k0, k1});
    });
    forEachColumnInFrustum<ColumnScan::kFootprint>(f, b, [&](int i, int j, int k0, int k1) {
      footprint.push_back({i, j, k0, k1});
    });
    ASSERT_EQ(footprint, square) << "trial " << trial;
    columns += square.size();
  }
  EXPECT_GT(columns, 100000u);  // the trials do reach into frusta
}

TEST(Frustum, PointsInsideProjectIntoTheBox) {
  const Camera c = camera(true);
  const Eigen::Isometry3d world_from_camera = pose({0, 0, 0.1}, 0.3, -0.1);
  const Box box{200, 250, 330, 400};
  const Frustum f = makeFrustum(c, world_from_camera, box);
  FrustumBounds b;
  b.floor_slab = false;
  b.max_depth_m = 2.0;
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-1.5, 1.5), h(-0.5, 0.5);
  int inside = 0;
  for (int n = 0; n < 5000; ++n) {
    const Eigen::Vector3d p(u(rng), u(rng), h(rng));
    const auto pixel = c.project(world_from_camera.inverse() * p);
    const double d = (p - world_from_camera.translation()).head<2>().norm();
    if (d < b.near_m || d > b.max_depth_m) continue;
    // Allow for the box being a straight-edged quad in undistorted coordinates.
    const bool in_box = pixel && pixel->x() > box.x_min + 2 && pixel->x() < box.x_max - 2 &&
                        pixel->y() > box.y_min + 2 && pixel->y() < box.y_max - 2;
    const bool out_box = !pixel || pixel->x() < box.x_min - 2 || pixel->x() > box.x_max + 2 ||
                         pixel->y() < box.y_min - 2 || pixel->y() > box.y_max + 2;
    if (in_box) {
      EXPECT_TRUE(insideBounded(f, b, p));
      ++inside;
    }
    if (out_box) {
      EXPECT_FALSE(insideBounded(f, b, p));
    }
  }
  EXPECT_GT(inside, 20);
}

TEST(Frustum, FloorContactBoundsByHand) {
  // A pinhole camera 8 cm up looking along +x. The bottom edge at row 240 + 320·0.08/0.5 meets
  // the floor 0.5 m ahead; the box spans columns 320 ± 32 (±0.05 m at 0.5 m).
  const Eigen::Isometry3d world_from_camera = pose({0, 0, 0.08}, 0, 0);
  const double bottom = 240 + 320 * 0.08 / 0.5;
  Frustum f = makeFrustum(camera(false), world_from_camera, Box{288, 200, 352, bottom});
  EXPECT_TRUE(std::isinf(f.contact_limit));
  boundByFloorContact(f, 0.0, 0.2, 0.03);
  EXPECT_NEAR(f.contact_normal.x(), 1.0, 1e-12);
  EXPECT_NEAR(f.contact_normal.y(), 0.0, 1e-12);
  EXPECT_NEAR(f.contact_limit, 0.7, 1e-12);
  EXPECT_NEAR(f.contact_near_limit, 0.47, 1e-12);
  FrustumBounds b;
  b.max_depth_m = 2.0;
  EXPECT_TRUE(insideBounded(f, b, {0.5, 0.0, 0.01}));
  EXPECT_TRUE(insideBounded(f, b, {0.69, 0.0, 0.01}));
  EXPECT_FALSE(insideBounded(f, b, {0.71, 0.0, 0.01}));  // beyond contact + 0.2
  EXPECT_FALSE(insideBounded(f, b, {0.46, 0.0, 0.05}));  // nearer than contact − 0.03
  // Without a near margin only the far side is bounded.
  Frustum far_only = makeFrustum(camera(false), world_from_camera, Box{288, 200, 352, bottom});
  boundByFloorContact(far_only, 0.0, 0.2);
  EXPECT_TRUE(std::isinf(far_only.contact_near_limit));
  EXPECT_TRUE(insideBounded(far_only, b, {0.3, 0.0, 0.05}));
  // A box whose bottom edge is above the horizon has no contact: unbounded.
  Frustum high = makeFrustum(camera(false), world_from_camera, Box{288, 100, 352, 200});
  boundByFloorContact(high, 0.0, 0.2, 0.03);
  EXPECT_TRUE(std::isinf(high.contact_limit));
}

TEST(Frustum, HeightAtFloorContactByHand) {
  // The camera of FloorContactBoundsByHand: the bottom edge meets the floor 0.5 m ahead. A top
  // edge 320·0.03/0.5 px below the principal row descends 3 cm over those 0.5 m: 5 cm up there.
  const Eigen::Isometry3d world_from_camera = pose({0, 0, 0.08}, 0, 0);
  const double bottom = 240 + 320 * 0.08 / 0.5;
  const double top = 240 + 320 * 0.03 / 0.5;
  const Frustum f = makeFrustum(camera(false), world_from_camera, Box{288, top, 352, bottom});
  const std::optional<double> h = heightAtFloorContact(f, 0.0);
  ASSERT_TRUE(h.has_value());
  EXPECT_NEAR(*h, 0.05, 1e-12);
  // A top edge above the principal row: 0.08 + 0.5 · 40 / 320 = 0.1425 m; a floor 2 cm lower
  // moves the contact to 0.625 m and adds those 2 cm to every height.
  const Frustum tall = makeFrustum(camera(false), world_from_camera, Box{288, 200, 352, bottom});
  EXPECT_NEAR(*heightAtFloorContact(tall, 0.0), 0.1425, 1e-12);
  EXPECT_NEAR(*heightAtFloorContact(tall, -0.02), 0.02 + 0.08 + 0.625 * 40 / 320, 1e-12);
  // The same box seen from elsewhere, turned: the height does not depend on the pose.
  const Frustum turned =
      makeFrustum(camera(false), pose({3, -2, 0.08}, 1.1, 0), Box{288, 200, 352, bottom});
  EXPECT_NEAR(*heightAtFloorContact(turned, 0.0), 0.1425, 1e-12);
  // No contact, no height: a bottom edge above the horizon, an eye below the floor.
  const Frustum high = makeFrustum(camera(false), world_from_camera, Box{288, 100, 352, 200});
  EXPECT_FALSE(heightAtFloorContact(high, 0.0).has_value());
  EXPECT_FALSE(heightAtFloorContact(f, 0.1).has_value());
}

TEST(Frustum, FootprintCentreAtFloorContactByHand) {
  // The camera of FloorContactBoundsByHand: the bottom edge meets the floor 0.5 m ahead, and
  // columns 288 and 352 are 32 px either side of the principal point: the contact line runs
  // from (0.5, −0.05) to (0.5, 0.05), 10 cm wide, so the place is 5 cm beyond its middle.
  const Eigen::Isometry3d world_from_camera = pose({0, 0, 0.08}, 0, 0);
  const double bottom = 240 + 320 * 0.08 / 0.5;
  const Frustum f = makeFrustum(camera(false), world_from_camera, Box{288, 200, 352, bottom});
  const std::optional<Eigen::Vector2d> place = footprintCentreAtFloorContact(f, 0.0);
  ASSERT_TRUE(place.has_value());
  EXPECT_NEAR(place->x(), 0.55, 1e-12);
  EXPECT_NEAR(place->y(), 0.0, 1e-12);
  // A box off the axis: the contact line from column 320 to 384 spans 10 cm on one side of the
  // axis, its middle 0.5 m ahead and 5 cm aside; the place is 5 cm farther along that bearing.
  const Frustum aside = makeFrustum(camera(false), world_from_camera, Box{320, 200, 384, bottom});
  const Eigen::Vector2d middle(0.5, -0.05);
  const Eigen::Vector2d expected = middle + middle.normalized() * 0.05;
  const Eigen::Vector2d got = *footprintCentreAtFloorContact(aside, 0.0);
  EXPECT_NEAR(got.x(), expected.x(), 1e-12);
  EXPECT_NEAR(got.y(), expected.y(), 1e-12);
  // The same box seen from elsewhere, turned: the place moves with the camera.
  const Eigen::Isometry3d turned_pose = pose({3, -2, 0.08}, 1.1, 0);
  const Frustum turned = makeFrustum(camera(false), turned_pose, Box{288, 200, 352, bottom});
  const Eigen::Vector2d turned_place =
      Eigen::Vector2d(3, -2) + Eigen::Rotation2Dd(1.1) * Eigen::Vector2d(0.55, 0.0);
  EXPECT_NEAR((*footprintCentreAtFloorContact(turned, 0.0) - turned_place).norm(), 0.0, 1e-12);
  // No contact, no place: a bottom edge above the horizon, an eye below the floor.
  const Frustum high = makeFrustum(camera(false), world_from_camera, Box{288, 100, 352, 200});
  EXPECT_FALSE(footprintCentreAtFloorContact(high, 0.0).has_value());
  EXPECT_FALSE(footprintCentreAtFloorContact(f, 0.1).has_value());
}

TEST(Frustum, VoxelsAreOctoMapCells) {
  octomap::OcTree tree(0.02);
  for (const VoxelIndex& v :
       {VoxelIndex(0, 0, 0), VoxelIndex(-1, 5, 3), VoxelIndex(123, -77, -2)}) {
    const Eigen::Vector3d c = voxelCenter(v, 0.02);
    const octomap::OcTreeKey key = tree.coordToKey(octomap::point3d(
        static_cast<float>(c.x()), static_cast<float>(c.y()), static_cast<float>(c.z())));
    EXPECT_EQ(static_cast<int>(key[0]), v.x() + 32768);
    EXPECT_EQ(static_cast<int>(key[1]), v.y() + 32768);
    EXPECT_EQ(static_cast<int>(key[2]), v.z() + 32768);
    const octomap::point3d back = tree.keyToCoord(key);
    EXPECT_NEAR(back.x(), c.x(), 1e-6);
    EXPECT_NEAR(back.z(), c.z(), 1e-6);
  }
}

TEST(Frustum, SlabBoundsHeights) {
  const Frustum f = makeFrustum(camera(false), pose({0, 0, 0.08}, 0, 0), Box{100, 100, 540, 470});
  FrustumBounds on;
  FrustumBounds off = on;
  off.floor_slab = false;
  const auto with = voxelsInFrustum(f, on);
  const auto without = voxelsInFrustum(f, off);
  EXPECT_GT(without.size(), with.size());
  for (const auto& v : with) {
    const double z = voxelCenter(v, on.voxel_size_m).z();
    EXPECT_GE(z, on.floor_z_m);
    EXPECT_LE(z, on.floor_z_m + on.slab_height_m);
  }
  const bool below_floor = std::any_of(without.begin(), without.end(), [&](const VoxelIndex& v) {
    return voxelCenter(v, 0.02).z() < 0;
  });
  EXPECT_TRUE(below_floor);
}

}  // namespace
}  // namespace voxmatch::mining
