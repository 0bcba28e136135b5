#include "voxmatch/sim/coverage.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <queue>
#include <stdexcept>

#include "voxmatch/core/error.hpp"
#include "voxmatch/core/transform.hpp"
#include "voxmatch/io/text.hpp"

namespace voxmatch::sim {
namespace {

constexpr double kPi = std::numbers::pi;

double wrapAngle(double a) {
  while (a > kPi) a -= 2 * kPi;
  while (a < -kPi) a += 2 * kPi;
  return a;
}

}  // namespace

void CoverageOptions::validate() const {
  const auto positive = [](double v, const char* name, double max) {
    if (!std::isfinite(v) || !(v > 0.0) || v > max) {
      throw OptionError(name, "must be in (0, " + io::formatDouble(max) + "]", io::formatDouble(v));
    }
  };
  positive(robot_radius_m, "robot_radius_m", 1.0);
  positive(lane_spacing_m, "lane_spacing_m", 3.0);
  positive(speed_mps, "speed_mps", 3.0);
  positive(turn_rate_radps, "turn_rate_radps", 20.0);
  positive(grid_resolution_m, "grid_resolution_m", 0.25);
  if (!std::isfinite(clearance_m) || clearance_m < 0.0 || clearance_m > 1.0) {
    throw OptionError("clearance_m", "must be in [0, 1]", io::formatDouble(clearance_m));
  }
}

OccupancyGrid::OccupancyGrid(const Scene& scene, double resolution_m, double inflation_m)
    : origin_(scene.bounds.min()), resolution_(resolution_m) {
  const Eigen::Vector2d size = scene.bounds.sizes();
  nx_ = static_cast<int>(std::ceil(size.x() / resolution_m));
  ny_ = static_cast<int>(std::ceil(size.y() / resolution_m));
  free_.assign(static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_), 1);
  std::vector<OrientedBox> obstacles;
  for (const Wall& w : scene.walls) obstacles.push_back(w.box(scene.wall_height_m));
  for (const Furniture& f : scene.furniture) {
    if (!f.onLegs()) {
      obstacles.push_back(f.extent);
      continue;
    }
    for (const OrientedBox& part : f.parts) {
      if (part.z_min == 0.0) obstacles.push_back(part);  // legs
    }
  }
  for (const SceneObject& o : scene.objects) {
    for (const OrientedBox& part : o.parts) obstacles.push_back(part);
  }
  // A cell is free when its centre is farther than inflation + half a cell diagonal from
  // every obstacle, so that every point of a free cell keeps the full inflation.
  const double blocked_within = inflation_m + 0.5 * std::sqrt(2.0) * resolution_m;
  for (const OrientedBox& box : obstacles) {
    const double reach = box.radiusXY() + blocked_within;
    const auto [x0, y0] = cellOf(box.center_xy - Eigen::Vector2d(reach, reach));
    const auto [x1, y1] = cellOf(box.center_xy + Eigen::Vector2d(reach, reach));
    for (int iy = std::max(y0, 0); iy <= std::min(y1, ny_ - 1); ++iy) {
      for (int ix = std::max(x0, 0); ix <= std::min(x1, nx_ - 1); ++ix) {
        if (box.distanceXY(cellCenter(ix, iy)) < blocked_within) {
          free_[static_cast<std::size_t>(iy) * static_cast<std::size_t>(nx_) +
                static_cast<std::size_t>(ix)] = 0;
        }
      }
    }
  }
  // Nothing outside the rooms is free.
  for (int iy = 0; iy < ny_; ++iy) {
    for (int ix = 0; ix < nx_; ++ix) {
      if (scene.roomAt(cellCenter(ix, iy)) < 0) {
        free_[static_cast<std::size_t>(iy) * static_cast<std::size_t>(nx_) +
              static_cast<std::size_t>(ix)] = 0;
      }
    }
  }
  labelComponents();
}

