#include "voxmatch/io/kitti.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "voxmatch/core/error.hpp"
#include "voxmatch/core/transform.hpp"
#include "voxmatch/io/session.hpp"
#include "voxmatch/io/text.hpp"
#include "voxmatch/io/trajectory_io.hpp"

namespace voxmatch::io {
namespace {

Eigen::Matrix4d padded(const Eigen::Matrix<double, 3, 4>& rt) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topRows<3>() = rt;
  return m;
}

}  // namespace

Eigen::Isometry3d KittiCalibration::rect0FromImu() const {
  Eigen::Matrix4d r0 = Eigen::Matrix4d::Identity();
  r0.topLeftCorner<3, 3>() = R0_rect;
  const Eigen::Matrix4d m = r0 * padded(Tr_velo_to_cam) * padded(Tr_imu_to_velo);
  return rigidFromMatrix3x4(m.topRows<3>());
}

Eigen::Isometry3d KittiCalibration::cam2FromRect0() const {
  const Eigen::Matrix3d k = P2.leftCols<3>();
  Eigen::Isometry3d cam2_from_rect0 = Eigen::Isometry3d::Identity();
  cam2_from_rect0.translation() = k.inverse() * P2.col(3);
  return cam2_from_rect0;
}

Camera KittiCalibration::camera(int width_px, int height_px) const {
  Camera camera;
  camera.width_px = width_px;
  camera.height_px = height_px;
  camera.K = P2.leftCols<3>();
  camera.distortion_model = DistortionModel::kNone;
  camera.body_from_camera = rect0FromImu().inverse() * cam2FromRect0().inverse();
  return camera;
}

KittiCalibration readKittiCalibration(const std::filesystem::path& file) {
  std::map<std::string, std::pair<std::size_t, std::vector<double>>> entries;
  for (const TextLine& line : readTextLines(file)) {
    const auto colon = line.text.find(':');
    if (colon == std::string::npos) {
      throw DataError(file, line.number, "expected `KEY: numbers`", line.text);
    }
    const std::string key = line.text.substr(0, colon);
    std::vector<double> values;
    for (const auto token : splitWhitespace(std::string_view(line.text).substr(colon + 1))) {
      values.push_back(parseDouble(token, file, line.number, key));
    }
    if (!entries.emplace(key, std::make_pair(line.number, std::move(values))).second) {
      throw DataError(file, line.number,
                      "key given twice (first on line " + std::to_string(entries[key].first) + ")",
                      key);
    }
  }
  const auto get = [&](std::initializer_list<const char*> keys, std::size_t count) {
    for (const char* key : keys) {
      const auto it = entries.find(key);
      if (it == entries.end()) continue;
      if (it->second.second.size() != count) {
        throw DataError(file, it->second.first,
                        std::string(key) + ": expected " + std::to_string(count) + " numbers",
                        std::to_string(it->second.second.size()));
      }
      return it->second.second;
    }
    throw DataError(file, 0, "missing calibration entry", *keys.begin());
  };
  KittiCalibration calib;
  const auto p2 = get({"P2"}, 12);
  const auto r0 = get({"R0_rect", "R_rect"}, 9);
  const auto velo = get({"Tr_velo_to_cam", "Tr_velo_cam"}, 12);
  const auto imu = get({"Tr_imu_to_velo", "Tr_imu_velo"}, 12);
  for (int i = 0; i < 12; ++i) {
    const auto u = static_cast<std::size_t>(i);
    calib.P2(i / 4, i % 4) = p2[u];
    calib.Tr_velo_to_cam(i / 4, i % 4) = velo[u];
    calib.Tr_imu_to_velo(i / 4, i % 4) = imu[u];
  }
  for (int i = 0; i < 9; ++i) calib.R0_rect(i / 3, i % 3) = r0[static_cast<std::size_t>(i)];
  if (!(calib.P2(0, 0) > 0.0 && calib.P2(1, 1) > 0.0 && calib.P2(2, 2) == 1.0)) {
    throw DataError(file, entries["P2"].first, "P2 does not hold a valid K");
  }
  return calib;
}

