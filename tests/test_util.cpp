#include "test_util.hpp"

#include "voxmatch/io/image_io.hpp"

#include "voxmatch/core/transform.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <sstream>

namespace voxmatch::test {

Camera pinholeCamera(double f_px) {
  Camera c;
  c.width_px = 640;
  c.height_px = 480;
  c.K << f_px, 0, 320, 0, f_px, 240, 0, 0, 1;
  return c;
}

Camera forwardCamera(double f_px, double height_m) {
  Camera c = pinholeCamera(f_px);
  c.body_from_camera =
      makeRigid(Eigen::Quaterniond(0.5, -0.5, 0.5, -0.5), Eigen::Vector3d(0, 0, height_m));
  return c;
}

TempDir::TempDir() {
  static std::atomic<int> counter{0};
  path_ = std::filesystem::temp_directory_path() /
          ("voxmatch_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
  std::filesystem::remove_all(path_);
  std::filesystem::create_directories(path_);
}

TempDir::~TempDir() {
  std::error_code ignored;
  std::filesystem::remove_all(path_, ignored);
}

void writeText(const std::filesystem::path& file, const std::string& content) {
  std::filesystem::create_directories(file.parent_path());
  std::ofstream out(file, std::ios::binary);
  out << content;
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at == std::string::npos) return text;
  return text.replace(at, from.size(), to);
}

std::string readText(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

SessionFiles validSessionFiles() {
  SessionFiles f;
  // body x forward, y left, z up; camera z forward = body x, camera x right = body -y,
  // camera y down = body -z: the rotation body_from_camera has quaternion
  // (x, y, z, w) = (-0.5, 0.5, -0.5, 0.5).
  f.camera_yaml =
      "image_width: 640\n"
      "image_height: 480\n"
      "camera_matrix:\n"
      "  rows: 3\n"
      "  cols: 3\n"
      "  data: [320, 0, 320, 0, 320, 240, 0, 0, 1]\n"
      "distortion_model: plumb_bob\n"
      "distortion_coefficients:\n"
      "  rows: 1\n"
      "  cols: 5\n"
      "  data: [0.01, -0.002, 0.0005, -0.0003, 0.0001]\n"
      "body_from_camera:\n"
      "  translation: [0.1, 0, 0.1]\n"
      "  quaternion: [-0.5, 0.5, -0.5, 0.5]\n";
  f.trajectory_txt =
      "# timestamp tx ty tz qx qy qz qw\n"
      "0 0 0 0 0 0 0 1\n"
      "0.5 0.5 0 0 0 0 0 1\n"
      "1.0 1.0 0 0 0 0 0.0998334 0.9950042\n";
  f.frames_csv =
      "frame_id,timestamp,image\n"
      "0,0,images/000000.png\n"
      "1,0.25,images/000001.png\n"
      "2,0.5,images/000002.png\n"
      "3,0.75,images/000003.png\n"
      "4,1.0,images/000004.png\n";
  f.detections_csv =
      "detection_id,frame_id,x_min,y_min,x_max,y_max,score,label,object_id\n"
      "0,0,100,200,150,260,0.9,sock,3\n"
      "1,1,110,205,165,270,0.8,sock,3\n"
      "2,1,400,300,460,380,0.7,shoe,4\n"
      "3,2,420,310,490,400,0.95,shoe,4\n"
      "4,3,10,10,30,40,0.3,cable,-1\n"
      "5,4,200,220,260,300,0.6,sock,3\n";
  return f;
}

void writeSessionFiles(const std::filesystem::path& folder, const SessionFiles& files) {
  std::filesystem::create_directories(folder);
  writeText(folder / "camera.yaml", files.camera_yaml);
  writeText(folder / "trajectory.txt", files.trajectory_txt);
  writeText(folder / "frames.csv", files.frames_csv);
  writeText(folder / "detections.csv", files.detections_csv);
}

std::filesystem::path kittiExample() {
  return std::filesystem::path(VOXMATCH_SOURCE_DIR) / "examples" / "kitti_0000";
}

std::filesystem::path sharedKitti() {
  const auto path =
      std::filesystem::path(VOXMATCH_SOURCE_DIR) / ".." / "shared" / "data" / "kitti_tracking";
  return std::filesystem::exists(path / "label_02") ? path : std::filesystem::path();
}

std::filesystem::path sharedEth80() {
  const auto path = std::filesystem::path(VOXMATCH_SOURCE_DIR) / ".." / "shared" / "data" / "eth80";
  return std::filesystem::exists(path / "views.csv") ? path : std::filesystem::path();
}

std::array<std::uint8_t, 3> viewColor(int category, int instance, int view) {
  return {static_cast<std::uint8_t>(10 + 40 * view), static_cast<std::uint8_t>(60 + 20 * category),
          static_cast<std::uint8_t>(80 + (60 * instance) % 170)};
}

void writeAppearanceFixture(const std::filesystem::path& root, int instances) {
  static constexpr const char* kCategories[] = {"apple", "car",   "cow",  "cup",
                                                "dog",   "horse", "pear", "tomato"};
  static constexpr std::array<std::array<int, 2>, 5> kViews = {
      {{0, 0}, {0, 90}, {0, 180}, {0, 270}, {90, 0}}};
  std::string csv = "category,instance,elevation_deg,azimuth_deg,image,mask\n";
  for (int c = 0; c < 8; ++c) {
    for (int i = 1; i <= instances; ++i) {
      const std::string name = std::string(kCategories[c]) + std::to_string(i);
      const auto folder = root / kCategories[c] / name;
      std::filesystem::create_directories(folder);
      for (int v = 0; v < static_cast<int>(kViews.size()); ++v) {
        Image image(16, 16, 3);
        Image mask(16, 16, 1);
        const auto color = viewColor(c, i, v);
        for (int y = 0; y < 16; ++y) {
          for (int x = 0; x < 16; ++x) {
            const bool object = x >= 4 && x < 12 && y >= 4 && y < 12;
            mask.at(x, y) = object ? 1 : 0;  // 1-bit masks, as ETH-80's
            image.at(x, y, 0) = object ? color[0] : 255;
            image.at(x, y, 1) = object ? color[1] : 0;
            image.at(x, y, 2) = object ? color[2] : 0;
          }
        }
        const std::string stem = std::to_string(kViews[v][0]) + "-" + std::to_string(kViews[v][1]);
        io::writePng(folder / (stem + ".png"), image);
        io::writePng(folder / (stem + "-mask.png"), mask);
        const std::string relative = std::string(kCategories[c]) + "/" + name + "/" + stem;
        csv += std::string(kCategories[c]) + "," + name + "," + std::to_string(kViews[v][0]) + "," +
               std::to_string(kViews[v][1]) + "," + relative + ".png," + relative + "-mask.png\n";
      }
    }
  }
  writeText(root / "views.csv", csv);
}

std::filesystem::path voxmatchBinary() { return VOXMATCH_BINARY; }

CliResult runVoxmatch(const std::string& arguments, const TempDir& scratch,
                      const std::string& prefix) {
  const auto out = scratch / "stdout.txt";
  const auto err = scratch / "stderr.txt";
  const std::string command = prefix + voxmatchBinary().string() + " " + arguments + " >" +
                              out.string() + " 2>" + err.string();
  const int status = std::system(command.c_str());
  CliResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = readText(out);
  r.err = readText(err);
  return r;
}

}  // namespace voxmatch::test