void OccupancyGrid::labelComponents() {
  component_.assign(free_.size(), -1);
  std::vector<std::size_t> sizes;
  std::vector<std::size_t> queue;
  for (std::size_t start = 0; start < free_.size(); ++start) {
    if (!free_[start] || component_[start] >= 0) continue;
    const auto label = static_cast<std::int32_t>(sizes.size());
    std::size_t size = 0;
    queue.assign(1, start);
    component_[start] = label;
    while (!queue.empty()) {
      const std::size_t c = queue.back();
      queue.pop_back();
      ++size;
      const int cx = static_cast<int>(c % static_cast<std::size_t>(nx_));
      const int cy = static_cast<int>(c / static_cast<std::size_t>(nx_));
      const int next[4][2] = {{cx + 1, cy}, {cx - 1, cy}, {cx, cy + 1}, {cx, cy - 1}};
      for (const auto& n : next) {
        if (!cellFree(n[0], n[1])) continue;
        const std::size_t k = static_cast<std::size_t>(n[1]) * static_cast<std::size_t>(nx_) +
                              static_cast<std::size_t>(n[0]);
        if (component_[k] < 0) {
          component_[k] = label;
          queue.push_back(k);
        }
      }
    }
    sizes.push_back(size);
  }
  if (!sizes.empty()) {
    main_component_ =
        static_cast<std::int32_t>(std::max_element(sizes.begin(), sizes.end()) - sizes.begin());
  }
}

int OccupancyGrid::componentOf(int ix, int iy) const {
  if (!cellFree(ix, iy)) return -1;
  return component_[static_cast<std::size_t>(iy) * static_cast<std::size_t>(nx_) +
                    static_cast<std::size_t>(ix)];
}

bool OccupancyGrid::reachable(const Eigen::Vector2d& p_xy) const {
  const auto [ix, iy] = cellOf(p_xy);
  return main_component_ >= 0 && componentOf(ix, iy) == main_component_;
}

bool OccupancyGrid::cellFree(int ix, int iy) const {
  if (ix < 0 || iy < 0 || ix >= nx_ || iy >= ny_) return false;
  return free_[static_cast<std::size_t>(iy) * static_cast<std::size_t>(nx_) +
               static_cast<std::size_t>(ix)] != 0;
}

Eigen::Vector2d OccupancyGrid::cellCenter(int ix, int iy) const {
  return origin_ + resolution_ * Eigen::Vector2d(ix + 0.5, iy + 0.5);
}

std::pair<int, int> OccupancyGrid::cellOf(const Eigen::Vector2d& p) const {
  const Eigen::Vector2d c = (p - origin_) / resolution_;
  return {static_cast<int>(std::floor(c.x())), static_cast<int>(std::floor(c.y()))};
}

bool OccupancyGrid::isFree(const Eigen::Vector2d& p_xy) const {
  const auto [ix, iy] = cellOf(p_xy);
  return cellFree(ix, iy);
}

bool OccupancyGrid::segmentFree(const Eigen::Vector2d& a, const Eigen::Vector2d& b) const {
  const double length = (b - a).norm();
  const int steps = std::max(1, static_cast<int>(std::ceil(length / (0.25 * resolution_))));
  for (int i = 0; i <= steps; ++i) {
    if (!isFree(a + (b - a) * (static_cast<double>(i) / steps))) return false;
  }
  return true;
}

std::optional<Eigen::Vector2d> OccupancyGrid::nearestReachable(const Eigen::Vector2d& p,
                                                               double radius_m) const {
  const auto [cx, cy] = cellOf(p);
  const int r = static_cast<int>(std::ceil(radius_m / resolution_));
  std::optional<Eigen::Vector2d> best;
  double best_d = radius_m;
  for (int iy = cy - r; iy <= cy + r; ++iy) {
    for (int ix = cx - r; ix <= cx + r; ++ix) {
      if (main_component_ < 0 || componentOf(ix, iy) != main_component_) continue;
      const double d = (cellCenter(ix, iy) - p).norm();
      if (d <= best_d) {
        best_d = d;
        best = cellCenter(ix, iy);
      }
    }
  }
  return best;
}

