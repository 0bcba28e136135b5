#include "voxmatch/sim/birds_eye.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace voxmatch::sim {
namespace {

cv::Scalar scalar(const Bgr& c) { return {double(c[0]), double(c[1]), double(c[2])}; }
cv::Point point(const Eigen::Vector2i& p) { return {p.x(), p.y()}; }

}  // namespace

struct BirdsEye::Image {
  cv::Mat mat;
};

BirdsEye::BirdsEye(const Eigen::AlignedBox2d& extent, double pixels_per_m, int margin_px,
                   int legend_px, int min_height_px, const Bgr& background)
    : extent_(extent),
      ppm_(pixels_per_m),
      margin_(margin_px),
      legend_(legend_px),
      image_(std::make_unique<Image>()) {
  const int w = static_cast<int>(std::ceil(extent.sizes().x() * ppm_)) + 2 * margin_ + legend_;
  const int h =
      std::max(static_cast<int>(std::ceil(extent.sizes().y() * ppm_)) + 2 * margin_, min_height_px);
  image_->mat = cv::Mat(h, w, CV_8UC3, scalar(background));
}

BirdsEye::~BirdsEye() = default;

Eigen::Vector2i BirdsEye::px(const Eigen::Vector2d& p) const {
  const Eigen::Vector2d rel = p - extent_.min();
  return {margin_ + static_cast<int>(std::lround(rel.x() * ppm_)),
          margin_ + static_cast<int>(std::lround((extent_.sizes().y() - rel.y()) * ppm_))};
}

int BirdsEye::legendX() const { return image_->mat.cols - legend_ + 10; }

namespace {

std::vector<cv::Point> footprint(const BirdsEye& canvas, const OrientedBox& b) {
  std::vector<cv::Point> pts;
  for (const auto& c : b.footprint()) pts.push_back(point(canvas.px(c)));
  return pts;
}

}  // namespace

void BirdsEye::fill(const OrientedBox& box, const Bgr& colour) {
  cv::fillConvexPoly(image_->mat, footprint(*this, box), scalar(colour), cv::LINE_AA);
}

void BirdsEye::outline(const OrientedBox& box, const Bgr& colour, int thickness) {
  const std::vector<std::vector<cv::Point>> pts{footprint(*this, box)};
  cv::polylines(image_->mat, pts, true, scalar(colour), thickness, cv::LINE_AA);
}

void BirdsEye::polyline(const std::vector<Eigen::Vector2d>& points, const Bgr& colour) {
  std::vector<cv::Point> pts;
  for (const auto& p : points) pts.push_back(point(px(p)));
  const std::vector<std::vector<cv::Point>> lines{pts};
  cv::polylines(image_->mat, lines, false, scalar(colour), 1, cv::LINE_AA);
}

void BirdsEye::line(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Bgr& colour,
                    int thickness, bool antialiased) {
  cv::line(image_->mat, point(px(a)), point(px(b)), scalar(colour), thickness,
           antialiased ? cv::LINE_AA : cv::LINE_8);
}

void BirdsEye::rooms(const Scene& scene, const Bgr& colour) {
  for (const Room& r : scene.rooms) {
    cv::rectangle(image_->mat, point(px({r.bounds.min().x(), r.bounds.max().y()})),
                  point(px({r.bounds.max().x(), r.bounds.min().y()})), scalar(colour), cv::FILLED);
  }
}

void BirdsEye::walls(const Scene& scene, const Bgr& colour) {
  const int wall_px = std::max(2, static_cast<int>(std::lround(0.1 * ppm_)));
  for (const Wall& w : scene.walls) line(w.a, w.b, colour, wall_px, false);
}

void BirdsEye::rectangle(const Eigen::Vector2i& a, const Eigen::Vector2i& b, const Bgr& colour,
                         int thickness) {
  cv::rectangle(image_->mat, point(a), point(b), scalar(colour),
                thickness < 0 ? cv::FILLED : thickness);
}

void BirdsEye::lineInPixels(const Eigen::Vector2i& a, const Eigen::Vector2i& b, const Bgr& colour,
                            int thickness) {
  cv::line(image_->mat, point(a), point(b), scalar(colour), thickness);
}

void BirdsEye::text(const std::string& s, const Eigen::Vector2i& at, const Bgr& colour,
                    double scale) {
  cv::putText(image_->mat, s, point(at), cv::FONT_HERSHEY_SIMPLEX, scale, scalar(colour), 1,
              cv::LINE_AA);
}

void BirdsEye::scaleBar(const Eigen::Vector2i& at) {
  const int bar = static_cast<int>(std::lround(ppm_));
  lineInPixels(at, at + Eigen::Vector2i(bar, 0), {0, 0, 0}, 2);
  text("1 m", at + Eigen::Vector2i(bar + 6, 4), {0, 0, 0});
}

std::vector<std::uint8_t> BirdsEye::png() const {
  std::vector<std::uint8_t> bytes;
  cv::imencode(".png", image_->mat, bytes);
  return bytes;
}

}  // namespace voxmatch::sim
