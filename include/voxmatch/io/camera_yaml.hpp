#pragma once
// camera.yaml: intrinsics in ROS camera_info fields plus the body_from_camera extrinsic.
//
//   image_width: 640
//   image_height: 480
//   camera_matrix: {rows: 3, cols: 3, data: [fx, 0, cx, 0, fy, cy, 0, 0, 1]}
//   distortion_model: plumb_bob            # or none
//   distortion_coefficients: {rows: 1, cols: 5, data: [k1, k2, p1, p2, k3]}
//   body_from_camera:
//     translation: [x, y, z]               # metres, camera origin in the body frame
//     quaternion: [x, y, z, w]             # Hamilton, x y z w
//
// OpenCV FileStorage YAML (`%YAML:1.0`, `!!opencv-matrix` nodes, as written by OpenCV's
// calibration tools) is read too: `camera_matrix`, `distortion_coefficients`, `image_width`,
// `image_height`, and `body_from_camera` either as a 4×4 matrix or as the map above.

#include <filesystem>
#include <string>

#include "voxmatch/core/camera.hpp"

namespace voxmatch::io {

/// Reads either format (detected from the content). Throws DataError naming the file, the
/// line of the offending node (0 for OpenCV files, which do not report lines) and the value:
/// missing or malformed fields, a camera matrix that is not a valid K, an unknown distortion
/// model or the wrong number of coefficients, a quaternion far from unit length.
[[nodiscard]] Camera readCamera(const std::filesystem::path& file);

/// The ROS-style text above, with numbers written so that they read back exactly.
[[nodiscard]] std::string formatCamera(const Camera& camera);

/// Writes formatCamera() atomically.
void writeCamera(const std::filesystem::path& file, const Camera& camera);

}  // namespace voxmatch::io
