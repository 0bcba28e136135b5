#include "voxmatch/mining/polygon_miner.hpp"
#include "voxmatch/mining/detail/floor_polygon.hpp"

#include <algorithm>
#include <boost/geometry/index/rtree.hpp>
#include <cmath>
#include <numbers>

#include "shared_options.hpp"
#include "voxmatch/core/error.hpp"
#include "voxmatch/io/text.hpp"
#include "voxmatch/mining/frustum.hpp"

namespace voxmatch::mining {
namespace {

namespace bgi = boost::geometry::index;
using FloorBox = bg::model::box<FloorPoint>;

// a·x + b·y + c ≥ 0 on the floor.
struct HalfPlane {
  double a, b, c;
  [[nodiscard]] double value(const Eigen::Vector2d& p) const { return a * p.x() + b * p.y() + c; }
};

// Sutherland–Hodgman: the part of a convex polygon (ccw) on the non-negative side.
std::vector<Eigen::Vector2d> clip(const std::vector<Eigen::Vector2d>& polygon, const HalfPlane& h) {
  std::vector<Eigen::Vector2d> out;
  const std::size_t n = polygon.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d& p = polygon[i];
    const Eigen::Vector2d& q = polygon[(i + 1) % n];
    const double vp = h.value(p);
    const double vq = h.value(q);
    if (vp >= 0.0) out.push_back(p);
    if ((vp >= 0.0) != (vq >= 0.0)) out.push_back(p + (q - p) * (vp / (vp - vq)));
  }
  return out;
}

}  // namespace

const io::OptionSchema<PolygonMinerOptions>& polygonMinerOptionSchema() {
  static const io::OptionSchema<PolygonMinerOptions> schema = [] {
    using O = PolygonMinerOptions;
    io::OptionSchema<O> s;
    detail::addSharedOptions(s);
    s.push_back(io::fieldSpec("min_iou", "min-iou", "",
                              "polygon: minimum IoU of floor polygons; 0: any overlap", {0.0, 1.0},
                              &O::min_iou));
    s.push_back(io::fieldSpec("circle_segments", "circle-segments", "",
                              "polygon: vertices of the max-depth circle", {8.0, 1024.0},
                              &O::circle_segments));
    return s;
  }();
  return schema;
}

void PolygonMinerOptions::validate() const { io::checkRanges(polygonMinerOptionSchema(), *this); }

std::optional<FloorPolygon> floorPolygon(const Camera& camera,
                                         const Eigen::Isometry3d& world_from_camera,
                                         const Box& box_px, const PolygonMinerOptions& options) {
  const Eigen::Vector3d eye = world_from_camera.translation();
  if (eye.z() - options.floor_z_m < 1e-9) return std::nullopt;  // not above the floor
  const Frustum frustum = makeFrustum(camera, world_from_camera, box_px);
  // Start from the max-depth circle around the point below the camera …
  std::vector<Eigen::Vector2d> polygon;
  const int n = options.circle_segments;
  for (int i = 0; i < n; ++i) {
    const double angle = 2.0 * std::numbers::pi * i / n;
    polygon.emplace_back(eye.x() + options.max_depth_m * std::cos(angle),
                         eye.y() + options.max_depth_m * std::sin(angle));
  }
  // … and keep the floor points inside each of the box's four edge planes through the eye.
  for (std::size_t i = 0; i < 4 && polygon.size() >= 3; ++i) {
    const Eigen::Vector3d& normal = frustum.normals[i];
    const HalfPlane h{normal.x(), normal.y(), normal.z() * options.floor_z_m - normal.dot(eye)};
    polygon = clip(polygon, h);
  }
  if (polygon.size() < 3) return std::nullopt;
  FloorPolygon out;
  for (const auto& p : polygon) bg::append(out.outer(), FloorPoint(p.x(), p.y()));
  bg::append(out.outer(), FloorPoint(polygon.front().x(), polygon.front().y()));
  if (!(bg::area(out) > 1e-12)) return std::nullopt;
  return out;
}

std::vector<std::pair<std::size_t, std::size_t>> candidatePairs(
    const std::vector<FloorPolygon>& polygons, const std::vector<std::size_t>& frame_of,
    int min_frame_gap) {
  using Value = std::pair<FloorBox, std::size_t>;
  std::vector<Value> values;
  values.reserve(polygons.size());
  for (std::size_t i = 0; i < polygons.size(); ++i)
    values.emplace_back(bg::return_envelope<FloorBox>(polygons[i]), i);
  const bgi::rtree<Value, bgi::quadratic<16>> tree(values.begin(), values.end());
  const std::size_t gap = static_cast<std::size_t>(std::max(1, min_frame_gap));
  std::vector<std::pair<std::size_t, std::size_t>> out;
  std::vector<Value> hits;
  for (std::size_t i = 0; i < polygons.size(); ++i) {
    hits.clear();
    tree.query(bgi::intersects(values[i].first), std::back_inserter(hits));
    for (const Value& hit : hits) {
      const std::size_t j = hit.second;
      if (j <= i) continue;
      const std::size_t df =
          frame_of[i] > frame_of[j] ? frame_of[i] - frame_of[j] : frame_of[j] - frame_of[i];
      if (df >= gap) out.emplace_back(i, j);
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

Overlap overlap(const FloorPolygon& a, const FloorPolygon& b) {
  bg::model::multi_polygon<FloorPolygon> intersection;
  bg::intersection(a, b, intersection);
  Overlap o;
  o.intersection_m2 = bg::area(intersection);
  const double union_area = bg::area(a) + bg::area(b) - o.intersection_m2;
  o.iou = union_area > 0.0 ? o.intersection_m2 / union_area : 0.0;
  return o;
}

PolygonMiner::PolygonMiner(PolygonMinerOptions options) : options_(options) { options_.validate(); }

EpisodeMining PolygonMiner::mine(const Episode& episode, const MineRequest& /*request*/) const {
  std::vector<FloorPolygon> polygons;
  std::vector<std::size_t> frame_of;
  std::vector<const Detection*> owner;
  for (const Detection& d : episode.detections()) {
    const std::size_t frame = *episode.frameIndex(d.frame_id);
    const Frame& f = episode.frames()[frame];
    PolygonMinerOptions options = options_;
    options.floor_z_m = f.floorZ(options_.floor_z_m, options_.floor_below_body);
    auto polygon = floorPolygon(episode.camera(), episode.worldFromCamera(f), d.box_px, options);
    if (!polygon) continue;
    polygons.push_back(std::move(*polygon));
    frame_of.push_back(frame);
    owner.push_back(&d);
  }
  std::vector<Pair> pairs;
  for (const auto& [i, j] : candidatePairs(polygons, frame_of, options_.min_frame_gap)) {
    const Overlap o = overlap(polygons[i], polygons[j]);
    if (!(o.intersection_m2 > 0.0) || o.iou < options_.min_iou) continue;
    Pair p;
    p.anchor = owner[i]->id;
    p.positive = owner[j]->id;
    p.anchor_frame = owner[i]->frame_id;
    p.positive_frame = owner[j]->frame_id;
    p.score = o.iou;
    p.extra = o.intersection_m2;
    pairs.push_back(p);
  }
  EpisodeMining result;
  result.pairs = std::move(pairs);
  return result;
}

}  // namespace voxmatch::mining
