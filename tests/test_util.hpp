#pragma once
// Helpers shared by the tests: temporary folders, file writing, and a small valid session
// that individual tests then break in one place.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "voxmatch/core/camera.hpp"
#include "voxmatch/core/error.hpp"

namespace voxmatch::test {

/// A 640×480 pinhole camera (no distortion) with focal length `f_px` and the principal point
/// at the image centre; body_from_camera the identity.
[[nodiscard]] Camera pinholeCamera(double f_px);

/// pinholeCamera(f_px) mounted `height_m` above the body origin, looking along body x (camera
/// z = body x, camera x = −body y, camera y = −body z).
[[nodiscard]] Camera forwardCamera(double f_px, double height_m);

/// A fresh folder under the system temp folder, removed with everything in it at scope end.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }
  [[nodiscard]] std::filesystem::path operator/(const std::string& name) const {
    return path_ / name;
  }

 private:
  std::filesystem::path path_;
};

void writeText(const std::filesystem::path& file, const std::string& content);
/// `text` with the first occurrence of `from` replaced by `to`; a test failure when absent.
[[nodiscard]] std::string replaced(std::string text, const std::string& from,
                                   const std::string& to);
[[nodiscard]] std::string readText(const std::filesystem::path& file);

/// The contents of a valid session: a 640×480 pinhole camera 10 cm above the body origin
/// looking along body x, a trajectory driving 1 m along world x over 1 s, frames 0–4 at
/// t = 0, 0.25, …, 1.0 s and six detections with ground truth.
struct SessionFiles {
  std::string camera_yaml;
  std::string trajectory_txt;
  std::string frames_csv;
  std::string detections_csv;
};
[[nodiscard]] SessionFiles validSessionFiles();

/// Writes the files into `folder` (created).
void writeSessionFiles(const std::filesystem::path& folder, const SessionFiles& files);

/// Path of the KITTI sequence 0000 example shipped in the repository.
[[nodiscard]] std::filesystem::path kittiExample();
/// Path of the shared KITTI tracking data (sequences 0000–0005), or empty when absent.
[[nodiscard]] std::filesystem::path sharedKitti();
/// Path of the shared ETH-80 image set, or empty when absent.
[[nodiscard]] std::filesystem::path sharedEth80();

/// A tiny image set in the layout of ETH-80 (views.csv, CATEGORY/INSTANCE/*.png), built in
/// `root`: the eight categories × `instances` instances (names CATEGORY1, CATEGORY2, …),
/// views at elevation 0 every 90° of azimuth and one from straight above, 16×16 px. The
/// object is the centre 8×8 square of the mask; its colour is viewColor(category, instance,
/// view); everything else is the cloth's pure blue (B 255, G 0, R 0).
void writeAppearanceFixture(const std::filesystem::path& root, int instances = 2);
/// The object's BGR colour in a fixture view (view 0–4 in the order azimuth 0, 90, 180, 270,
/// then above): no channel is above 200 in blue unless green or red is too.
[[nodiscard]] std::array<std::uint8_t, 3> viewColor(int category, int instance, int view);

/// The built voxmatch binary.
[[nodiscard]] std::filesystem::path voxmatchBinary();

/// What a run of the binary gave.
struct CliResult {
  int exit_code = -1;  ///< -1 when it did not exit normally
  std::string out;
  std::string err;
};

/// Runs `prefix voxmatch arguments` through the shell (prefix: a launcher such as mpirun, or
/// empty), stdout and stderr captured in files under `scratch`.
[[nodiscard]] CliResult runVoxmatch(const std::string& arguments, const TempDir& scratch,
                                    const std::string& prefix = "");

/// Expects `statement` to throw DataError whose what() contains `file_and_line` (for example
/// "detections.csv:3") and `message`.
#define EXPECT_DATA_ERROR(statement, file_and_line, message)          \
  do {                                                                \
    try {                                                             \
      statement;                                                      \
      ADD_FAILURE() << "expected DataError containing " << (message); \
    } catch (const ::voxmatch::DataError& e) {                        \
      EXPECT_THAT(e.what(), ::testing::HasSubstr(file_and_line));     \
      EXPECT_THAT(e.what(), ::testing::HasSubstr(message));           \
    }                                                                 \
  } while (false)

}  // namespace voxmatch::test