std::vector<KittiLabel> readKittiLabels(const std::filesystem::path& file) {
  std::vector<KittiLabel> labels;
  for (const TextLine& line : readTextLines(file)) {
    const auto t = splitWhitespace(line.text);
    if (t.size() != 17 && t.size() != 18) {
      throw DataError(file, line.number,
                      "expected 17 fields (frame track_id type truncated occluded alpha x1 y1 x2 "
                      "y2 h w l x y z rotation_y), found " +
                          std::to_string(t.size()),
                      line.text);
    }
    KittiLabel label;
    label.line = line.number;
    label.frame = parseInt(t[0], file, line.number, "frame");
    if (label.frame < 0) throw DataError(file, line.number, "negative frame", std::string(t[0]));
    label.track_id = parseInt(t[1], file, line.number, "track_id");
    label.type = std::string(t[2]);
    label.truncated = parseDouble(t[3], file, line.number, "truncated");
    const std::int64_t occluded = parseInt(t[4], file, line.number, "occluded");
    if (occluded < -1 || occluded > 3) {
      throw DataError(file, line.number, "occluded: must be -1, 0, 1, 2 or 3", std::string(t[4]));
    }
    label.occluded = static_cast<int>(occluded);
    label.box_px = {
        parseDouble(t[6], file, line.number, "x1"), parseDouble(t[7], file, line.number, "y1"),
        parseDouble(t[8], file, line.number, "x2"), parseDouble(t[9], file, line.number, "y2")};
    label.size_hwl_m = {parseDouble(t[10], file, line.number, "h"),
                        parseDouble(t[11], file, line.number, "w"),
                        parseDouble(t[12], file, line.number, "l")};
    label.bottom_center_in_rect0 = {parseDouble(t[13], file, line.number, "x"),
                                    parseDouble(t[14], file, line.number, "y"),
                                    parseDouble(t[15], file, line.number, "z")};
    label.rotation_y = parseDouble(t[16], file, line.number, "rotation_y");
    if (label.type != "DontCare") {
      const Box& b = label.box_px;
      if (!(b.x_max > b.x_min) || !(b.y_max > b.y_min)) {
        throw DataError(file, line.number, "box has x2 <= x1 or y2 <= y1",
                        std::string(t[6]) + " " + std::string(t[7]) + " " + std::string(t[8]) +
                            " " + std::string(t[9]));
      }
      if (label.track_id < 0) {
        throw DataError(file, line.number, "labelled object without a track_id", std::string(t[1]));
      }
    }
    labels.push_back(std::move(label));
  }
  return labels;
}

void KittiImportOptions::validate() const {
  if (labels.empty()) throw OptionError("labels", "path must be given");
  if (poses.empty()) throw OptionError("poses", "path must be given");
  if (calibration.empty()) throw OptionError("calibration", "path must be given");
  if (image_width_px <= 0 || image_height_px <= 0) {
    throw OptionError("image_size", "must be positive",
                      std::to_string(image_width_px) + "x" + std::to_string(image_height_px));
  }
  if (!std::isfinite(frame_period_s) || !(frame_period_s > 0.0)) {
    throw OptionError("frame_period_s", "must be positive", formatDouble(frame_period_s));
  }
  if (!std::isfinite(static_radius_m) || !(static_radius_m > 0.0)) {
    throw OptionError("static_radius_m", "must be positive", formatDouble(static_radius_m));
  }
  if (static_only && reference_poses.empty() && pose_source != KittiPoseSource::kOxts) {
    throw OptionError("reference_poses",
                      "static_only with ORB-SLAM3 poses needs the OXTS poses as reference");
  }
}

