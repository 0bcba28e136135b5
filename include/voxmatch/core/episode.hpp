#pragma once
// The data model: an Episode (one run of one agent in one home) holds the camera, the frames
// with their body poses, and the detections boxed in those frames.

#include <Eigen/Geometry>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "voxmatch/core/camera.hpp"
#include "voxmatch/core/id_index.hpp"
#include "voxmatch/core/ids.hpp"

namespace voxmatch {

/// Axis-aligned image box in pixels (x to the right, y down), x_min < x_max, y_min < y_max.
struct Box {
  double x_min = 0.0;
  double y_min = 0.0;
  double x_max = 0.0;
  double y_max = 0.0;

  [[nodiscard]] double width() const { return x_max - x_min; }
  [[nodiscard]] double height() const { return y_max - y_min; }
  [[nodiscard]] double area() const { return width() * height(); }
  [[nodiscard]] Eigen::Vector2d center() const {
    return {0.5 * (x_min + x_max), 0.5 * (y_min + y_max)};
  }
  bool operator==(const Box&) const = default;
};

struct Frame {
  FrameId id;
  double timestamp_s = 0.0;
  /// Body pose at timestamp_s (interpolated from the trajectory when read from a session).
  Eigen::Isometry3d world_from_body = Eigen::Isometry3d::Identity();
  /// Image file, relative to the session folder; std::nullopt when none was logged.
  std::optional<std::filesystem::path> image;

  /// The floor's height (world z) as seen from this frame: `floor_z_m` itself, or with
  /// `below_body` `floor_z_m` measured from the body origin, z(world_from_body) + floor_z_m —
  /// the road below a vehicle whose world frame is not level with the road over a drive.
  [[nodiscard]] double floorZ(double floor_z_m, bool below_body) const {
    return below_body ? floor_z_m + world_from_body.translation().z() : floor_z_m;
  }
};

struct Detection {
  DetectionId id;
  FrameId frame_id;
  Box box_px;
  double score = 1.0;
  std::string label;
  /// Ground truth when known: the physical object, or kFalsePositiveObject (-1).
  std::optional<ObjectId> object_id;
};

class Episode {
 public:
  Episode() = default;

  /// Takes frames in strictly increasing timestamp order and detections in any order.
  /// Throws std::invalid_argument when an invariant is broken: duplicate frame or detection
  /// ids, timestamps not strictly increasing, a detection of an unknown frame, an invalid
  /// camera, or ground truth on some detections but not on others.
  Episode(std::string id, Camera camera, std::vector<Frame> frames,
          std::vector<Detection> detections);

  [[nodiscard]] const std::string& id() const { return id_; }
  [[nodiscard]] const Camera& camera() const { return camera_; }
  [[nodiscard]] const std::vector<Frame>& frames() const { return frames_; }
  [[nodiscard]] const std::vector<Detection>& detections() const { return detections_; }

  /// Index into frames() of a frame id; std::nullopt when unknown. O(1).
  [[nodiscard]] std::optional<std::size_t> frameIndex(FrameId id) const;
  /// The frame of an id; throws std::out_of_range when unknown.
  [[nodiscard]] const Frame& frame(FrameId id) const;

  /// world_from_camera = world_from_body · body_from_camera for a frame.
  [[nodiscard]] Eigen::Isometry3d worldFromCamera(const Frame& frame) const {
    return frame.world_from_body * camera_.body_from_camera;
  }

  /// True when every detection carries an object_id (vacuously true without detections: a
  /// simulated or labelled episode in which nothing was seen still has ground truth).
  [[nodiscard]] bool hasGroundTruth() const { return has_ground_truth_; }

 private:
  std::string id_;
  Camera camera_;
  std::vector<Frame> frames_;
  std::vector<Detection> detections_;
  IdIndex<FrameId> frame_index_;
  bool has_ground_truth_ = false;
};

}  // namespace voxmatch
