#include "voxmatch/sim/plot.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "voxmatch/core/error.hpp"
#include "voxmatch/io/atomic_file.hpp"

namespace voxmatch::sim {
namespace {

constexpr int kMargin = 40;
constexpr int kLegendWidth = 190;

class Canvas {
 public:
  Canvas(const Scene& scene, double ppm) : scene_(scene), ppm_(ppm) {
    const Eigen::Vector2d size = scene.bounds.sizes();
    const int w = static_cast<int>(std::ceil(size.x() * ppm)) + 2 * kMargin + kLegendWidth;
    const int h = std::max(static_cast<int>(std::ceil(size.y() * ppm)) + 2 * kMargin, 420);
    image_ = cv::Mat(h, w, CV_8UC3, cv::Scalar(235, 235, 235));
  }

  cv::Point px(const Eigen::Vector2d& p) const {
    const Eigen::Vector2d rel = p - scene_.bounds.min();
    return {kMargin + static_cast<int>(std::lround(rel.x() * ppm_)),
            kMargin + static_cast<int>(std::lround((scene_.bounds.sizes().y() - rel.y()) * ppm_))};
  }

  std::vector<cv::Point> polygon(const OrientedBox& b) const {
    std::vector<cv::Point> pts;
    for (const auto& c : b.footprint()) pts.push_back(px(c));
    return pts;
  }

  void fill(const OrientedBox& b, const cv::Scalar& color) {
    const auto pts = polygon(b);
    cv::fillConvexPoly(image_, pts, color, cv::LINE_AA);
  }

  void outline(const OrientedBox& b, const cv::Scalar& color, int thickness) {
    const std::vector<std::vector<cv::Point>> pts{polygon(b)};
    cv::polylines(image_, pts, true, color, thickness, cv::LINE_AA);
  }

  void path(const Trajectory& t, const cv::Scalar& color) {
    std::vector<cv::Point> pts;
    for (const auto& pose : t.poses()) pts.push_back(px(pose.translation().head<2>()));
    const std::vector<std::vector<cv::Point>> lines{pts};
    cv::polylines(image_, lines, false, color, 1, cv::LINE_AA);
  }

  void text(const std::string& s, cv::Point at, const cv::Scalar& color, double scale = 0.45) {
    cv::putText(image_, s, at, cv::FONT_HERSHEY_SIMPLEX, scale, color, 1, cv::LINE_AA);
  }

  cv::Mat& image() { return image_; }
  int legendX() const { return image_.cols - kLegendWidth + 10; }

