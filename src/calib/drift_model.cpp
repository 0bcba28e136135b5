#include <cmath>

#include "problem.hpp"
#include "voxmatch/core/transform.hpp"

namespace voxmatch::calib::detail {
namespace {

double wrapAngle(double a) { return std::remainder(a, 2.0 * M_PI); }

}  // namespace

// Knots every drift_knot_interval_s (at least two per episode) and the priors between them.
void buildKnots(std::span<const Associations> associations, const RefinerOptions& o, Data& data) {
  for (const Associations& a : associations) {
    const Episode& e = *a.episode;
    EpisodeKnots k;
    k.first = data.knot_anchors.size();
    const double t0 = e.frames().empty() ? 0.0 : e.frames().front().timestamp_s;
    const double t1 = e.frames().empty() ? 0.0 : e.frames().back().timestamp_s;
    const auto intervals = std::max<std::size_t>(
        1, static_cast<std::size_t>(std::ceil((t1 - t0) / o.drift_knot_interval_s)));
    k.count = intervals + 1;
    k.t0_s = t0;
    k.step_s = t1 > t0 ? (t1 - t0) / static_cast<double>(intervals) : 1.0;
    data.episode_knots.push_back(k);
    // Anchor: the logged body position of the last frame at or before the knot.
    std::size_t frame = 0;
    std::vector<double> travelled(k.count, 0.0), turned(k.count, 0.0);
    for (std::size_t i = 0; i < k.count; ++i) {
      const double time = t0 + static_cast<double>(i) * k.step_s;
      while (frame + 1 < e.frames().size() && e.frames()[frame + 1].timestamp_s <= time + 1e-9) {
        ++frame;
      }
      const Eigen::Vector3d p =
          e.frames().empty() ? Eigen::Vector3d(Eigen::Vector3d::Zero())
                             : Eigen::Vector3d(e.frames()[frame].world_from_body.translation());
      data.knot_anchors.emplace_back(p.x(), p.y());
      data.knot_held.push_back(i == 0);
    }
    // Motion between consecutive knots.
    for (std::size_t f = 1; f < e.frames().size(); ++f) {
      const Frame& previous = e.frames()[f - 1];
      const Frame& current = e.frames()[f];
      const double mid = 0.5 * (previous.timestamp_s + current.timestamp_s);
      const auto interval = std::min<std::size_t>(
          k.count - 2, static_cast<std::size_t>(std::max(0.0, std::floor((mid - t0) / k.step_s))));
      travelled[interval] +=
          (current.world_from_body.translation() - previous.world_from_body.translation())
              .head<2>()
              .norm();
      turned[interval] += std::abs(
          wrapAngle(headingOf(current.world_from_body) - headingOf(previous.world_from_body)));
    }
    for (std::size_t i = 0; i + 1 < k.count; ++i) {
      KnotPrior prior;
      prior.a = k.first + i;
      prior.b = k.first + i + 1;
      prior.cost.anchor_a = data.knot_anchors[prior.a];
      prior.cost.anchor_b = data.knot_anchors[prior.b];
      prior.cost.sigma_m = o.drift_position_fraction * travelled[i] + 0.001;
      prior.cost.sigma_rad = o.drift_heading_deg_per_m * kDeg * travelled[i] +
                             o.drift_turn_fraction * turned[i] + 0.01 * kDeg;
      data.priors.push_back(prior);
    }
  }
}

// The knots a frame of episode `episode` at time_s lies between.
void placeOnKnots(const Data& data, std::size_t episode, double time_s, Observation& obs) {
  const EpisodeKnots& k = data.episode_knots[episode];
  const double u = std::clamp((time_s - k.t0_s) / k.step_s, 0.0, static_cast<double>(k.count - 1));
  const auto i = std::min<std::size_t>(k.count - 2, static_cast<std::size_t>(std::floor(u)));
  obs.knot_a = k.first + i;
  obs.knot_b = k.first + i + 1;
  obs.drift.alpha = std::clamp(u - static_cast<double>(i), 0.0, 1.0);
  obs.drift.anchor_a = data.knot_anchors[obs.knot_a];
  obs.drift.anchor_b = data.knot_anchors[obs.knot_b];
}

}  // namespace voxmatch::calib::detail
