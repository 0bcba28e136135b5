#include "problem.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <map>

#include "voxmatch/core/image_border.hpp"

namespace voxmatch::calib::detail {
namespace {

// Least-squares point closest to the rays c + s d (d unit); std::nullopt when ill-conditioned.
std::optional<Eigen::Vector3d> triangulate(const std::vector<Eigen::Vector3d>& centres,
                                           const std::vector<Eigen::Vector3d>& directions) {
  Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < centres.size(); ++i) {
    const Eigen::Matrix3d p =
        Eigen::Matrix3d::Identity() - directions[i] * directions[i].transpose();
    a += p;
    b += p * centres[i];
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(a);
  if (!(eigen.eigenvalues()(0) > 1e-4 * static_cast<double>(centres.size()))) return std::nullopt;
  return a.ldlt().solve(b);
}

}  // namespace

double sigmaOf(const Box& box, const RefinerOptions& o) {
  return o.sigma_px + o.sigma_box_fraction * std::hypot(box.width(), box.height());
}

bool truncated(const Box& box, const Camera& camera, double border_px) {
  return borderCut(box, camera, border_px).any();
}

// An observation of `box` in `frame` (landmark, top-edge side and knots left to the caller):
// the box centre, its top and bottom centres, σ, the floor under the object from this frame.
Observation observationOf(const Camera& camera, const Frame& frame, const Box& box,
                          const RefinerOptions& o) {
  Observation obs;
  const double sigma = sigmaOf(box, o);
  const double u = 0.5 * (box.x_min + box.x_max);
  obs.centre = makeObservationModel(camera, frame.world_from_body, box.center(), sigma);
  obs.top = makeObservationModel(camera, frame.world_from_body, {u, box.y_min}, sigma);
  obs.bottom = makeObservationModel(camera, frame.world_from_body, {u, box.y_max}, sigma);
  obs.box = {box.x_min, box.x_max, box.y_min, box.y_max};
  obs.floor_z_m = frame.floorZ(o.floor_z_m, o.floor_below_body);
  return obs;
}

// Landmarks are triangulated, and each observation's top-edge side decided, with the mounting
// `body_from_camera` (the logged one at first, the current estimate when rebuilt).
// A group id below `footprints.size()` takes its footprint (entries 3–5) from there (guided
// groups are numbered by the landmark they matched); the others start at 5 cm, heading 0.
Data collect(std::span<const Associations> associations, const Camera& camera,
             const RefinerOptions& o, const Eigen::Isometry3d& body_from_camera,
             const std::vector<LandmarkVector>& footprints) {
  Data data;
  if (o.model_drift) buildKnots(associations, o, data);
  const Eigen::Matrix3d k_inverse = camera.K.inverse();
  for (std::size_t episode_index = 0; episode_index < associations.size(); ++episode_index) {
    const Associations& a = associations[episode_index];
    const Episode& e = *a.episode;
    // Usable detections by group, in detection order (deterministic).
    std::map<std::size_t, std::vector<std::size_t>> by_group;
    for (std::size_t d = 0; d < e.detections().size(); ++d) {
      // (Ground truth, where a dataset has it, is not looked at: the refinement sees what a
      // fleet sees.)
      if (truncated(e.detections()[d].box_px, camera, o.border_px)) continue;
      by_group[a.group[d]].push_back(d);
    }
    for (const auto& [group, members] : by_group) {
      // One detection per frame: a group with two boxes in one frame is ambiguous there.
      std::map<std::size_t, int> per_frame;
      for (const std::size_t d : members) ++per_frame[*e.frameIndex(e.detections()[d].frame_id)];
      std::vector<std::size_t> used;
      for (const std::size_t d : members) {
        if (per_frame[*e.frameIndex(e.detections()[d].frame_id)] == 1) used.push_back(d);
      }
      if (static_cast<int>(used.size()) < o.min_observations) continue;
      std::vector<Eigen::Vector3d> centres, directions;
      Eigen::AlignedBox3d spread;
      for (const std::size_t d : used) {
        const Detection& det = e.detections()[d];
        const Eigen::Isometry3d world_from_camera =
            e.frame(det.frame_id).world_from_body * body_from_camera;
        const Eigen::Vector2d centre = camera.undistort(det.box_px.center());
        centres.push_back(world_from_camera.translation());
        directions.push_back(
            (world_from_camera.linear() * (k_inverse * centre.homogeneous())).normalized());
        spread.extend(centres.back());
      }
      if (spread.sizes().norm() < o.min_baseline_m) continue;
      const auto landmark = triangulate(centres, directions);
      if (!landmark) continue;
      bool in_front = true;
      for (std::size_t i = 0; i < centres.size(); ++i) {
        in_front = in_front && directions[i].dot(*landmark - centres[i]) > 0.0;
      }
      if (!in_front) continue;
      // Every observation must be evaluable at the start (Ceres stops when the first
      // evaluation fails): the centre and its floor point well in front of each camera.
      for (const std::size_t d : used) {
        const Detection& det = e.detections()[d];
        const Frame& f = e.frame(det.frame_id);
        const Eigen::Isometry3d camera_from_world =
            (f.world_from_body * body_from_camera).inverse();
        const Eigen::Vector3d floor_point(landmark->x(), landmark->y(),
                                          f.floorZ(o.floor_z_m, o.floor_below_body));
        in_front = in_front && (camera_from_world * *landmark).z() > 0.05 &&
                   (camera_from_world * floor_point).z() > 0.05;
      }
      if (!in_front) continue;
      const std::size_t index = data.landmarks.size();
      LandmarkVector initial;
      initial << landmark->x(), landmark->y(), landmark->z(), kInitialRadiusM,
          o.box_model == BoxModel::kCuboid ? kInitialRadiusM : 0.0, 0.0;
      if (group < footprints.size()) initial.tail<3>() = footprints[group].tail<3>();
      data.landmarks.push_back(initial);
      data.landmark_episode.push_back(episode_index);
      for (const std::size_t d : used) {
        const Detection& det = e.detections()[d];
        const Frame& frame = e.frame(det.frame_id);
        Observation obs = observationOf(camera, frame, det.box_px, o);
        obs.landmark = index;
        obs.detection = d;
        const double eye_z = (frame.world_from_body * body_from_camera).translation().z();
        obs.top_side = eye_z < 2.0 * landmark->z() - obs.floor_z_m ? -1.0 : 1.0;
        if (o.model_drift) placeOnKnots(data, episode_index, frame.timestamp_s, obs);
        data.observations.push_back(obs);
      }
    }
  }
  return data;
}

}  // namespace voxmatch::calib::detail