 private:
  const Scene& scene_;
  double ppm_;
  cv::Mat image_;
};

cv::Scalar bgr(const std::array<std::uint8_t, 3>& c) {
  return {double(c[0]), double(c[1]), double(c[2])};
}

}  // namespace

std::array<std::uint8_t, 3> classColor(ObjectClass c) {
  // BGR, after the "tab20" palette's saturated half.
  static constexpr std::array<std::array<std::uint8_t, 3>, kObjectClassCount> kColors = {{
      {180, 119, 31},   // cable: blue
      {14, 127, 255},   // sock: orange
      {44, 160, 44},    // shoe: green
      {40, 39, 214},    // slipper: red
      {189, 103, 148},  // clothing: purple
      {75, 86, 140},    // towel: brown
      {194, 119, 227},  // pet_waste: pink
      {127, 127, 127},  // robot_dock: grey
      {34, 189, 188},   // toy: olive
      {207, 190, 23},   // pet_bowl: cyan
      {0, 0, 128},      // bag: maroon
      {128, 0, 0},      // power_strip: navy
  }};
  return kColors[static_cast<std::size_t>(c)];
}

std::vector<std::uint8_t> renderHomePng(const Scene& scene, const Trajectory* truth,
                                        const Trajectory* logged, double pixels_per_m) {
  Canvas canvas(scene, pixels_per_m);
  for (const Room& r : scene.rooms) {
    cv::rectangle(canvas.image(), canvas.px({r.bounds.min().x(), r.bounds.max().y()}),
                  canvas.px({r.bounds.max().x(), r.bounds.min().y()}), cv::Scalar(255, 255, 255),
                  cv::FILLED);
  }
  for (const Furniture& f : scene.furniture) {
    if (!f.onLegs()) {
      canvas.fill(f.extent, cv::Scalar(170, 170, 170));
      continue;
    }
    canvas.outline(f.extent, cv::Scalar(120, 120, 120), 1);
    for (const auto& part : f.parts) {
      if (part.z_min == 0.0) canvas.fill(part, cv::Scalar(90, 90, 90));
    }
  }
  for (const FalsePositiveSite& s : scene.false_positive_sites) {
    canvas.outline(s.extent, cv::Scalar(0, 0, 220), 1);
    const auto fp = s.extent.footprint();
    cv::line(canvas.image(), canvas.px(fp[0]), canvas.px(fp[2]), cv::Scalar(0, 0, 220), 1,
             cv::LINE_AA);
    cv::line(canvas.image(), canvas.px(fp[1]), canvas.px(fp[3]), cv::Scalar(0, 0, 220), 1,
             cv::LINE_AA);
  }
  if (truth) canvas.path(*truth, cv::Scalar(60, 60, 60));
  if (logged) canvas.path(*logged, cv::Scalar(40, 140, 240));
  for (const SceneObject& o : scene.objects) {
    for (const auto& part : o.parts) canvas.fill(part, bgr(classColor(o.object_class)));
  }
  const int wall_px = std::max(2, static_cast<int>(std::lround(0.1 * pixels_per_m)));
  for (const Wall& w : scene.walls) {
    cv::line(canvas.image(), canvas.px(w.a), canvas.px(w.b), cv::Scalar(30, 30, 30), wall_px);
  }
  // Legend and scale bar.
  int y = kMargin;
  const int x = canvas.legendX();
  canvas.text("objects", {x, y}, cv::Scalar(0, 0, 0), 0.5);
  for (std::size_t i = 0; i < kObjectClassCount; ++i) {
    y += 20;
    const auto c = static_cast<ObjectClass>(i);
    cv::rectangle(canvas.image(), {x, y - 10}, {x + 14, y + 2}, bgr(classColor(c)), cv::FILLED);
    canvas.text(std::string(toString(c)), {x + 22, y}, cv::Scalar(0, 0, 0));
  }
  y += 30;
  cv::line(canvas.image(), {x, y - 4}, {x + 14, y - 4}, cv::Scalar(60, 60, 60), 2);
  canvas.text("true path", {x + 22, y}, cv::Scalar(0, 0, 0));
  y += 20;
  cv::line(canvas.image(), {x, y - 4}, {x + 14, y - 4}, cv::Scalar(40, 140, 240), 2);
  canvas.text("logged path", {x + 22, y}, cv::Scalar(0, 0, 0));
  y += 20;
  cv::rectangle(canvas.image(), {x, y - 10}, {x + 14, y + 2}, cv::Scalar(0, 0, 220), 1);
  canvas.text("false-positive site", {x + 22, y}, cv::Scalar(0, 0, 0));
  y += 20;
  cv::rectangle(canvas.image(), {x, y - 10}, {x + 14, y + 2}, cv::Scalar(170, 170, 170),
                cv::FILLED);
  canvas.text("furniture", {x + 22, y}, cv::Scalar(0, 0, 0));
  y += 30;
  const int bar = static_cast<int>(std::lround(pixels_per_m));
  cv::line(canvas.image(), {x, y}, {x + bar, y}, cv::Scalar(0, 0, 0), 2);
  canvas.text("1 m", {x + bar + 6, y + 4}, cv::Scalar(0, 0, 0));
  std::vector<std::uint8_t> png;
  cv::imencode(".png", canvas.image(), png);
  return png;
}

void plotHome(const std::filesystem::path& file, const Scene& scene, const Trajectory* truth,
              const Trajectory* logged, double pixels_per_m) {
  const auto png = renderHomePng(scene, truth, logged, pixels_per_m);
  io::writeFileAtomically(file,
                          std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
}

}  // namespace voxmatch::sim
