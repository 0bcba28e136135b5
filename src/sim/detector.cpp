#include "voxmatch/sim/detector.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "voxmatch/core/error.hpp"
#include "voxmatch/io/text.hpp"

namespace voxmatch::sim {
namespace {

// Distance from a floor point to a wall's line segment.
double distanceToSegment(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                         const Eigen::Vector2d& b) {
  const Eigen::Vector2d d = b - a;
  const double t = std::clamp((p - a).dot(d) / std::max(d.squaredNorm(), 1e-18), 0.0, 1.0);
  return (p - (a + t * d)).norm();
}

double ramp(double x) { return std::clamp(x, 0.0, 1.0); }

// Calls f(point, outward normal) for a grid of points on every face of a box that can be
// seen (the bottom face only when the box floats above the floor).
template <typename F>
void forEachSurfaceSample(const OrientedBox& box, int max_per_edge, F&& f) {
  const double c = std::cos(box.yaw);
  const double s = std::sin(box.yaw);
  const Eigen::Vector3d ux(c, s, 0);
  const Eigen::Vector3d uy(-s, c, 0);
  const Eigen::Vector3d uz(0, 0, 1);
  const Eigen::Vector3d center(box.center_xy.x(), box.center_xy.y(), 0.5 * (box.z_min + box.z_max));
  const Eigen::Vector3d half(box.half_extent.x(), box.half_extent.y(),
                             0.5 * (box.z_max - box.z_min));
  const Eigen::Vector3d axes[3] = {ux, uy, uz};
  const auto count = [&](double extent) {
    return std::clamp(static_cast<int>(std::ceil(2.0 * extent / 0.03)) + 1, 2, max_per_edge);
  };
  for (int axis = 0; axis < 3; ++axis) {
    const int u_axis = (axis + 1) % 3;
    const int v_axis = (axis + 2) % 3;
    const int nu = count(half[u_axis]);
    const int nv = count(half[v_axis]);
    for (const int sign : {-1, 1}) {
      if (axis == 2 && sign < 0 && box.z_min <= 1e-9) continue;  // resting on the floor
      const Eigen::Vector3d normal = sign * axes[axis];
      const Eigen::Vector3d face = center + normal * half[axis];
      for (int i = 0; i < nu; ++i) {
        const double a = -1.0 + 2.0 * i / (nu - 1);
        for (int j = 0; j < nv; ++j) {
          const double b = -1.0 + 2.0 * j / (nv - 1);
          f(Eigen::Vector3d(face + axes[u_axis] * (a * half[u_axis]) +
                            axes[v_axis] * (b * half[v_axis])),
            normal);
        }
      }
    }
  }
}

Box clipToImage(Box b, const Camera& camera) {
  b.x_min = std::clamp(b.x_min, 0.0, static_cast<double>(camera.width_px));
  b.x_max = std::clamp(b.x_max, 0.0, static_cast<double>(camera.width_px));
  b.y_min = std::clamp(b.y_min, 0.0, static_cast<double>(camera.height_px));
  b.y_max = std::clamp(b.y_max, 0.0, static_cast<double>(camera.height_px));
  return b;
}

ObjectClass confuse(ObjectClass c, double p, Rng& rng) {
  const auto& others = classSpec(c).confused_with;
  if (others.empty() || !rng.bernoulli(p)) return c;
  return others[static_cast<std::size_t>(
      rng.integer(0, static_cast<std::int64_t>(others.size()) - 1))];
}

}  // namespace

void DetectorOptions::validate() const {
  const auto in = [](double v, double lo, double hi, const char* name) {
    if (!std::isfinite(v) || v < lo || v > hi) {
      throw OptionError(name,
                        "must be in [" + io::formatDouble(lo) + ", " + io::formatDouble(hi) + "]",
                        io::formatDouble(v));
    }
  };
  if (!std::isfinite(range_m) || !(range_m > 0.0) || range_m > 20.0) {
    throw OptionError("range_m", "must be in (0, 20]", io::formatDouble(range_m));
  }
  in(max_probability, 0, 1, "max_probability");
  in(min_visible_fraction, 0, 1, "min_visible_fraction");
  in(min_box_px, 0, 1000, "min_box_px");
  in(box_jitter, 0, 0.5, "box_jitter");
  in(label_confusion, 0, 1, "label_confusion");
  in(score_noise, 0, 1, "score_noise");
  in(random_false_positive_rate, 0, 1, "random_false_positive_rate");
  in(site_false_positive_rate, 0, 1, "site_false_positive_rate");
  if (max_samples_per_edge < 2 || max_samples_per_edge > 9) {
    throw OptionError("max_samples_per_edge", "must be in [2, 9]",
                      std::to_string(max_samples_per_edge));
  }
}

Occluders::Occluders(const Scene& scene, const Eigen::Vector3d& camera_in_world, double radius_m) {
  const Eigen::Vector2d c = camera_in_world.head<2>();
  for (const Wall& w : scene.walls) {
    if (distanceToSegment(c, w.a, w.b) < radius_m) walls_.push_back(&w);
  }
  for (const Furniture& f : scene.furniture) {
    if (f.extent.distanceXY(c) >= radius_m) continue;
    for (const OrientedBox& part : f.parts) boxes_.push_back(&part);
  }
  for (const SceneObject& o : scene.objects) {
    if (o.extent.distanceXY(c) >= radius_m + o.extent.radiusXY()) continue;
    for (const OrientedBox& part : o.parts) boxes_.push_back(&part);
  }
}

bool Occluders::blocked(const Eigen::Vector3d& camera_in_world,
                        const Eigen::Vector3d& p_in_world) const {
  const Eigen::Vector2d a = camera_in_world.head<2>();
  const Eigen::Vector2d b = p_in_world.head<2>();
  for (const Wall* w : walls_) {
    if (segmentsIntersect(a, b, w->a, w->b)) return true;
  }
  const Eigen::Vector3d d = p_in_world - camera_in_world;
  // Stop a hair before the point so that the face it lies on does not count.
  const double t_max = 1.0 - 1e-6 / std::max(d.norm(), 1e-9);
  for (const OrientedBox* box : boxes_) {
    if (box->intersect(camera_in_world, d, t_max)) return true;
  }
  return false;
}

std::optional<VisiblePart> visiblePart(const std::vector<OrientedBox>& parts, const Camera& camera,
                                       const Eigen::Isometry3d& world_from_camera,
                                       const Occluders& occluders, int max_samples_per_edge) {
  const Eigen::Isometry3d camera_from_world = world_from_camera.inverse();
  const Eigen::Vector3d eye = world_from_camera.translation();
  VisiblePart v;
  double x0 = std::numeric_limits<double>::max(), y0 = x0;
  double x1 = -x0, y1 = -x0;
  bool any_unoccluded = false;
  for (const OrientedBox& part : parts) {
    forEachSurfaceSample(part, max_samples_per_edge,
                         [&](const Eigen::Vector3d& p, const Eigen::Vector3d& n) {
                           if (n.dot(eye - p) <= 0.0) return;  // faces away
                           ++v.facing_samples;
                           const Eigen::Vector3d p_in_camera = camera_from_world * p;
                           if (p_in_camera.z() < 0.01) {
                             v.truncated = true;
                             return;
                           }
                           if (occluders.blocked(eye, p)) return;
                           const auto pixel = camera.project(p_in_camera);
                           if (!pixel) return;
                           any_unoccluded = true;
                           x0 = std::min(x0, pixel->x());
                           x1 = std::max(x1, pixel->x());
                           y0 = std::min(y0, pixel->y());
                           y1 = std::max(y1, pixel->y());
                           if (camera.contains(*pixel)) {
                             ++v.visible_samples;
                           } else {
                             v.truncated = true;
                           }
                         });
  }
  if (!any_unoccluded || v.visible_samples == 0) return std::nullopt;
  v.box_px = clipToImage({x0, y0, x1, y1}, camera);
  v.visible_fraction = static_cast<double>(v.visible_samples) / v.facing_samples;
  return v;
}

std::vector<SimulatedDetection> detectFrame(const Scene& scene, const Camera& camera,
                                            const Eigen::Isometry3d& world_from_camera,
                                            const DetectorOptions& options, Rng& rng) {
  std::vector<SimulatedDetection> detections;
  const Eigen::Vector3d eye = world_from_camera.translation();
  const Eigen::Vector2d eye_xy = eye.head<2>();
  const Eigen::Vector3d forward = world_from_camera.rotation().col(2);
  const Occluders occluders(scene, eye, options.range_m + 0.5);

  // Probability of firing on a visible part at floor distance d: `base` when the part is
  // within half the range, at least 60 % visible (with the default threshold) and 3× the
  // minimum box size, falling linearly to zero at the range, the visibility threshold and
  // the minimum size.
  const auto probability = [&](const VisiblePart& v, double d, double base) {
    const double distance = ramp(2.0 * (1.0 - d / options.range_m));
    const double visibility = ramp((v.visible_fraction - options.min_visible_fraction) /
                                   std::max(1.0 - options.min_visible_fraction, 1e-9) * 2.0);
    const double side = std::min(v.box_px.width(), v.box_px.height());
    const double size = ramp((side - options.min_box_px) / std::max(2.0 * options.min_box_px, 1.0));
    if (v.visible_fraction < options.min_visible_fraction || side < options.min_box_px) return 0.0;
    return base * distance * visibility * size;
  };
  const auto jittered = [&](const Box& b) {
    Box j = b;
    const double sx = options.box_jitter * b.width();
    const double sy = options.box_jitter * b.height();
    j.x_min += rng.normal(0, sx);
    j.x_max += rng.normal(0, sx);
    j.y_min += rng.normal(0, sy);
    j.y_max += rng.normal(0, sy);
    j = clipToImage(j, camera);
    return j;
  };
  // Cheap culling before sampling: within range, and the footprint's circle reaches into the
  // horizontal field of view (widened by 15 % for distortion and tilt).
  const Eigen::Vector2d forward_xy = forward.head<2>().normalized();
  const double half_fov =
      1.15 * std::atan(std::max(camera.K(0, 2), camera.width_px - camera.K(0, 2)) / camera.K(0, 0));
  const auto inView = [&](const OrientedBox& extent) {
    const double d = extent.distanceXY(eye_xy);
    if (d > options.range_m) return false;
    const Eigen::Vector2d to = extent.center_xy - eye_xy;
    const double distance = to.norm();
    const double radius = extent.radiusXY();
    if (distance <= radius || forward.head<2>().norm() < 0.5) return true;
    const double off_axis = std::acos(std::clamp(to.dot(forward_xy) / distance, -1.0, 1.0));
    return off_axis <= half_fov + std::asin(std::min(1.0, radius / distance));
  };

  for (const SceneObject& object : scene.objects) {
    if (!inView(object.extent)) continue;
    const auto v = visiblePart(object.parts, camera, world_from_camera, occluders,
                               options.max_samples_per_edge);
    if (!v) continue;
    const double d = (object.extent.center_xy - eye_xy).norm();
    const double p = probability(*v, d, options.max_probability);
    if (p <= 0.0 || !rng.bernoulli(p)) continue;
    SimulatedDetection det;
    det.box_px = jittered(v->box_px);
    if (det.box_px.width() < 2.0 || det.box_px.height() < 2.0) continue;
    det.label = confuse(object.object_class, options.label_confusion, rng);
    det.score = std::clamp(0.45 + 0.5 * v->visible_fraction * (1.0 - d / options.range_m) +
                               rng.normal(0, options.score_noise),
                           0.05, 0.99);
    det.object_id = object.id;
    detections.push_back(det);
  }
  for (const FalsePositiveSite& site : scene.false_positive_sites) {
    if (!inView(site.extent)) continue;
    const auto v = visiblePart({site.extent}, camera, world_from_camera, occluders,
                               options.max_samples_per_edge);
    if (!v) continue;
    const double d = (site.extent.center_xy - eye_xy).norm();
    const double p = probability(*v, d, options.site_false_positive_rate);
    if (p <= 0.0 || !rng.bernoulli(p)) continue;
    SimulatedDetection det;
    det.box_px = jittered(v->box_px);
    if (det.box_px.width() < 2.0 || det.box_px.height() < 2.0) continue;
    det.label = site.looks_like;
    det.score = std::clamp(0.35 + rng.normal(0, options.score_noise), 0.05, 0.99);
    detections.push_back(det);
  }
  if (rng.bernoulli(options.random_false_positive_rate)) {
    const double w = rng.uniform(20.0, 120.0);
    const double h = w * rng.uniform(0.5, 1.2);
    const double x = rng.uniform(0.0, std::max(0.0, camera.width_px - w));
    const double y_low = 0.4 * camera.height_px;
    const double y = rng.uniform(y_low, std::max(y_low, camera.height_px - h));
    std::array<double, kObjectClassCount> weights{};
    for (std::size_t i = 0; i < kObjectClassCount; ++i) weights[i] = classSpecs()[i].frequency;
    SimulatedDetection det;
    det.box_px = clipToImage({x, y, x + w, y + h}, camera);
    det.label = static_cast<ObjectClass>(rng.weighted(weights));
    det.score = rng.uniform(0.3, 0.6);
    if (det.box_px.width() >= 2.0 && det.box_px.height() >= 2.0) detections.push_back(det);
  }
  return detections;
}

}  // namespace voxmatch::sim
