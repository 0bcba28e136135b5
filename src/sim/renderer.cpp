#include "voxmatch/sim/renderer.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "voxmatch/sim/plot.hpp"
#include "voxmatch/sim/random.hpp"

namespace voxmatch::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kTile = 16;               // output samples per tile side, culled together
constexpr int kMaxSupersample = 2;      // samples per output pixel and axis, at most
constexpr double kLatticeCellPx = 8.0;  // rays are undistorted on cells at most this wide

// Sets `nodes` to the sample indices 0, step, 2 step, … and n − 1; always at least
// two nodes ({0, 0} for a single sample).
void latticeNodes(int n, int step, std::vector<int>& nodes) {
  nodes.clear();
  for (int i = 0; i < n - 1; i += step) nodes.push_back(i);
  nodes.push_back(n - 1);
  if (nodes.size() == 1) nodes.push_back(n - 1);
}

std::uint64_t mix(std::uint64_t x) {
  // splitmix64's finaliser: a fixed, portable bijection.
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// hash(a, b, c, d) = tail(head(a, b), c, d): the head can be computed once for many tails.
std::uint64_t hashHead(std::uint64_t a, std::int64_t b) {
  return mix(mix(a) ^ static_cast<std::uint64_t>(b));
}
std::uint64_t hashTail(std::uint64_t head, std::int64_t c, std::int64_t d) {
  return mix(mix(head ^ static_cast<std::uint64_t>(c)) ^ static_cast<std::uint64_t>(d));
}
std::uint64_t hash(std::uint64_t a, std::int64_t b, std::int64_t c = 0, std::int64_t d = 0) {
  return hashTail(hashHead(a, b), c, d);
}

// sin(2π turns) to within 0.06: a parabola per half period, for texture detail where the
// exact curve does not matter.
// std::floor for |x| < 2⁶², exactly, without the library call baseline x86-64 makes for it.
double floorOf(double x) {
  const auto t = static_cast<double>(static_cast<std::int64_t>(x));
  return t > x ? t - 1.0 : t;
}

// The distance from x to the nearest integer, in [0, 0.5].
double toNearestInteger(double x) {
  const double f = x - floorOf(x);
  return std::min(f, 1.0 - f);
}

double wave(double turns) {
  const double f = 2.0 * (turns - floorOf(turns + 0.5));  // in [−1, 1)
  return 4.0 * f * (1.0 - std::abs(f));
}

double unit(std::uint64_t h) { return static_cast<double>(h >> 11) * (1.0 / 9007199254740992.0); }

// The last lattice cell, plank, board or tile a floor texture hashed: neighbouring samples
// mostly fall in the same one, whose hashes are then looked up instead of recomputed. Local
// to one render call; the values are the same as without it.
struct FloorCache {
  struct Cell {  // a value-noise cell's four corner values
    std::uint64_t seed = 0;
    std::int64_t ix = 0, iy = 0;
    bool valid = false;
    double a = 0.0, b = 0.0, c = 0.0, d = 0.0;
  };
  struct Hashed {  // unit(hashTail(head, i, j))
    std::uint64_t head = 0;
    std::int64_t i = 0, j = 0;
    bool valid = false;
    double value = 0.0;
  };
  std::array<Cell, 2> noise;  // per noise layer of a material
  Hashed plank_offset, board_tone, tile_tone;
};

[[gnu::always_inline]] inline double hashedUnit(FloorCache::Hashed& memo, std::uint64_t head,
                                                std::int64_t i, std::int64_t j) {
  if (!memo.valid || memo.head != head || memo.i != i || memo.j != j) {
    memo = {head, i, j, true, unit(hashTail(head, i, j))};
  }
  return memo.value;
}

// Value noise on a square lattice of `cell` metres, smoothly interpolated, in [0, 1).
[[gnu::always_inline]] inline double valueNoise(std::uint64_t seed, double x, double y, double cell,
                                                FloorCache::Cell& memo) {
  const double gx = x / cell, gy = y / cell;
  const double fx = floorOf(gx), fy = floorOf(gy);
  const auto ix = static_cast<std::int64_t>(fx), iy = static_cast<std::int64_t>(fy);
  const double tx = gx - fx, ty = gy - fy;
  const double sx = tx * tx * (3 - 2 * tx), sy = ty * ty * (3 - 2 * ty);
  if (!memo.valid || memo.seed != seed || memo.ix != ix || memo.iy != iy) {
    const auto lattice = [seed](std::int64_t x, std::int64_t y) {
      return unit(mix(seed ^ (static_cast<std::uint64_t>(x) * 0x9e3779b97f4a7c15ULL) ^
                      (static_cast<std::uint64_t>(y) * 0xc2b2ae3d27d4eb4fULL)));
    };
    memo = {seed,
            ix,
            iy,
            true,
            lattice(ix, iy),
            lattice(ix + 1, iy),
            lattice(ix, iy + 1),
            lattice(ix + 1, iy + 1)};
  }
  const double a = memo.a, b = memo.b, c = memo.c, d = memo.d;
  return (a + (b - a) * sx) + ((c + (d - c) * sx) - (a + (b - a) * sx)) * sy;
}

Eigen::Vector3d bgr(double r, double g, double b) { return {b, g, r}; }

// A colour near `base`, each channel moved by up to ±spread.
Eigen::Vector3d vary(const Eigen::Vector3d& base, std::uint64_t h, double spread) {
  Eigen::Vector3d c = base;
  for (int k = 0; k < 3; ++k)
    c[k] += spread * (2.0 * unit(mix(h + static_cast<std::uint64_t>(k))) - 1.0);
  return c.cwiseMax(0.0).cwiseMin(1.0);
}

using FloorLook = SceneRenderer::FloorLook;
using FloorMaterial = FloorLook::Material;

FloorLook floorLook(std::uint64_t seed, int room) {
  const std::uint64_t h = hash(seed, 101, room);
  FloorLook look{};
  look.hash_head = hashHead(seed, room);
  const double pick = unit(h);
  look.material = pick < 0.45   ? FloorMaterial::kWood
                  : pick < 0.75 ? FloorMaterial::kTile
                                : FloorMaterial::kCarpet;
  look.along_x = unit(mix(h + 7)) < 0.5;
  look.tile_m = 0.3 + 0.3 * unit(mix(h + 8));
  switch (look.material) {
    case FloorMaterial::kWood:
      look.base = vary(bgr(0.58, 0.44, 0.31), mix(h + 1), 0.08);
      break;
    case FloorMaterial::kTile:
      look.base = vary(bgr(0.80, 0.78, 0.74), mix(h + 1), 0.15);
      break;
    case FloorMaterial::kCarpet:
      look.base = vary(bgr(0.50, 0.48, 0.50), mix(h + 1), 0.25);
      break;
  }
  return look;
}

[[gnu::always_inline]] inline Eigen::Vector3d floorColor(const FloorLook& look, std::uint64_t seed,
                                                         double x, double y, FloorCache& cache) {
  const std::uint64_t room_head = look.hash_head;
  switch (look.material) {
    case FloorMaterial::kWood: {
      const double u = look.along_x ? x : y;  // along the planks
      const double v = look.along_x ? y : x;
      constexpr double kPlank = 0.14;
      const double pv = v / kPlank;
      const auto plank = static_cast<std::int64_t>(floorOf(pv));
      const double offset = hashedUnit(cache.plank_offset, room_head, plank, 1) * 1.2;
      const double pu = (u + offset) / 1.2;
      const auto board = static_cast<std::int64_t>(floorOf(pu));
      const double tone = 0.85 + 0.3 * hashedUnit(cache.board_tone, room_head, plank, board);
      const double grain =
          1.0 + 0.04 * wave(v * 20.0 + 0.6 * wave((u * 5.0 + static_cast<double>(plank)) /
                                                  (2.0 * std::numbers::pi)));
      const double seam_v = toNearestInteger(pv) * kPlank;
      const double seam_u = toNearestInteger(pu) * 1.2;
      const double seam = (seam_v < 0.003 || seam_u < 0.003) ? 0.6 : 1.0;
      return look.base * (tone * grain * seam);
    }
    case FloorMaterial::kTile: {
      const double gx = x / look.tile_m, gy = y / look.tile_m;
      const double dx = toNearestInteger(gx) * look.tile_m;
      const double dy = toNearestInteger(gy) * look.tile_m;
      if (dx < 0.004 || dy < 0.004) return bgr(0.55, 0.55, 0.53);
      const double tone = 0.92 + 0.12 * hashedUnit(cache.tile_tone, room_head,
                                                   static_cast<std::int64_t>(floorOf(gx)),
                                                   static_cast<std::int64_t>(floorOf(gy)));
      return look.base * (tone * (0.97 + 0.06 * valueNoise(seed + 5, x, y, 0.05, cache.noise[0])));
    }
    case FloorMaterial::kCarpet: {
      const double fine = valueNoise(seed + 11, x, y, 0.012, cache.noise[0]);
      const double coarse = valueNoise(seed + 13, x, y, 0.08, cache.noise[1]);
      return look.base * (0.75 + 0.3 * fine + 0.2 * coarse);
    }
  }
  return look.base;
}

using Solid = SceneRenderer::Solid;

Solid makeSolid(const OrientedBox& box, const Eigen::Vector3d& color) {
  Solid solid;
  solid.color = color;
  solid.center = {box.center_xy.x(), box.center_xy.y(), 0.5 * (box.z_min + box.z_max)};
  solid.half = {box.half_extent.x(), box.half_extent.y(), 0.5 * (box.z_max - box.z_min)};
  solid.radius = solid.half.norm();
  solid.cos_yaw = std::cos(box.yaw);
  solid.sin_yaw = std::sin(box.yaw);
  return solid;
}

// A ray origin in a box's own frame, and the box's faces relative to it along each axis.
struct LocalOrigin {
  double o[3];
  double low[3], high[3];  // −half − o and half − o
};

LocalOrigin localOrigin(const Solid& box, const Eigen::Vector3d& origin) {
  const double c = box.cos_yaw, s = box.sin_yaw;
  const double ox = origin.x() - box.center.x(), oy = origin.y() - box.center.y();
  LocalOrigin local{{c * ox + s * oy, -s * ox + c * oy, origin.z() - box.center.z()}, {}, {}};
  for (int k = 0; k < 3; ++k) {
    local.low[k] = -box.half[k] - local.o[k];
    local.high[k] = box.half[k] - local.o[k];
  }
  return local;
}

// A bounding sphere as seen from the camera: its centre's offset from the camera and its
// distance, computed once per render for every tile's culling.
struct SphereFromCamera {
  Eigen::Vector3d offset;
  double distance;
  double radius;
};

SphereFromCamera sphereFromCamera(const Eigen::Vector3d& center, double radius,
                                  const Eigen::Vector3d& origin) {
  const Eigen::Vector3d offset = center - origin;
  return {offset, offset.norm(), radius};
}

// The distance from a point (in the box's frame) to the box: no ray from it hits the box
// nearer.
double distanceToBox(const Solid& box, const LocalOrigin& local) {
  double sum = 0.0;
  for (int k = 0; k < 3; ++k) {
    const double excess = std::max(0.0, std::abs(local.o[k]) - box.half[k]);
    sum += excess * excess;
  }
  return std::sqrt(sum);
}

// The face through which a ray enters a box: the axis of the box's frame and its side.
struct Face {
  int axis = 2;
  double sign = 1.0;
};

// The face's outward normal in the world frame.
Eigen::Vector3d faceNormal(const Solid& box, const Face& face) {
  const double c = box.cos_yaw, s = box.sin_yaw;
  Eigen::Vector3d n_local = Eigen::Vector3d::Zero();
  n_local[face.axis] = face.sign;
  return {c * n_local.x() - s * n_local.y(), s * n_local.x() + c * n_local.y(), n_local.z()};
}

// Slab intersection of the ray from `local` (the origin in the box's frame) along `dir`
// (world frame): the entry distance and the face it enters through (its normal, faceNormal,
// is wanted for the nearest box alone); false when the ray misses or starts inside.
bool entersSolid(const Solid& box, const LocalOrigin& local, const Eigen::Vector3d& dir,
                 double& t_out, Face& face_out) {
  const double c = box.cos_yaw, s = box.sin_yaw;
  const double d[3] = {c * dir.x() + s * dir.y(), -s * dir.x() + c * dir.y(), dir.z()};
  double t_near = -kInf, t_far = kInf;
  Face face{-1, 0.0};
  for (int k = 0; k < 3; ++k) {
    if (std::abs(d[k]) < 1e-15) {
      if (std::abs(local.o[k]) > box.half[k]) return false;
      continue;
    }
    const double inverse = 1.0 / d[k];
    const double t1 = local.low[k] * inverse, t2 = local.high[k] * inverse;
    const bool swapped = t1 > t2;  // entering through the +half face
    const double enter = swapped ? t2 : t1, leave = swapped ? t1 : t2;
    if (enter > t_near) {
      t_near = enter;
      face = {k, swapped ? 1.0 : -1.0};
    }
    t_far = std::min(t_far, leave);
    if (t_near > t_far) return false;
  }
  if (face.axis < 0 || t_near <= 0.0) return false;
  face_out = face;
  t_out = t_near;
  return true;
}

// The viewing ray (camera frame, z = 1) through a distorted pixel: Newton's method on the
// plumb_bob model from `start` (the ideal point of a nearby pixel, moved by the two pixels'
// offset) or else from the distorted point, checked by reprojection; where it has not
// converged to 1e-6 px (strong distortion far from the centre), the camera's own
// undistortion (OpenCV's iteration, to convergence).
Eigen::Vector3d rayThrough(const Camera& camera, const Intrinsics& in, const Eigen::Vector2d& px,
                           const Eigen::Vector2d* start = nullptr) {
  const double xd = (px.x() - in.cx) / in.fx, yd = (px.y() - in.cy) / in.fy;
  if (!in.distorted) return {xd, yd, 1.0};
  const auto& [k1, k2, p1, p2, k3] = in.k;
  double x = start ? start->x() : xd, y = start ? start->y() : yd;
  for (int i = 0; i < 12; ++i) {
    const double r2 = x * x + y * y;
    const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
    const double d_radial = k1 + r2 * (2.0 * k2 + 3.0 * r2 * k3);  // d radial / d r²
    const double fx = x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x) - xd;
    const double fy = y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y - yd;
    const double jxx = radial + 2.0 * x * x * d_radial + 2.0 * p1 * y + 6.0 * p2 * x;
    const double jxy = 2.0 * x * y * d_radial + 2.0 * p1 * x + 2.0 * p2 * y;
    const double jyy = radial + 2.0 * y * y * d_radial + 6.0 * p1 * y + 2.0 * p2 * x;
    const double det = jxx * jyy - jxy * jxy;  // the Jacobian is symmetric
    if (!(std::abs(det) > 1e-12)) break;
    const double step_x = (jyy * fx - jxy * fy) / det, step_y = (jxx * fy - jxy * fx) / det;
    x -= step_x;
    y -= step_y;
    if (std::abs(step_x) + std::abs(step_y) < 1e-14) break;
  }
  const Eigen::Vector2d back = projectIntrinsics<double>(in, Eigen::Vector3d(x, y, 1.0));
  if (std::isfinite(back.x()) && std::isfinite(back.y()) && (back - px).norm() < 1e-6) {
    return {x, y, 1.0};
  }
  const Eigen::Vector2d ideal = camera.undistort(px);
  return {(ideal.x() - in.cx) / in.fx, (ideal.y() - in.cy) / in.fy, 1.0};
}

