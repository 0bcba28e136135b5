#include "guided_matching.hpp"

#include <algorithm>
#include <cmath>
#include <tuple>
#include <type_traits>

namespace voxmatch::calib::detail {
namespace {

// Whether a cuboid's predicted box — the observed edges moved by the whitened residuals `r` —
// comes within border_px + predicted_border_sigmas × σ of an image border
// (RefinerOptions::drop_predicted_truncated).
bool predictedNearBorder(const CuboidBoxResidual& residual, const std::array<double, 4>& r,
                         const Camera& camera, const RefinerOptions& o) {
  const double sigma = residual.model.sigma_px;
  const auto edge = [&](std::size_t i) { return residual.box[i] + sigma * r[i]; };
  return truncated({edge(0), edge(2), edge(1), edge(3)}, camera,
                   o.border_px + o.predicted_border_sigmas * sigma);
}

}  // namespace

// Guided matching: the detections (untruncated) whose box matches a landmark's prediction in
// its frame — the top and bottom centres with the floor residual, the centre without, within
// guided_gate in whitened RMS, and (cuboid model) its predicted box not near an image border —
// become that landmark's group, each detection and landmark taking its best match in a frame;
// the others become groups of one. For collect().
GuidedMatches guidedGroups(std::span<const Associations> associations, const Camera& camera,
                           const RefinerOptions& o, const Data& data, const Solution& s) {
  GuidedMatches matches;
  std::size_t next = s.landmarks.size();  // group ids of unmatched detections
  for (std::size_t episode = 0; episode < associations.size(); ++episode) {
    const Episode& e = *associations[episode].episode;
    std::vector<std::size_t> group(e.detections().size());
    std::vector<std::vector<std::size_t>> by_frame(e.frames().size());
    for (std::size_t d = 0; d < e.detections().size(); ++d) {
      group[d] = next++;
      by_frame[*e.frameIndex(e.detections()[d].frame_id)].push_back(d);
    }
    std::vector<std::size_t> landmarks;
    for (std::size_t l = 0; l < s.landmarks.size(); ++l) {
      if (data.landmark_episode[l] == episode) landmarks.push_back(l);
    }
    for (std::size_t f = 0; f < e.frames().size(); ++f) {
      const Frame& frame = e.frames()[f];
      std::vector<std::tuple<double, std::size_t, std::size_t>> candidates;  // rms, d, l
      std::vector<std::size_t> near_border;  // detections matching a landmark near a border
      for (const std::size_t d : by_frame[f]) {
        const Box& box = e.detections()[d].box_px;
        if (truncated(box, camera, o.border_px)) continue;
        Observation obs = observationOf(camera, frame, box, o);
        if (!s.knots.empty()) placeOnKnots(data, episode, frame.timestamp_s, obs);
        const Eigen::Vector3d eye = frame.world_from_body * s.t;
        for (const std::size_t l : landmarks) {
          const LandmarkVector& landmark = s.landmarks[l];
          obs.top_side = eye.z() < 2.0 * landmark.z() - obs.floor_z_m ? -1.0 : 1.0;
          // RMS of the whitened residual components.
          double squares = 0.0;
          int components = 0;
          bool ok = true;
          bool at_border = false;
          forEachResidual(obs, o, [&](const auto& residual) {
            using Residual = std::decay_t<decltype(residual)>;
            std::array<double, Residual::kSize> r;
            if (!ok || !evaluateOn(residual, obs, s, landmark.data(), r.data())) {
              ok = false;
              return;
            }
            for (const double v : r) squares += v * v;
            components += static_cast<int>(r.size());
            if constexpr (std::is_same_v<Residual, CuboidBoxResidual>) {
              at_border = o.drop_predicted_truncated && predictedNearBorder(residual, r, camera, o);
            }
          });
          if (!ok) continue;
          const double rms = std::sqrt(squares / components);
          if (rms >= o.guided_gate) continue;
          if (at_border) {
            near_border.push_back(d);
          } else {
            candidates.emplace_back(rms, d, l);
          }
        }
      }
      std::sort(candidates.begin(), candidates.end());
      std::vector<std::size_t> taken_detections, taken_landmarks;
      for (const auto& [rms, d, l] : candidates) {
        if (std::find(taken_detections.begin(), taken_detections.end(), d) !=
                taken_detections.end() ||
            std::find(taken_landmarks.begin(), taken_landmarks.end(), l) != taken_landmarks.end()) {
          continue;
        }
        taken_detections.push_back(d);
        taken_landmarks.push_back(l);
        group[d] = l;
      }
      std::sort(near_border.begin(), near_border.end());
      near_border.erase(std::unique(near_border.begin(), near_border.end()), near_border.end());
      for (const std::size_t d : near_border) {
        if (group[d] >= s.landmarks.size()) ++matches.near_border;  // left unmatched
      }
    }
    matches.groups.push_back(std::move(group));
  }
  return matches;
}

}  // namespace voxmatch::calib::detail
