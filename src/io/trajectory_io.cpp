#include "voxmatch/io/trajectory_io.hpp"

#include <array>
#include <sstream>

#include "voxmatch/core/error.hpp"
#include "voxmatch/core/transform.hpp"
#include "voxmatch/io/atomic_file.hpp"
#include "voxmatch/io/text.hpp"

namespace voxmatch::io {

Trajectory readTumTrajectory(const std::filesystem::path& file) {
  std::vector<double> timestamps_s;
  std::vector<Eigen::Isometry3d> world_from_body;
  forEachTextLine(file, [&](std::size_t number, std::string_view text) {
    std::array<std::string_view, 8> tokens;
    const std::size_t count = splitWhitespace(text, tokens);
    if (count != tokens.size()) {
      throw DataError(
          file, number,
          "expected 8 fields (timestamp tx ty tz qx qy qz qw), found " + std::to_string(count),
          std::string(text));
    }
    static constexpr const char* kNames[8] = {"timestamp", "tx", "ty", "tz",
                                              "qx",        "qy", "qz", "qw"};
    double v[8];
    for (std::size_t i = 0; i < 8; ++i) v[i] = parseDouble(tokens[i], file, number, kNames[i]);
    if (!timestamps_s.empty() && !(v[0] > timestamps_s.back())) {
      throw DataError(file, number, "timestamp not after the previous one", std::string(tokens[0]));
    }
    const auto rotation = quaternionFromXyzw(v[4], v[5], v[6], v[7]);
    if (!rotation) {
      const double norm = Eigen::Vector4d(v[4], v[5], v[6], v[7]).norm();
      throw DataError(file, number, "quaternion far from unit length",
                      "norm " + formatDouble(norm));
    }
    timestamps_s.push_back(v[0]);
    world_from_body.push_back(makeRigid(*rotation, Eigen::Vector3d(v[1], v[2], v[3])));
  });
  if (timestamps_s.empty()) throw DataError(file, 0, "no poses in trajectory");
  return {std::move(timestamps_s), std::move(world_from_body)};
}

std::string formatTumTrajectory(const Trajectory& trajectory) {
  std::ostringstream out;
  out << "# timestamp tx ty tz qx qy qz qw  (world_from_body)\n";
  for (std::size_t i = 0; i < trajectory.size(); ++i) {
    const Eigen::Isometry3d& pose = trajectory.poses()[i];
    const Eigen::Quaterniond q(pose.rotation());
    const Eigen::Vector3d t = pose.translation();
    out << formatDouble(trajectory.timestamps()[i]) << ' ' << formatDouble(t.x()) << ' '
        << formatDouble(t.y()) << ' ' << formatDouble(t.z()) << ' ' << formatDouble(q.x()) << ' '
        << formatDouble(q.y()) << ' ' << formatDouble(q.z()) << ' ' << formatDouble(q.w()) << '\n';
  }
  return out.str();
}

void writeTumTrajectory(const std::filesystem::path& file, const Trajectory& trajectory) {
  writeFileAtomically(file, formatTumTrajectory(trajectory));
}

std::vector<Eigen::Isometry3d> readKittiPoses(const std::filesystem::path& file) {
  std::vector<Eigen::Isometry3d> poses;
  for (const TextLine& line : readTextLines(file)) {
    const auto tokens = splitWhitespace(line.text);
    if (tokens.size() != 12) {
      throw DataError(file, line.number,
                      "expected 12 numbers (3x4 [R|t]), found " + std::to_string(tokens.size()),
                      line.text);
    }
    Eigen::Matrix<double, 3, 4> rt;
    for (int i = 0; i < 12; ++i) {
      rt(i / 4, i % 4) = parseDouble(tokens[static_cast<std::size_t>(i)], file, line.number,
                                     "pose entry " + std::to_string(i + 1));
    }
    const Eigen::Matrix3d r = rt.leftCols<3>();
    const double error = (r.transpose() * r - Eigen::Matrix3d::Identity()).norm();
    if (error > 1e-3 || r.determinant() <= 0.0) {
      throw DataError(file, line.number, "rotation block is not a rotation",
                      "|RtR - I| = " + formatDouble(error));
    }
    poses.push_back(rigidFromMatrix3x4(rt));
  }
  if (poses.empty()) throw DataError(file, 0, "no poses in file");
  return poses;
}

}  // namespace voxmatch::io