double shade(const Eigen::Vector3d& normal) {
  static const Eigen::Vector3d kLight = Eigen::Vector3d(0.35, 0.55, 0.76).normalized();
  return 0.55 + 0.45 * std::max(0.0, normal.dot(kLight)) + 0.1 * std::abs(normal.z());
}

Eigen::Vector3d rgbOf(const std::array<std::uint8_t, 3>& c) {
  return Eigen::Vector3d(c[0], c[1], c[2]) / 255.0;
}

// An impostor as set up for one camera position.
struct Billboard {
  const ObjectView* view;
  Eigen::Vector3d center, normal, right, up;
  double px_per_metre;
  double distance;  // from the camera to the centre, along the normal
  double col_mid, row_mid;
  double col_low, col_high, row_low, row_high;  // the mask's tight bound, view px
};

Billboard billboard(const SceneRenderer::Impostor& impostor,
                    const Eigen::Vector3d& camera_in_world) {
  Billboard b{};
  const OrientedBox& box = impostor.object->extent;
  b.center = impostor.center;
  Eigen::Vector3d to_camera = camera_in_world - b.center;
  b.distance = to_camera.norm();
  if (to_camera.norm() < 1e-9) to_camera = Eigen::Vector3d::UnitX();
  b.normal = to_camera.normalized();
  // The camera's direction in the object's frame picks the view.
  const double c = impostor.cos_yaw, s = impostor.sin_yaw;
  const Eigen::Vector3d local(c * to_camera.x() + s * to_camera.y(),
                              -s * to_camera.x() + c * to_camera.y(), to_camera.z());
  b.view = &impostor.instance->views[impostor.instance->nearestView(local)];
  Eigen::Vector3d right = Eigen::Vector3d::UnitZ().cross(b.normal);
  if (right.norm() < 1e-9) right = Eigen::Vector3d(-s, c, 0.0);  // looking straight down
  b.right = right.normalized();
  b.up = b.normal.cross(b.right);
  // The object's extent across and up the view, against the mask's longer side.
  const Eigen::Vector2d axis_x(c, s), axis_y(-s, c);
  const Eigen::Vector2d right_xy = b.right.head<2>();
  const double across = 2.0 * (box.half_extent.x() * std::abs(right_xy.dot(axis_x)) +
                               box.half_extent.y() * std::abs(right_xy.dot(axis_y)));
  const double elevation = std::asin(std::clamp(b.normal.z(), -1.0, 1.0));
  const Eigen::Vector2d depth_xy = b.normal.head<2>().norm() > 1e-9
                                       ? Eigen::Vector2d(b.normal.head<2>().normalized())
                                       : Eigen::Vector2d(axis_x);
  const double depth = 2.0 * (box.half_extent.x() * std::abs(depth_xy.dot(axis_x)) +
                              box.half_extent.y() * std::abs(depth_xy.dot(axis_y)));
  const double height = box.z_max - box.z_min;
  const double vertical = height * std::cos(elevation) + depth * std::abs(std::sin(elevation));
  const PixelRect& m = b.view->mask_bounds;
  const double metres_per_px = std::max(across, vertical) / std::max(m.width, m.height);
  b.px_per_metre = 1.0 / metres_per_px;
  b.col_mid = m.x + 0.5 * m.width;
  b.row_mid = m.y + 0.5 * m.height;
  b.col_low = m.x;
  b.col_high = m.x + m.width;
  b.row_low = m.y;
  b.row_high = m.y + m.height;
  return b;
}