KittiSequence importKittiSequence(const KittiImportOptions& options, std::string episode_id) {
  options.validate();
  const KittiCalibration calib = readKittiCalibration(options.calibration);
  const Camera camera = calib.camera(options.image_width_px, options.image_height_px);
  try {
    camera.validate();
  } catch (const std::invalid_argument& e) {
    throw DataError(options.calibration, 0,
                    "invalid camera for image size " + std::to_string(options.image_width_px) +
                        "x" + std::to_string(options.image_height_px),
                    e.what());
  }
  const Eigen::Isometry3d rect0_from_imu = calib.rect0FromImu();

  std::vector<Eigen::Isometry3d> world_from_body;
  if (options.pose_source == KittiPoseSource::kOxts) {
    world_from_body = readTumTrajectory(options.poses).poses();
  } else {
    const Eigen::Isometry3d imu_from_rect0 = rect0_from_imu.inverse();
    for (const auto& world_orb_from_rect0 : readKittiPoses(options.poses)) {
      world_from_body.push_back(imu_from_rect0 * world_orb_from_rect0 * rect0_from_imu);
    }
  }

  std::vector<double> timestamps_s;
  std::vector<Frame> frames;
  for (std::size_t i = 0; i < world_from_body.size(); ++i) {
    // i / rate rather than i · period: 3 / 10.0 is 0.3, 3 · 0.1 is 0.30000000000000004.
    const double t_s = static_cast<double>(i) / (1.0 / options.frame_period_s);
    timestamps_s.push_back(t_s);
    frames.push_back({FrameId(static_cast<std::int64_t>(i)), t_s, world_from_body[i], {}});
  }

  std::vector<KittiLabel> labels;
  for (KittiLabel& label : readKittiLabels(options.labels)) {
    if (label.type == "DontCare") continue;
    if (static_cast<std::size_t>(label.frame) >= frames.size()) {
      throw DataError(
          options.labels, label.line,
          "frame has no pose (the pose file has " + std::to_string(frames.size()) + " lines)",
          std::to_string(label.frame));
    }
    labels.push_back(std::move(label));
  }

  // Tracks in the world: centres with the episode's poses, spread with the reference poses.
  const std::filesystem::path reference_file =
      options.reference_poses.empty() ? options.poses : options.reference_poses;
  const std::vector<Eigen::Isometry3d> reference_read =
      options.reference_poses.empty() ? std::vector<Eigen::Isometry3d>{}
                                      : readTumTrajectory(options.reference_poses).poses();
  const std::vector<Eigen::Isometry3d>& reference =
      options.reference_poses.empty() ? world_from_body : reference_read;
  const Eigen::Isometry3d imu_from_rect0 = rect0_from_imu.inverse();
  struct Sums {
    KittiTrack track;
    std::vector<Eigen::Vector2d> bottoms;
  };
  std::map<std::int64_t, Sums> by_track;
  for (const KittiLabel& label : labels) {
    const auto frame = static_cast<std::size_t>(label.frame);
    if (frame >= reference.size()) {
      throw DataError(reference_file, 0,
                      "frame has no reference pose (the file has " +
                          std::to_string(reference.size()) + " lines)",
                      std::to_string(label.frame));
    }
    Sums& s = by_track[label.track_id];
    s.track.track_id = label.track_id;
    s.track.type = label.type;
    ++s.track.labels;
    const Eigen::Vector3d centre_in_rect0 =
        label.bottom_center_in_rect0 - Eigen::Vector3d(0.0, 0.5 * label.size_hwl_m.x(), 0.0);
    s.track.center_in_world += world_from_body[frame] * imu_from_rect0 * centre_in_rect0;
    s.track.height_m += label.size_hwl_m.x();
    s.bottoms.push_back(
        (reference[frame] * imu_from_rect0 * label.bottom_center_in_rect0).head<2>());
  }
  std::vector<KittiTrack> tracks;
  std::set<std::int64_t> kept;
  for (auto& [id, s] : by_track) {
    const auto n = static_cast<double>(s.track.labels);
    s.track.center_in_world /= n;
    s.track.height_m /= n;
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (const auto& b : s.bottoms) mean += b / n;
    for (const auto& b : s.bottoms)
      s.track.spread_m = std::max(s.track.spread_m, (b - mean).norm());
    s.track.is_static = s.track.spread_m <= options.static_radius_m;
    if (options.static_only && !s.track.is_static) continue;
    kept.insert(id);
    tracks.push_back(s.track);
  }

  std::vector<Detection> detections;
  for (const KittiLabel& label : labels) {
    if (!kept.count(label.track_id)) continue;
    Detection d;
    d.id = DetectionId(static_cast<std::int64_t>(detections.size()));
    d.frame_id = FrameId(label.frame);
    d.box_px = label.box_px;
    d.score = 1.0;
    d.label = label.type;
    d.object_id = ObjectId(label.track_id);
    checkDetection({d, label.line, {}}, camera, ReadOptions{}, options.labels);
    detections.push_back(std::move(d));
  }
  return {Episode(std::move(episode_id), camera, std::move(frames), std::move(detections)),
          Trajectory(std::move(timestamps_s), std::move(world_from_body)), std::move(tracks)};
}

std::string kittiObjectsCsv(const std::vector<KittiTrack>& tracks) {
  std::string out = "object_id,label,x,y,z,height\n";
  for (const KittiTrack& t : tracks) {
    out += std::to_string(t.track_id) + "," + t.type + "," + formatDouble(t.center_in_world.x()) +
           "," + formatDouble(t.center_in_world.y()) + "," +
           formatDouble(t.center_in_world.z() - 0.5 * t.height_m) + "," + formatDouble(t.height_m) +
           "\n";
  }
  return out;
}

}  // namespace voxmatch::io
