#include "voxmatch/sim/plot.hpp"

#include <opencv2/imgcodecs.hpp>

#include "test_util.hpp"
#include "voxmatch/sim/home.hpp"

namespace voxmatch::sim {
namespace {

TEST(Plot, RendersAPngOfTheHomeWithObjectsInTheirClassColour) {
  HomeOptions o;
  o.min_rooms = o.max_rooms = 2;
  Rng rng(3);
  const Scene scene = generateHome(o, rng);
  ASSERT_FALSE(scene.objects.empty());
  const auto png = renderHomePng(scene, nullptr, nullptr, 100.0);
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(png[0], 0x89);
  EXPECT_EQ(png[1], 'P');
  const cv::Mat image = cv::imdecode(png, cv::IMREAD_COLOR);
  ASSERT_FALSE(image.empty());
  // 100 px per metre plus margins and the legend.
  EXPECT_GE(image.cols, static_cast<int>(scene.bounds.sizes().x() * 100));
  EXPECT_GE(image.rows, static_cast<int>(scene.bounds.sizes().y() * 100));
  // The centre of a (non-cable) object's footprint is painted in its class colour, unless
  // another drawing covers it; most are.
  int matching = 0, total = 0;
  for (const SceneObject& object : scene.objects) {
    if (object.object_class == ObjectClass::kCable) continue;
    const Eigen::Vector2d rel = object.extent.center_xy - scene.bounds.min();
    const int x = 40 + static_cast<int>(std::lround(rel.x() * 100));
    const int y = 40 + static_cast<int>(std::lround((scene.bounds.sizes().y() - rel.y()) * 100));
    const cv::Vec3b pixel = image.at<cv::Vec3b>(y, x);
    const auto color = classColor(object.object_class);
    ++total;
    if (pixel[0] == color[0] && pixel[1] == color[1] && pixel[2] == color[2]) ++matching;
  }
  EXPECT_GE(matching * 10, total * 8);
}

TEST(Plot, SameSceneSameBytes) {
  HomeOptions o;
  Rng a(5), b(5);
  EXPECT_EQ(renderHomePng(generateHome(o, a), nullptr, nullptr),
            renderHomePng(generateHome(o, b), nullptr, nullptr));
}

TEST(Plot, ClassColoursAreDistinct) {
  for (std::size_t i = 0; i < kObjectClassCount; ++i) {
    for (std::size_t j = i + 1; j < kObjectClassCount; ++j) {
      EXPECT_NE(classColor(static_cast<ObjectClass>(i)), classColor(static_cast<ObjectClass>(j)));
    }
  }
}

}  // namespace
}  // namespace voxmatch::sim