// The view's column and row (px) where the ray from the camera along `dir` meets the
// billboard's plane at t · dir.
double viewColumn(const Billboard& b, const Eigen::Vector3d& dir, double t) {
  return b.col_mid + t * dir.dot(b.right) * b.px_per_metre;
}
double viewRow(const Billboard& b, const Eigen::Vector3d& dir, double t) {
  return b.row_mid - t * dir.dot(b.up) * b.px_per_metre;
}

// Where the ray meets the billboard on the object's mask, and the view's pixel there (B, G, R).
bool hitBillboard(const Billboard& b, const Eigen::Vector3d& dir, double& t_out,
                  const std::uint8_t*& texel_out) {
  // The plane through the centre facing the camera (normal towards it, right and up in the
  // plane): the ray meets it at t = distance / −(dir · normal), and the centre's offset from
  // the camera has no component along right or up.
  const double denom = dir.dot(b.normal);
  if (denom > -1e-12) return false;
  const double t = -b.distance / denom;
  if (!(t > 0.0)) return false;
  // Outside the mask's bound the mask is 0.
  const double col = viewColumn(b, dir, t);
  if (!(col >= b.col_low && col < b.col_high)) return false;
  const double row = viewRow(b, dir, t);
  if (!(row >= b.row_low && row < b.row_high)) return false;
  const int ci = static_cast<int>(col), ri = static_cast<int>(row);
  if (b.view->mask.at(ci, ri) == 0) return false;
  const Image& im = b.view->image;
  texel_out =
      im.pixels.data() + (static_cast<std::size_t>(ri) * static_cast<std::size_t>(im.width) +
                          static_cast<std::size_t>(ci)) *
                             static_cast<std::size_t>(im.channels);
  t_out = t;
  return true;
}

