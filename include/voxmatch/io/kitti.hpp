#pragma once
// KITTI tracking import: labels (label_02), poses (OXTS as TUM, or ORB-SLAM3 3×4 camera
// poses) and the object-format calibration become one Episode of the left colour camera
// (image_02).
//
// Frames. Body = the OXTS/IMU frame (x forward, y left, z up). World = the body frame at
// frame 0. Rectified camera 0 ("rect0", x right, y down, z forward) is tied to the body by
//   rect0_from_imu = R0_rect · Tr_velo_to_cam · Tr_imu_to_velo   (each padded to 4×4).
// image_02 is rectified camera 2: P2 = K [I | t2] with K t2 = P2[:, 3], so
//   cam2_from_rect0 = translation(t2),
//   body_from_camera = inverse(rect0_from_imu) · inverse(cam2_from_rect0).
// ORB-SLAM3 poses give world_orb_from_rect0(i) with world_orb = rect0 at frame 0; they are
// re-expressed in the body frame as
//   world_from_body(i) = imu_from_rect0 · world_orb_from_rect0(i) · rect0_from_imu.
// Labels give 3D positions in rect0 of their frame: p_in_world = world_from_body(i) ·
// imu_from_rect0 · p_in_rect0.
//
// Reference: Geiger, Lenz, Urtasun, "Are we ready for Autonomous Driving? The KITTI Vision
// Benchmark Suite", CVPR 2012 (data under CC BY-NC-SA 3.0).

#include <Eigen/Geometry>
#include <filesystem>
#include <string>
#include <vector>

#include "voxmatch/core/camera.hpp"
#include "voxmatch/core/episode.hpp"
#include "voxmatch/core/trajectory.hpp"

namespace voxmatch::io {

struct KittiCalibration {
  Eigen::Matrix<double, 3, 4> P2 = Eigen::Matrix<double, 3, 4>::Zero();
  Eigen::Matrix3d R0_rect = Eigen::Matrix3d::Identity();
  Eigen::Matrix<double, 3, 4> Tr_velo_to_cam = Eigen::Matrix<double, 3, 4>::Zero();
  Eigen::Matrix<double, 3, 4> Tr_imu_to_velo = Eigen::Matrix<double, 3, 4>::Zero();

  /// R0_rect · Tr_velo_to_cam · Tr_imu_to_velo, rotation re-orthonormalised.
  [[nodiscard]] Eigen::Isometry3d rect0FromImu() const;
  /// translation(K⁻¹ · P2[:, 3]).
  [[nodiscard]] Eigen::Isometry3d cam2FromRect0() const;
  /// The image_02 camera: K = P2[:, :3], no distortion (KITTI images are rectified), and
  /// body_from_camera as in the file comment.
  [[nodiscard]] Camera camera(int width_px, int height_px) const;
};

/// Reads `P2`, `R0_rect`, `Tr_velo_to_cam` and `Tr_imu_to_velo` (`Tr_velo_cam` and
/// `Tr_imu_velo` spellings too) from an object-format calibration file; throws DataError
/// naming the file and line for a missing key or a malformed number.
[[nodiscard]] KittiCalibration readKittiCalibration(const std::filesystem::path& file);

struct KittiLabel {
  std::size_t line = 0;
  std::int64_t frame = 0;
  std::int64_t track_id = -1;
  std::string type;  ///< Car, Van, …, DontCare
  double truncated = 0.0;
  int occluded = 0;
  Box box_px;
  Eigen::Vector3d size_hwl_m = Eigen::Vector3d::Zero();  ///< height, width, length
  Eigen::Vector3d bottom_center_in_rect0 = Eigen::Vector3d::Zero();
  double rotation_y = 0.0;
};

/// Reads a label_02 file (17 fields per line, an 18th score field is tolerated). Throws
/// DataError for a wrong field count, a malformed number, a negative frame, or a box with
/// x2 <= x1 or y2 <= y1 on a labelled (not DontCare) object.
[[nodiscard]] std::vector<KittiLabel> readKittiLabels(const std::filesystem::path& file);

enum class KittiPoseSource { kOxts, kOrbSlam3 };

struct KittiImportOptions {
  std::filesystem::path labels;       ///< label_02/NNNN.txt
  std::filesystem::path poses;        ///< oxts_tum/NNNN.txt or orbslam3/NNNN.txt
  std::filesystem::path calibration;  ///< calib/<date>.txt
  KittiPoseSource pose_source = KittiPoseSource::kOxts;
  /// image_02 size; 1242×375 for the 2011_09_26 sequences.
  int image_width_px = 1242;
  int image_height_px = 375;
  /// Frame i gets timestamp i · frame_period_s (KITTI records at 10 Hz).
  double frame_period_s = 0.1;
  /// Keep only static objects (parked vehicles, standing people): tracks whose labelled
  /// 3D bottom centres, placed in the world with the reference poses, all lie within
  /// static_radius_m (horizontally) of their mean. Labels of other tracks are dropped.
  bool static_only = false;
  double static_radius_m = 1.0;
  /// OXTS (TUM) poses that decide which tracks are static — the reference, also when the
  /// episode's poses are ORB-SLAM3's, whose drift would move parked cars. Empty: `poses`
  /// (which must then be OXTS).
  std::filesystem::path reference_poses;

  /// Throws OptionError naming the field: image size must be positive, the period positive
  /// and finite, the paths non-empty, static_radius_m positive and finite, reference_poses
  /// given when static_only uses ORB-SLAM3 poses.
  void validate() const;
};

/// A track of a sequence, placed in the world.
struct KittiTrack {
  std::int64_t track_id = -1;
  std::string type;
  std::size_t labels = 0;
  /// Mean of the labelled 3D box centres (bottom centre raised by half the height) in the
  /// episode's world frame (its own pose source).
  Eigen::Vector3d center_in_world = Eigen::Vector3d::Zero();
  double height_m = 0.0;  ///< mean labelled height
  /// Largest horizontal distance of a labelled bottom centre from their mean, placed with the
  /// reference poses: ~0.1–0.5 m for parked cars (label noise), metres for moving ones.
  double spread_m = 0.0;
  bool is_static = false;  ///< spread_m ≤ static_radius_m
};

struct KittiSequence {
  Episode episode;
  /// One pose per frame, at the frames' timestamps.
  Trajectory trajectory;
  /// Every labelled track (not DontCare), by track id; with static_only, the kept ones.
  std::vector<KittiTrack> tracks;
};

/// Converts one sequence. Detections are the labels minus DontCare (minus moving tracks with
/// static_only), ids in file order from 0, score 1, label = type, object_id = track_id; frame i
/// is line i of the pose file. Throws
/// DataError for any file error, a label whose frame has no pose, a box that fails
/// checkDetection() for the image size, or an image size the calibration's K does not fit.
[[nodiscard]] KittiSequence importKittiSequence(const KittiImportOptions& options,
                                                std::string episode_id);

/// objects.csv content for the tracks (object_id,label,x,y,z,height with z the bottom:
/// centre z − height/2), as the simulator writes it; for static tracks, whose centre is a
/// place.
[[nodiscard]] std::string kittiObjectsCsv(const std::vector<KittiTrack>& tracks);

}  // namespace voxmatch::io
