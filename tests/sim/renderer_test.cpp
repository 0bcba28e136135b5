#include "voxmatch/sim/renderer.hpp"

#include <cmath>

#include "test_util.hpp"
#include "voxmatch/core/transform.hpp"
#include "voxmatch/io/crops.hpp"

namespace voxmatch::sim {
namespace {

using test::TempDir;

// One large room, no furniture; the camera 0.1 m above the origin looking along +x.
Scene emptyRoom() {
  Scene scene;
  scene.bounds = Eigen::AlignedBox2d(Eigen::Vector2d(-5, -5), Eigen::Vector2d(5, 5));
  scene.rooms.push_back({0, scene.bounds});
  return scene;
}

Eigen::Isometry3d lookingAlongX(double height) {
  const Camera c = test::forwardCamera(320.0, height);
  return c.body_from_camera;  // body at the origin
}

SceneObject objectAt(int id, double x, double y, double size, const std::string& instance) {
  SceneObject o;
  o.id = ObjectId(id);
  o.extent.center_xy = {x, y};
  o.extent.half_extent = {0.5 * size, 0.5 * size};
  o.extent.z_min = 0.0;
  o.extent.z_max = size;
  o.parts = {o.extent};
  if (!instance.empty()) o.appearance = ObjectAppearance{"apple", instance};
  return o;
}

bool isViewColor(const Image& im, int x, int y, const std::array<std::uint8_t, 3>& c) {
  for (int k = 0; k < 3; ++k) {
    if (std::abs(int(im.at(x, y, k)) - int(c[k])) > 2) return false;
  }
  return true;
}

class RendererTest : public ::testing::Test {
 protected:
  void SetUp() override {
    test::writeAppearanceFixture(dir_.path(), 2);
    library_ = AppearanceLibrary::load(dir_.path());
  }
  TempDir dir_;
  AppearanceLibrary library_;
};

TEST_F(RendererTest, AnObjectStraightAheadFillsThePredictedExtent) {
  // A 0.2 m cube at distance d, seen from its side (the azimuth 0 view: the camera, at the
  // object's −x, lies on its +y side when yaw is 90°): the mask square spans 0.2 m.
  const Camera camera = test::pinholeCamera(320.0);
  for (const double d : {1.0, 2.0}) {
    Scene scene = emptyRoom();
    scene.objects.push_back(objectAt(0, d, 0.0, 0.2, "apple1"));
    scene.objects[0].extent.yaw = M_PI / 2;  // its +y side faces the camera
    const SceneRenderer renderer(scene, &library_, 1);
    const Eigen::Isometry3d pose = lookingAlongX(0.1);
    const Image frame = renderer.renderFrame(camera, pose, {});
    const auto color = test::viewColor(0, 1, 0);
    int columns = 0, rows = 0;
    for (int x = 0; x < 640; ++x) columns += isViewColor(frame, x, 240, color) ? 1 : 0;
    for (int y = 0; y < 480; ++y) rows += isViewColor(frame, 320, y, color) ? 1 : 0;
    const double predicted = 320.0 * 0.2 / d;
    EXPECT_NEAR(columns, predicted, 2.0) << "d " << d;
    EXPECT_NEAR(rows, predicted, 2.0) << "d " << d;
  }
}

TEST_F(RendererTest, ThroughADistortedLensObjectsAppearWhereTheCameraProjectsThem) {
  // An impostor off the optical axis, its side towards the camera, seen through strong
  // plumb_bob distortion: points of its 0.2 m mask show the view's colour where
  // Camera::project puts them, points past the mask do not.
  Camera camera = test::pinholeCamera(320.0);
  camera.distortion_model = DistortionModel::kPlumbBob;
  camera.distortion = {-0.25, 0.06, 0.002, -0.001, 0.0};
  const Eigen::Isometry3d pose = lookingAlongX(0.1);
  const Eigen::Vector3d center(1.2, 0.55, 0.1);
  const Eigen::Vector3d normal = (pose.translation() - center).normalized();
  const Eigen::Vector3d right = Eigen::Vector3d::UnitZ().cross(normal).normalized();
  Scene scene = emptyRoom();
  scene.objects.push_back(objectAt(0, center.x(), center.y(), 0.2, "apple1"));
  scene.objects[0].extent.yaw = std::atan2(right.y(), right.x());  // its x along the view
  const SceneRenderer renderer(scene, &library_, 1);
  const Image frame = renderer.renderFrame(camera, pose, {});
  const auto shows = [&](const Eigen::Vector3d& p_in_world) {
    const auto px = camera.project(pose.inverse() * p_in_world);
    EXPECT_TRUE(px && camera.contains(*px));
    return isViewColor(frame, static_cast<int>(px->x()), static_cast<int>(px->y()),
                       test::viewColor(0, 1, 0)) ||
           isViewColor(frame, static_cast<int>(px->x()), static_cast<int>(px->y()),
                       test::viewColor(0, 1, 1)) ||
           isViewColor(frame, static_cast<int>(px->x()), static_cast<int>(px->y()),
                       test::viewColor(0, 1, 2)) ||
           isViewColor(frame, static_cast<int>(px->x()), static_cast<int>(px->y()),
                       test::viewColor(0, 1, 3));
  };
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  for (const double u : {-0.07, 0.0, 0.07}) {
    for (const double v : {-0.07, 0.0, 0.07}) EXPECT_TRUE(shows(center + u * right + v * up));
  }
  for (const double u : {-0.14, 0.14}) EXPECT_FALSE(shows(center + u * right));
  EXPECT_FALSE(shows(center + 0.14 * up));
}

TEST_F(RendererTest, ABoxObjectFillsItsProjectedFace) {
  // Without appearance, an object is a shaded box: its near face at d − 0.1 spans f·0.2/(d−0.1).
  const Camera camera = test::pinholeCamera(320.0);
  Scene scene = emptyRoom();
  scene.objects.push_back(objectAt(0, 1.1, 0.0, 0.2, ""));
  const SceneRenderer renderer(scene, nullptr, 1);
  const Image frame = renderer.renderFrame(camera, lookingAlongX(0.1), {});
  const Image empty =
      SceneRenderer(emptyRoom(), nullptr, 1).renderFrame(camera, lookingAlongX(0.1), {});
  int columns = 0;
  for (int x = 0; x < 640; ++x) {
    bool differs = false;
    for (int k = 0; k < 3; ++k) differs |= frame.at(x, 240, k) != empty.at(x, 240, k);
    columns += differs ? 1 : 0;
  }
  EXPECT_NEAR(columns, 320.0 * 0.2 / 1.0, 2.0);
}

TEST_F(RendererTest, NearerSurfacesWinTheDepthBuffer) {
  const Camera camera = test::pinholeCamera(320.0);
  Scene scene = emptyRoom();
  scene.objects.push_back(objectAt(0, 2.0, 0.0, 0.4, "apple1"));  // far (64 px), listed first
  scene.objects.push_back(objectAt(1, 1.0, 0.0, 0.1, "apple2"));  // near (32 px)
  const SceneRenderer renderer(scene, &library_, 1);
  const Image frame = renderer.renderFrame(camera, lookingAlongX(0.05), {});
  // View 1 (azimuth 90) is the nearest from −x for yaw 0.
  EXPECT_TRUE(isViewColor(frame, 320, 240, test::viewColor(0, 2, 1)));
  // Beside the near object, the far one shows.
  EXPECT_TRUE(isViewColor(frame, 320 + 25, 240, test::viewColor(0, 1, 1)));
  // A cabinet in front hides both.
  Furniture cabinet;
  cabinet.extent = objectAt(9, 0.6, 0.0, 0.4, "").extent;
  cabinet.parts = {cabinet.extent};
  scene.furniture.push_back(cabinet);
  const Image hidden =
      SceneRenderer(scene, &library_, 1).renderFrame(camera, lookingAlongX(0.05), {});
  EXPECT_FALSE(isViewColor(hidden, 320, 240, test::viewColor(0, 2, 1)));
  EXPECT_FALSE(isViewColor(hidden, 345, 240, test::viewColor(0, 1, 1)));
}

TEST_F(RendererTest, TheViewShownTurnsWithTheObject) {
  const Camera camera = test::pinholeCamera(320.0);
  for (int view = 0; view < 4; ++view) {
    Scene scene = emptyRoom();
    scene.objects.push_back(objectAt(0, 1.0, 0.0, 0.2, "apple1"));
    // The camera sits at the object's −x; the view at azimuth a faces it when yaw = 90° − a.
    scene.objects[0].extent.yaw = (90.0 - 90.0 * view) * M_PI / 180.0;
    const Image frame =
        SceneRenderer(scene, &library_, 1).renderFrame(camera, lookingAlongX(0.1), {});
    EXPECT_TRUE(isViewColor(frame, 320, 240, test::viewColor(0, 1, view))) << "view " << view;
  }
}

TEST_F(RendererTest, TheClothNeverShows) {
  // The fixture's backgrounds are pure blue: wherever the mask is 0 the scene shows instead.
  const Camera camera = test::pinholeCamera(320.0);
  Scene scene = emptyRoom();
  for (int i = 0; i < 6; ++i) {
    scene.objects.push_back(objectAt(i, 0.8 + 0.3 * i, -0.3 + 0.12 * i, 0.12, "apple1"));
  }
  const Image frame =
      SceneRenderer(scene, &library_, 3).renderFrame(camera, lookingAlongX(0.1), {});
  int object_pixels = 0;
  for (int y = 0; y < 480; ++y) {
    for (int x = 0; x < 640; ++x) {
      EXPECT_FALSE(frame.at(x, y, 0) > 200 && frame.at(x, y, 1) < 40 && frame.at(x, y, 2) < 40)
          << x << "," << y;
      object_pixels += isViewColor(frame, x, y, test::viewColor(0, 1, 1)) ? 1 : 0;
    }
  }
  EXPECT_GT(object_pixels, 1000);
}

TEST_F(RendererTest, DeterministicAndOutsideTheImageBlack) {
  const Camera camera = test::pinholeCamera(320.0);
  Scene scene = emptyRoom();
  scene.objects.push_back(objectAt(0, 1.0, 0.0, 0.2, "apple1"));
  const SceneRenderer renderer(scene, &library_, 1);
  const Box window{600, 200, 700, 300};  // half past the right edge
  const Image a = renderer.render(camera, lookingAlongX(0.1), window, 32, 32, {});
  const Image b = renderer.render(camera, lookingAlongX(0.1), window, 32, 32, {});
  EXPECT_EQ(a, b);
  for (int y = 0; y < 32; ++y) {
    for (int x = 17; x < 32; ++x) EXPECT_EQ(a.at(x, y, 1), 0);  // past x = 640
    EXPECT_GT(int(a.at(4, y, 0)) + a.at(4, y, 1) + a.at(4, y, 2), 0);
  }
  EXPECT_THROW((void)renderer.render(camera, lookingAlongX(0.1), Box{5, 5, 5, 10}, 8, 8, {}),
               std::invalid_argument);
  EXPECT_THROW((void)renderer.render(camera, lookingAlongX(0.1), Box{0, 0, NAN, 10}, 8, 8, {}),
               std::invalid_argument);
  EXPECT_THROW((void)renderer.render(camera, lookingAlongX(0.1), Box{0, 0, 10, 10}, 0, 8, {}),
               std::invalid_argument);
}

TEST_F(RendererTest, CropsCutFromAFrameEqualDirectCropsUpToResampling) {
  const Camera camera = test::pinholeCamera(320.0);
  Scene scene = emptyRoom();
  scene.objects.push_back(objectAt(0, 1.0, 0.05, 0.15, "apple1"));
  scene.objects.push_back(objectAt(1, 1.6, -0.2, 0.15, "apple2"));
  const SceneRenderer renderer(scene, &library_, 1);
  const Image frame = renderer.renderFrame(camera, lookingAlongX(0.1), {});
  const auto meanDifference = [](const Image& a, const Image& b) {
    double sum = 0;
    for (std::size_t i = 0; i < a.pixels.size(); ++i) sum += std::abs(a.pixels[i] - b.pixels[i]);
    return sum / static_cast<double>(a.pixels.size());
  };
  for (const Box box :
       {Box{290, 220, 340, 270}, Box{330, 230, 380, 260}, Box{250, 200, 400, 330}}) {
    const Box window = io::cropWindow(box, 0.1);
    const Image direct = renderer.render(camera, lookingAlongX(0.1), window, 64, 64, {});
    const Image native = renderCrop(renderer, camera, lookingAlongX(0.1), box, {64, 0.1}, {});
    const Image cut = io::cutCrop(frame, window, 64);
    const Image elsewhere = io::cutCrop(
        frame, Box{window.x_min - 40, window.y_min, window.x_max - 40, window.y_max}, 64);
    EXPECT_LT(meanDifference(direct, cut), 6.0);
    EXPECT_LT(meanDifference(native, cut), 4.0);
    EXPECT_GT(meanDifference(direct, elsewhere), 3.0 * meanDifference(direct, cut));
    EXPECT_EQ(native.width, 64);
  }
}

TEST(RendererFloor, ARoomInsideAnotherShowsAsWhenTheOtherIsCutAroundIt) {
  // Scene::roomAt gives a point in two rooms to the first listed: a small room listed before
  // the large one it lies in shows its own floor there, exactly as when the large one is cut
  // into four rooms around it (where each floor point is in one room alone).
  const auto box = [](double x0, double y0, double x1, double y1) {
    return Eigen::AlignedBox2d(Eigen::Vector2d(x0, y0), Eigen::Vector2d(x1, y1));
  };
  Scene overlapping;
  overlapping.bounds = box(-5, -5, 5, 5);
  overlapping.rooms = {{7, box(0.5, -0.5, 1.5, 0.5)}, {3, overlapping.bounds}};
  Scene partition = overlapping;
  partition.rooms = {{7, box(0.5, -0.5, 1.5, 0.5)},
                     {3, box(-5, -5, 0.5, 5)},
                     {3, box(1.5, -5, 5, 5)},
                     {3, box(0.5, -5, 1.5, -0.5)},
                     {3, box(0.5, 0.5, 1.5, 5)}};
  Scene large_only = overlapping;
  large_only.rooms = {{3, overlapping.bounds}};
  const Camera camera = test::pinholeCamera(320.0);
  const Eigen::Isometry3d pose = lookingAlongX(0.1);
  const Image frame = SceneRenderer(overlapping, nullptr, 1).renderFrame(camera, pose, {});
  EXPECT_EQ(frame, SceneRenderer(partition, nullptr, 1).renderFrame(camera, pose, {}));
  EXPECT_NE(frame, SceneRenderer(large_only, nullptr, 1).renderFrame(camera, pose, {}));
}

TEST(Photometric, DeterministicBoundedAndVaryingByFrame) {
  const Photometric a = framePhotometric(1, 0, 5);
  const Photometric b = framePhotometric(1, 0, 5);
  EXPECT_EQ(a.exposure, b.exposure);
  EXPECT_EQ(a.white_balance, b.white_balance);
  double lo = 10, hi = 0;
  for (int f = 0; f < 200; ++f) {
    const Photometric p = framePhotometric(1, 2, f);
    lo = std::min(lo, p.exposure);
    hi = std::max(hi, p.exposure);
    EXPECT_LE(std::abs(std::log(p.exposure)), 0.2 + 1e-12);
    for (int k = 0; k < 3; ++k) EXPECT_LE(std::abs(std::log(p.white_balance[k])), 0.06 + 1e-12);
  }
  EXPECT_LT(lo, 0.95);
  EXPECT_GT(hi, 1.05);
  EXPECT_NE(framePhotometric(1, 0, 5).exposure, framePhotometric(1, 1, 5).exposure);
}

}  // namespace
}  // namespace voxmatch::sim