// True when no ray in the cone of `nodes` (world-frame directions, those with `use` set)
// meets the billboard's mask: every node meets its plane in front of the camera, and the
// bounding rectangle of where they meet it (which holds where every ray of their convex cone
// meets it) lies off the mask's bound.
bool missesBillboard(const Billboard& b, const std::vector<Eigen::Vector3d>& nodes,
                     const std::vector<char>& use) {
  constexpr double kSlack = 1e-3;  // view px, for rounding between nodes and rays
  double col_min = kInf, col_max = -kInf, row_min = kInf, row_max = -kInf;
  for (std::size_t k = 0; k < nodes.size(); ++k) {
    if (!use[k]) continue;
    const Eigen::Vector3d& n = nodes[k];
    const double denom = n.dot(b.normal);
    if (!(denom < -1e-12 * n.norm())) return false;
    const double t = -b.distance / denom;
    const double col = viewColumn(b, n, t);
    const double row = viewRow(b, n, t);
    col_min = std::min(col_min, col);
    col_max = std::max(col_max, col);
    row_min = std::min(row_min, row);
    row_max = std::max(row_max, row);
  }
  return col_max < b.col_low - kSlack || col_min > b.col_high + kSlack ||
         row_max < b.row_low - kSlack || row_min > b.row_high + kSlack;
}

}  // namespace

Photometric framePhotometric(std::uint64_t seed, int home_index, std::int64_t frame_index) {
  Rng rng = Rng::forStream(hash(seed, 0x70686f746fLL, home_index),
                           static_cast<std::uint64_t>(frame_index));
  const auto clamped = [&](double sigma) {
    return std::exp(std::clamp(rng.normal(0.0, sigma), -2.0 * sigma, 2.0 * sigma));
  };
  Photometric p;
  p.exposure = clamped(0.1);
  for (int k = 0; k < 3; ++k) p.white_balance[k] = clamped(0.03);
  return p;
}