std::optional<std::vector<Eigen::Vector2d>> OccupancyGrid::path(const Eigen::Vector2d& a,
                                                                const Eigen::Vector2d& b) const {
  if (!isFree(a) || !isFree(b)) return std::nullopt;
  if (segmentFree(a, b)) return std::vector<Eigen::Vector2d>{a, b};
  const auto [ax, ay] = cellOf(a);
  const auto [bx, by] = cellOf(b);
  if (componentOf(ax, ay) != componentOf(bx, by)) return std::nullopt;
  const auto index = [this](int x, int y) {
    return static_cast<std::size_t>(y) * static_cast<std::size_t>(nx_) +
           static_cast<std::size_t>(x);
  };
  const auto heuristic = [goal_x = bx, goal_y = by](int x, int y) {
    const double dx = std::abs(x - goal_x);
    const double dy = std::abs(y - goal_y);
    return (dx + dy) + (std::sqrt(2.0) - 2.0) * std::min(dx, dy);
  };
  std::vector<double> cost(free_.size(), std::numeric_limits<double>::infinity());
  std::vector<std::int32_t> parent(free_.size(), -1);
  using Entry = std::pair<double, std::int64_t>;  // (f, index) — ties broken by index
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  cost[index(ax, ay)] = 0.0;
  open.emplace(heuristic(ax, ay), static_cast<std::int64_t>(index(ax, ay)));
  bool found = false;
  while (!open.empty()) {
    const auto [f, current] = open.top();
    open.pop();
    const int cx = static_cast<int>(current % nx_);
    const int cy = static_cast<int>(current / nx_);
    if (cx == bx && cy == by) {
      found = true;
      break;
    }
    const double g = cost[static_cast<std::size_t>(current)];
    if (f > g + heuristic(cx, cy) + 1e-9) continue;  // stale entry
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        if ((dx == 0 && dy == 0) || !cellFree(cx + dx, cy + dy)) continue;
        if (dx != 0 && dy != 0 && (!cellFree(cx + dx, cy) || !cellFree(cx, cy + dy))) continue;
        const std::size_t n = index(cx + dx, cy + dy);
        const double step = (dx != 0 && dy != 0) ? std::sqrt(2.0) : 1.0;
        if (g + step < cost[n]) {
          cost[n] = g + step;
          parent[n] = static_cast<std::int32_t>(current);
          open.emplace(g + step + heuristic(cx + dx, cy + dy), static_cast<std::int64_t>(n));
        }
      }
    }
  }
  if (!found) return std::nullopt;
  std::vector<Eigen::Vector2d> cells;
  for (auto c = static_cast<std::int64_t>(index(bx, by)); c >= 0;
       c = parent[static_cast<std::size_t>(c)]) {
    cells.push_back(cellCenter(static_cast<int>(c % nx_), static_cast<int>(c / nx_)));
  }
  std::reverse(cells.begin(), cells.end());
  cells.front() = a;
  cells.back() = b;
  // Shortcut: from each kept point, jump to the farthest following point still in sight.
  std::vector<Eigen::Vector2d> out{a};
  std::size_t i = 0;
  while (i + 1 < cells.size()) {
    std::size_t j = i + 1;
    while (j + 1 < cells.size() && segmentFree(cells[i], cells[j + 1])) ++j;
    out.push_back(cells[j]);
    i = j;
  }
  return out;
}

std::vector<Eigen::Vector2d> planCoverage(const Scene& scene, const CoverageOptions& options) {
  options.validate();
  const double inflation = options.robot_radius_m + options.clearance_m;
  const OccupancyGrid grid(scene, options.grid_resolution_m, inflation);
  const double inset = inflation + 0.5 * options.grid_resolution_m + 0.05;

  // Goals in visiting order: per room, its wall loop, then its lanes.
  std::vector<Eigen::Vector2d> goals;
  for (const Room& room : scene.rooms) {
    const Eigen::Vector2d lo = room.bounds.min().array() + inset;
    const Eigen::Vector2d hi = room.bounds.max().array() - inset;
    if ((hi - lo).minCoeff() <= 0) continue;
    if (options.wall_following) {
      for (const Eigen::Vector2d& corner :
           {lo, Eigen::Vector2d(hi.x(), lo.y()), hi, Eigen::Vector2d(lo.x(), hi.y()), lo}) {
        goals.push_back(corner);
      }
    }
    const int axis = (hi - lo).x() >= (hi - lo).y() ? 0 : 1;  // lanes along the longer side
    const int across = 1 - axis;
    const int lanes =
        static_cast<int>(std::floor((hi[across] - lo[across]) / options.lane_spacing_m)) + 1;
    for (int k = 0; k < lanes; ++k) {
      const double c = lo[across] + k * options.lane_spacing_m;
      // Free intervals along the lane, in driving order (alternating direction).
      std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> intervals;
      const double step = options.grid_resolution_m;
      std::optional<Eigen::Vector2d> start;
      Eigen::Vector2d last = Eigen::Vector2d::Zero();
      for (double s = lo[axis]; s <= hi[axis] + 1e-9; s += step) {
        Eigen::Vector2d p;
        p[axis] = s;
        p[across] = c;
        if (grid.reachable(p)) {
          if (!start) start = p;
          last = p;
        } else if (start) {
          intervals.emplace_back(*start, last);
          start.reset();
        }
      }
      if (start) intervals.emplace_back(*start, last);
      if (k % 2 == 1) {
        std::reverse(intervals.begin(), intervals.end());
        for (auto& [a, b] : intervals) std::swap(a, b);
      }
      for (const auto& [a, b] : intervals) {
        goals.push_back(a);
        if ((b - a).norm() > 1e-9) goals.push_back(b);
      }
    }
  }

  // Visit the goals that can be reached, in order, joined by free paths.
  std::vector<Eigen::Vector2d> waypoints;
  for (const Eigen::Vector2d& goal : goals) {
    const auto target = grid.reachable(goal) ? std::optional<Eigen::Vector2d>(goal)
                                             : grid.nearestReachable(goal, 0.5);
    if (!target) continue;
    if (waypoints.empty()) {
      waypoints.push_back(*target);
      continue;
    }
    const auto leg = grid.path(waypoints.back(), *target);
    if (!leg) continue;  // unreachable pocket
    waypoints.insert(waypoints.end(), leg->begin() + 1, leg->end());
  }
  if (waypoints.empty()) throw std::runtime_error("coverage: the home has no free floor");
  // Drop repeated points.
  std::vector<Eigen::Vector2d> out{waypoints.front()};
  for (const auto& p : waypoints) {
    if ((p - out.back()).norm() > 1e-6) out.push_back(p);
  }
  return out;
}

Trajectory driveWaypoints(const std::vector<Eigen::Vector2d>& waypoints,
                          const CoverageOptions& options, double frame_rate_hz) {
  options.validate();
  if (waypoints.empty()) throw std::invalid_argument("driveWaypoints: no waypoints");
  if (!std::isfinite(frame_rate_hz) || !(frame_rate_hz > 0.0)) {
    throw std::invalid_argument("driveWaypoints: frame rate must be positive");
  }
  // Motion segments: (duration, start x, y, yaw, end x, y, yaw).
  struct Segment {
    double duration;
    Eigen::Vector3d from;
    Eigen::Vector3d to;  // x, y, yaw (yaw unwrapped: from + shortest turn)
  };
  std::vector<Segment> segments;
  double yaw = 0.0;
  if (waypoints.size() >= 2) {
    const Eigen::Vector2d d = waypoints[1] - waypoints[0];
    yaw = std::atan2(d.y(), d.x());
  }
  for (std::size_t i = 0; i + 1 < waypoints.size(); ++i) {
    const Eigen::Vector2d a = waypoints[i];
    const Eigen::Vector2d b = waypoints[i + 1];
    const Eigen::Vector2d d = b - a;
    if (d.norm() < 1e-9) continue;  // a repeated waypoint: no turn, no drive
    const double heading = std::atan2(d.y(), d.x());
    const double turn = wrapAngle(heading - yaw);
    if (std::abs(turn) > 1e-9) {
      segments.push_back({std::abs(turn) / options.turn_rate_radps,
                          Eigen::Vector3d(a.x(), a.y(), yaw),
                          Eigen::Vector3d(a.x(), a.y(), yaw + turn)});
      yaw += turn;
    }
    segments.push_back({d.norm() / options.speed_mps, Eigen::Vector3d(a.x(), a.y(), yaw),
                        Eigen::Vector3d(b.x(), b.y(), yaw)});
  }
  double total = 0.0;
  for (const auto& s : segments) total += s.duration;
  const auto frames = static_cast<std::size_t>(std::floor(total * frame_rate_hz)) + 1;
  std::vector<double> times;
  std::vector<Eigen::Isometry3d> poses;
  std::size_t k = 0;
  double segment_start = 0.0;
  for (std::size_t i = 0; i < frames; ++i) {
    const double t = static_cast<double>(i) / frame_rate_hz;
    while (k + 1 < segments.size() && t > segment_start + segments[k].duration) {
      segment_start += segments[k].duration;
      ++k;
    }
    Eigen::Vector3d pose(waypoints.front().x(), waypoints.front().y(), yaw);
    if (!segments.empty()) {
      const Segment& s = segments[k];
      const double alpha =
          s.duration > 0 ? std::clamp((t - segment_start) / s.duration, 0.0, 1.0) : 1.0;
      pose = s.from + alpha * (s.to - s.from);
    }
    times.push_back(t);
    poses.push_back(
        makeRigid(Eigen::Quaterniond(Eigen::AngleAxisd(pose.z(), Eigen::Vector3d::UnitZ())),
                  Eigen::Vector3d(pose.x(), pose.y(), 0.0)));
  }
  return {std::move(times), std::move(poses)};
}

}  // namespace voxmatch::sim