SceneRenderer::SceneRenderer(const Scene& scene, const AppearanceLibrary* library,
                             std::uint64_t texture_seed)
    : scene_(scene), library_(library), texture_seed_(texture_seed) {
  const auto add = [&](const OrientedBox& box, const Eigen::Vector3d& color) {
    solids_.push_back(makeSolid(box, color));
  };
  for (std::size_t i = 0; i < scene.walls.size(); ++i) {
    add(scene.walls[i].box(scene.wall_height_m),
        vary(bgr(0.86, 0.84, 0.80), hash(texture_seed, 201, static_cast<std::int64_t>(i)), 0.08));
  }
  for (std::size_t i = 0; i < scene.furniture.size(); ++i) {
    const Furniture& f = scene.furniture[i];
    Eigen::Vector3d base;
    switch (f.type) {
      case FurnitureType::kSofa:
        base = bgr(0.35, 0.40, 0.55);
        break;
      case FurnitureType::kBed:
        base = bgr(0.80, 0.78, 0.85);
        break;
      case FurnitureType::kCabinet:
        base = bgr(0.55, 0.40, 0.28);
        break;
      case FurnitureType::kTable:
      case FurnitureType::kChair:
        base = bgr(0.45, 0.32, 0.22);
        break;
    }
    const Eigen::Vector3d color =
        vary(base, hash(texture_seed, 301, static_cast<std::int64_t>(i)), 0.15);
    for (const OrientedBox& part : f.parts) add(part, color);
  }
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const SceneObject& object = scene.objects[i];
    const AppearanceInstance* instance =
        library && object.appearance ? library->find(object.appearance->instance) : nullptr;
    if (instance) {
      Impostor impostor;
      impostor.object = &object;
      impostor.instance = instance;
      const OrientedBox& box = object.extent;
      impostor.center = {box.center_xy.x(), box.center_xy.y(), 0.5 * (box.z_min + box.z_max)};
      impostor.cos_yaw = std::cos(box.yaw);
      impostor.sin_yaw = std::sin(box.yaw);
      // The billboard's mask spans max(across, vertical) along its longer side, with across
      // at most 2 (hx + hy) and vertical at most the height plus that: half the diagonal of
      // a square of that side bounds every mask pixel's distance from the centre.
      const double footprint = 2.0 * (box.half_extent.x() + box.half_extent.y());
      impostor.radius = std::numbers::sqrt2 * 0.5 * (footprint + (box.z_max - box.z_min)) * 1.001;
      impostors_.push_back(impostor);
    } else {
      for (const OrientedBox& part : object.parts)
        add(part, rgbOf(classColor(object.object_class)));
    }
  }
  for (const Room& room : scene.rooms) looks_.push_back(floorLook(texture_seed, room.id));
  for (const Room& room : scene.rooms) {
    const Eigen::AlignedBox2d& r = room.bounds;
    bool alone = !r.isEmpty();
    for (const Room& other : scene.rooms) {
      const Eigen::AlignedBox2d& q = other.bounds;
      if (&other == &room || q.isEmpty()) continue;
      alone &= !(q.min().x() < r.max().x() && q.max().x() > r.min().x() &&
                 q.min().y() < r.max().y() && q.max().y() > r.min().y());
    }
    room_alone_.push_back(alone);
  }
  for (const FalsePositiveSite& site : scene.false_positive_sites) {
    Rug rug;
    rug.center_xy = site.extent.center_xy;
    rug.half = site.extent.half_extent;
    rug.cos_yaw = std::cos(site.extent.yaw);
    rug.sin_yaw = std::sin(site.extent.yaw);
    const std::uint64_t h = hash(texture_seed, 401, site.id);
    for (int k = 0; k < 3; ++k)
      rug.tint[k] = 0.2 * (2.0 * unit(mix(h + static_cast<std::uint64_t>(k))) - 1.0);
    rugs_.push_back(rug);
  }
}

Image SceneRenderer::render(const Camera& camera, const Eigen::Isometry3d& world_from_camera,
                            const Box& window_px, int out_width, int out_height,
                            const Photometric& photometric) const {
  const double win_w = window_px.x_max - window_px.x_min;
  const double win_h = window_px.y_max - window_px.y_min;
  if (!std::isfinite(win_w) || !std::isfinite(win_h) || !std::isfinite(window_px.x_min) ||
      !std::isfinite(window_px.y_min) || !(win_w > 0.0) || !(win_h > 0.0)) {
    throw std::invalid_argument("render window must be finite and not empty");
  }
  if (out_width < 1 || out_height < 1 || out_width > 4096 || out_height > 4096) {
    throw std::invalid_argument("render output size must be 1-4096 px per side");
  }
  // One sample per output pixel, two per axis where the window holds two or more image
  // pixels per output pixel.
  const int ss_x = std::clamp(static_cast<int>(win_w / out_width), 1, kMaxSupersample);
  const int ss_y = std::clamp(static_cast<int>(win_h / out_height), 1, kMaxSupersample);
  const Eigen::Vector3d origin = world_from_camera.translation();
  const Eigen::Matrix3d rotation = world_from_camera.linear();
  const Intrinsics intrinsics = camera.intrinsics();

  // Billboards face the camera; each is set up when a tile first may see it.
  std::vector<Billboard> boards(impostors_.size());
  std::vector<char> board_ready(impostors_.size(), 0);

  Image out(out_width, out_height, 3);
  const double image_w = camera.width_px, image_h = camera.height_px;
  const int samples_w = out_width * ss_x, samples_h = out_height * ss_y;
  const double step_x = win_w / samples_w, step_y = win_h / samples_h;
  const int lattice_step =
      std::clamp(static_cast<int>(kLatticeCellPx / std::max(step_x, step_y)), 1, kTile * ss_x);
  std::vector<double> xs, ys;  // the tile's sample positions, image px
  std::vector<char> column_inside, row_inside;
  std::vector<std::size_t> column_cell;  // lattice cell of each column, and the weight along it
  std::vector<double> column_weight;
  std::vector<Eigen::Vector3d> row_nodes;  // the lattice interpolated to one row
  std::vector<Eigen::Vector3d> lattice;
  std::vector<char> node_needed;
  std::vector<Eigen::Vector3d> colors;  // per sample, BGR in [0, 255]
  struct Candidate {
    double nearest;  // no hit can be nearer than this
    const Solid* solid;
    const LocalOrigin* local;  // the camera in the solid's frame
    const Billboard* board;
  };
  std::vector<int> nodes_x, nodes_y;
  // Per solid, for every tile: the camera in its frame, its distance to the solid, and the
  // offset and distance from the camera to its centre; per impostor the last two.
  std::vector<LocalOrigin> local_origins;
  std::vector<double> solid_distances;
  std::vector<SphereFromCamera> solid_spheres, impostor_spheres;
  local_origins.reserve(solids_.size());
  solid_distances.reserve(solids_.size());
  solid_spheres.reserve(solids_.size());
  for (const Solid& solid : solids_) {
    local_origins.push_back(localOrigin(solid, origin));
    solid_distances.push_back(distanceToBox(solid, local_origins.back()));
    solid_spheres.push_back(sphereFromCamera(solid.center, solid.radius, origin));
  }
  impostor_spheres.reserve(impostors_.size());
  for (const Impostor& impostor : impostors_) {
    impostor_spheres.push_back(sphereFromCamera(impostor.center, impostor.radius, origin));
  }
  FloorCache floor_cache;
  int last_room = -1;
  std::vector<Candidate> candidates;
  // Sample positions along one axis of the tile, and whether each is within the image; true
  // when any is.
  const auto axisSamples = [](int first, int count, double start, double step, double limit,
                              std::vector<double>& at, std::vector<char>& within) {
    at.resize(static_cast<std::size_t>(count));
    within.resize(static_cast<std::size_t>(count));
    bool any = false;
    for (int i = 0; i < count; ++i) {
      const auto k = static_cast<std::size_t>(i);
      at[k] = start + (first + i + 0.5) * step;
      within[k] = at[k] >= 0.0 && at[k] <= limit;
      any |= within[k] != 0;
    }
    return any;
  };
  // The colour (BGR in [0, 255]) the ray from the camera along `d` (unit, world frame)
  // sees, testing the tile's candidates in order.
  // (Inlined into the sample loop: a call per sample costs more than the shading's tests.)
  const auto shadeRay = [&](const Eigen::Vector3d& d) __attribute__((always_inline))
                            ->Eigen::Vector3d {
    double best = kInf;
    bool floor = false, ceiling = false;
    if (d.z() < -1e-12) {
      best = -origin.z() / d.z();
      floor = best > 0.0;
      if (!floor) best = kInf;
    } else if (d.z() > 1e-12) {
      best = (scene_.wall_height_m - origin.z()) / d.z();
      ceiling = best > 0.0;
      if (!ceiling) best = kInf;
    }
    const Solid* hit_solid = nullptr;
    const Billboard* hit_board = nullptr;
    Face hit_face;
    const std::uint8_t* board_texel = nullptr;
    for (const Candidate& c : candidates) {
      if (c.nearest >= best) break;
      double t = 0.0;
      if (c.solid) {
        Face face;
        if (entersSolid(*c.solid, *c.local, d, t, face) && t < best) {
          best = t;
          hit_solid = c.solid;
          hit_face = face;
          hit_board = nullptr;
        }
      } else {
        const std::uint8_t* texel = nullptr;
        if (hitBillboard(*c.board, d, t, texel) && t < best) {
          best = t;
          hit_board = c.board;
          hit_solid = nullptr;
          board_texel = texel;
        }
      }
    }
    if (hit_board) return Eigen::Vector3d(board_texel[0], board_texel[1], board_texel[2]);
    Eigen::Vector3d color(0.1, 0.1, 0.1);  // nothing at all: past the home's walls
    if (hit_solid) {
      color = hit_solid->color * shade(faceNormal(*hit_solid, hit_face));
    } else if (floor) {
      const Eigen::Vector2d p = origin.head<2>() + best * d.head<2>();
      // The room of the last floor sample, when the point is strictly inside a room that no
      // other meets; otherwise the scene's lookup.
      const bool same_room =
          last_room >= 0 && room_alone_[static_cast<std::size_t>(last_room)] && [&] {
            const Eigen::AlignedBox2d& r = scene_.rooms[static_cast<std::size_t>(last_room)].bounds;
            return p.x() > r.min().x() && p.x() < r.max().x() && p.y() > r.min().y() &&
                   p.y() < r.max().y();
          }();
      const int room = same_room ? last_room : scene_.roomAt(p);
      last_room = room;
      if (room >= 0) {
        color = floorColor(looks_[static_cast<std::size_t>(room)], texture_seed_, p.x(), p.y(),
                           floor_cache);
        for (const Rug& rug : rugs_) {
          const Eigen::Vector2d o = p - rug.center_xy;
          const double lx = rug.cos_yaw * o.x() + rug.sin_yaw * o.y();
          const double ly = -rug.sin_yaw * o.x() + rug.cos_yaw * o.y();
          if (std::abs(lx) > rug.half.x() || std::abs(ly) > rug.half.y()) continue;
          const bool stripe = std::fmod(std::abs(lx + ly), 0.06) < 0.03;
          color = stripe ? Eigen::Vector3d(color * 0.55)
                         : Eigen::Vector3d((color + rug.tint).cwiseMax(0.0).cwiseMin(1.0));
        }
      } else {
        color = bgr(0.3, 0.3, 0.3);
      }
    } else if (ceiling) {
      color = bgr(0.93, 0.93, 0.92);
    }
    return color * 255.0;
  };
  const bool supersampled = ss_x * ss_y > 1;
  // An output pixel from its colour (BGR in [0, 255]), through the frame's photometry.
  const auto writePixel = [&](std::uint8_t* pixel, const Eigen::Vector3d& color) {
    for (int ch = 0; ch < 3; ++ch) {
      const double v = color[ch] * photometric.exposure * photometric.white_balance[ch];
      // Round half up (v ≥ 0).
      pixel[ch] = static_cast<std::uint8_t>(std::min(v, 255.0) + 0.5);
    }
  };
  const int tile_w = kTile * ss_x, tile_h = kTile * ss_y;
  for (int ty = 0; ty < samples_h; ty += tile_h) {
    for (int tx = 0; tx < samples_w; tx += tile_w) {
      const int nx = std::min(tile_w, samples_w - tx), ny = std::min(tile_h, samples_h - ty);
      const std::size_t n = static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny);
      // A sample is inside the image area [0, width] × [0, height] (as Camera::contains)
      // when its row and its column are.
      const bool any_column =
          axisSamples(tx, nx, window_px.x_min, step_x, image_w, xs, column_inside);
      const bool any_row = axisSamples(ty, ny, window_px.y_min, step_y, image_h, ys, row_inside);
      // Supersamples are averaged from `colors`, where samples outside the image stay black;
      // single samples go straight to the output, where they are black already.
      if (supersampled) {
        const bool all_inside =
            std::all_of(column_inside.begin(), column_inside.end(),
                        [](char c) { return c != 0; }) &&
            std::all_of(row_inside.begin(), row_inside.end(), [](char c) { return c != 0; });
        if (all_inside) {
          colors.resize(n);
        } else {
          colors.assign(n, Eigen::Vector3d::Zero());
        }
      }
      if (any_column && any_row) {
        // Undistorted rays on a lattice of every lattice_step-th sample (and the tile's last),
        // rotated to the world and bilinearly interpolated between (rotation and interpolation
        // commute). Cells span at most kLatticeCellPx = 8 image px (where samples are closer
        // than that), over which the distortion is smooth: an interpolated ray reprojects
        // within 0.005 px for the demo camera's lens (k1 = −0.04) and 0.07 px for a strong one
        // (k1 = −0.25) (benchmarks/lattice_error.py).
        latticeNodes(nx, lattice_step, nodes_x);
        latticeNodes(ny, lattice_step, nodes_y);
        const std::size_t w = nodes_x.size(), h = nodes_y.size();
        // Nodes farther outside the image than a lattice cell serve outside samples only.
        const double reach = lattice_step * std::max(step_x, step_y) + 1.0;
        lattice.resize(w * h);
        node_needed.resize(w * h);
        Eigen::Vector3d axis = Eigen::Vector3d::Zero();
        for (std::size_t b = 0; b < h; ++b) {
          // Newton starts from the row's previous node.
          bool have_previous = false;
          Eigen::Vector2d previous_px = Eigen::Vector2d::Zero();
          Eigen::Vector2d previous_ideal = Eigen::Vector2d::Zero();
          for (std::size_t a = 0; a < w; ++a) {
            const Eigen::Vector2d p(xs[static_cast<std::size_t>(nodes_x[a])],
                                    ys[static_cast<std::size_t>(nodes_y[b])]);
            const bool needed = p.x() > -reach && p.y() > -reach && p.x() < image_w + reach &&
                                p.y() < image_h + reach;
            node_needed[b * w + a] = needed;
            if (!needed) {
              lattice[b * w + a] = Eigen::Vector3d::UnitZ();
              have_previous = false;
              continue;
            }
            const Eigen::Vector2d start =
                previous_ideal + Eigen::Vector2d((p.x() - previous_px.x()) / intrinsics.fx,
                                                 (p.y() - previous_px.y()) / intrinsics.fy);
            const Eigen::Vector3d ray =
                rayThrough(camera, intrinsics, p, have_previous ? &start : nullptr);
            have_previous = true;
            previous_px = p;
            previous_ideal = ray.head<2>();
            lattice[b * w + a] = rotation * ray;
            axis += lattice[b * w + a].normalized();
          }
        }
        // Every ray of an inside sample is a normalised convex combination of needed nodes,
        // so the cone around `axis` that holds the nodes holds the rays (cones are convex).
        axis.normalize();
        double cos_half = 1.0;
        for (std::size_t k = 0; k < lattice.size(); ++k) {
          if (node_needed[k]) cos_half = std::min(cos_half, lattice[k].normalized().dot(axis));
        }
        const double half_angle = std::acos(std::clamp(cos_half, -1.0, 1.0)) + 1e-6;
        const double cos_cone = std::cos(half_angle), sin_cone = std::sin(half_angle);
        // Cull by bounding sphere against the tile's cone of rays: the sphere, seen at angle
        // α = asin(r / d), meets the cone when the angle θ between its centre and the axis is
        // at most half_angle + α, that is cos θ ≥ cos(half_angle + α) (when that sum is below
        // π; above it, always).
        const auto inCone = [&](const SphereFromCamera& sphere) {
          if (sphere.distance <= sphere.radius) return true;
          const double sin_a = sphere.radius / sphere.distance;
          const double cos_a = std::sqrt(1.0 - sin_a * sin_a);
          const double cos_sum = cos_cone * cos_a - sin_cone * sin_a;
          const double sin_sum = sin_cone * cos_a + cos_cone * sin_a;
          if (sin_sum < 0.0) return true;  // half_angle + α past π
          return sphere.offset.dot(axis) >= sphere.distance * cos_sum - 1e-9 * sphere.distance;
        };
        // The surfaces this tile's rays may meet, nearest possible hit first, so that a ray
        // stops testing once the next can only be farther than what it has hit.
        candidates.clear();
        // The tile's pyramid of rays (when its corner samples lie in the image): a box wholly
        // outside one of its four sides cannot be hit; walls, whose bounding spheres are
        // metres wide, are mostly culled by this. The corner samples are lattice nodes.
        const bool pyramid = column_inside.front() && column_inside.back() && row_inside.front() &&
                             row_inside.back();
        std::array<Eigen::Vector3d, 4> sides;
        bool sides_valid = pyramid;
        if (pyramid) {
          const std::array<Eigen::Vector3d, 4> corner = {
              lattice[0].normalized(), lattice[w - 1].normalized(),
              lattice[(h - 1) * w + w - 1].normalized(), lattice[(h - 1) * w].normalized()};
          for (std::size_t c = 0; c < 4; ++c) {
            Eigen::Vector3d side = corner[c].cross(corner[(c + 1) % 4]);
            if (side.dot(axis) < 0.0) side = -side;
            sides_valid &= side.norm() > 1e-12;
            sides[c] = side.normalized();
          }
        }
        const auto outsidePyramid = [&](const Solid& box, const SphereFromCamera& sphere) {
          if (!sides_valid) return false;
          const double slack = 1e-3 * sphere.distance + 1e-6;
          for (const Eigen::Vector3d& side : sides) {
            const double extent =
                std::abs(side.x() * box.cos_yaw + side.y() * box.sin_yaw) * box.half.x() +
                std::abs(-side.x() * box.sin_yaw + side.y() * box.cos_yaw) * box.half.y() +
                std::abs(side.z()) * box.half.z();
            if (side.dot(sphere.offset) + extent < -slack) return true;
          }
          return false;
        };
        for (std::size_t i = 0; i < solids_.size(); ++i) {
          if (inCone(solid_spheres[i]) && !outsidePyramid(solids_[i], solid_spheres[i])) {
            candidates.push_back({solid_distances[i], &solids_[i], &local_origins[i], nullptr});
          }
        }
        for (std::size_t b = 0; b < impostors_.size(); ++b) {
          if (!inCone(impostor_spheres[b])) continue;
          if (!board_ready[b]) {
            boards[b] = billboard(impostors_[b], origin);
            board_ready[b] = 1;
          }
          if (missesBillboard(boards[b], lattice, node_needed)) continue;
          // The billboard faces the camera through its centre: no ray meets its plane nearer
          // than the centre's distance.
          candidates.push_back({boards[b].distance, nullptr, nullptr, &boards[b]});
        }
        // Insertion sort: a handful of candidates, equal bounds kept in the order above.
        for (std::size_t a = 1; a < candidates.size(); ++a) {
          for (std::size_t b = a; b > 0 && candidates[b].nearest < candidates[b - 1].nearest; --b) {
            std::swap(candidates[b], candidates[b - 1]);
          }
        }
        column_cell.resize(static_cast<std::size_t>(nx));
        column_weight.resize(static_cast<std::size_t>(nx));
        for (int i = 0; i < nx; ++i) {
          const std::size_t a =
              static_cast<std::size_t>(std::min(i / lattice_step, static_cast<int>(w) - 2));
          column_cell[static_cast<std::size_t>(i)] = a;
          column_weight[static_cast<std::size_t>(i)] =
              static_cast<double>(i - nodes_x[a]) / std::max(1, nodes_x[a + 1] - nodes_x[a]);
        }
        row_nodes.resize(w);
        for (int j = 0; j < ny; ++j) {
          if (!row_inside[static_cast<std::size_t>(j)]) continue;
          const std::size_t b =
              static_cast<std::size_t>(std::min(j / lattice_step, static_cast<int>(h) - 2));
          const double v =
              static_cast<double>(j - nodes_y[b]) / std::max(1, nodes_y[b + 1] - nodes_y[b]);
          for (std::size_t a = 0; a < w; ++a) {
            row_nodes[a] = (1 - v) * lattice[b * w + a] + v * lattice[(b + 1) * w + a];
          }
          // This row's first output pixel, when samples are output pixels.
          std::uint8_t* const pixel_row = supersampled ? nullptr : &out.at(tx, ty + j, 0);
          for (int i = 0; i < nx; ++i) {
            if (!column_inside[static_cast<std::size_t>(i)]) continue;
            const std::size_t a = column_cell[static_cast<std::size_t>(i)];
            const double u = column_weight[static_cast<std::size_t>(i)];
            const Eigen::Vector3d& left = row_nodes[a];
            const Eigen::Vector3d& right = row_nodes[a + 1];
            const double x = (1 - u) * left.x() + u * right.x();
            const double y = (1 - u) * left.y() + u * right.y();
            const double z = (1 - u) * left.z() + u * right.z();
            const double length = std::sqrt(x * x + y * y + z * z);
            const Eigen::Vector3d d(x / length, y / length, z / length);
            const Eigen::Vector3d color = shadeRay(d);
            if (supersampled) {
              colors[static_cast<std::size_t>(j * nx + i)] = color;
            } else {
              writePixel(pixel_row + 3 * i, color);
            }
          }
        }
      }
      if (!supersampled) continue;
      // Average the supersamples of each output pixel of this tile.
      for (int j = 0; j < ny; j += ss_y) {
        std::uint8_t* pixel = &out.at(tx / ss_x, (ty + j) / ss_y, 0);
        for (int i = 0; i < nx; i += ss_x, pixel += 3) {
          Eigen::Vector3d sum = Eigen::Vector3d::Zero();
          for (int b = 0; b < ss_y; ++b) {
            for (int a = 0; a < ss_x; ++a) {
              sum += colors[static_cast<std::size_t>((j + b) * nx + i + a)];
            }
          }
          writePixel(pixel, sum / (ss_x * ss_y));
        }
      }
    }
  }
  return out;
}

Image SceneRenderer::renderFrame(const Camera& camera, const Eigen::Isometry3d& world_from_camera,
                                 const Photometric& photometric) const {
  return render(
      camera, world_from_camera,
      Box{0.0, 0.0, static_cast<double>(camera.width_px), static_cast<double>(camera.height_px)},
      camera.width_px, camera.height_px, photometric);
}

Image renderCrop(const SceneRenderer& renderer, const Camera& camera,
                 const Eigen::Isometry3d& world_from_camera, const Box& box,
                 const io::CropOptions& options, const Photometric& photometric) {
  const Box window = io::cropWindow(box, options.margin);
  const double side = window.x_max - window.x_min;
  const int native = std::clamp(static_cast<int>(std::lround(side)), 1, options.size_px);
  const Image rendered =
      renderer.render(camera, world_from_camera, window, native, native, photometric);
  if (native == options.size_px) return rendered;
  return io::cutCrop(rendered,
                     Box{0.0, 0.0, static_cast<double>(native), static_cast<double>(native)},
                     options.size_px);
}

}  // namespace voxmatch::sim
