// libFuzzer target for one of voxmatch's readers, chosen when compiling with
// -DVOXMATCH_FUZZ_READER=<name> (fuzz/CMakeLists.txt builds one executable per reader).
//
// The input is written to a file in a scratch folder and handed to the reader, as a user's file
// would be. The readers' contract: any input either reads or throws DataError/OptionError.
// Anything else — a crash, a sanitizer report, another exception, a hang or runaway memory
// (libFuzzer's -timeout and -rss_limit_mb) — is a finding.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <utility>

#include "voxmatch/core/error.hpp"
#include "voxmatch/eval/comparison.hpp"
#include "voxmatch/io/camera_yaml.hpp"
#include "voxmatch/io/kitti.hpp"
#include "voxmatch/io/objects_csv.hpp"
#include "voxmatch/io/session.hpp"
#include "voxmatch/io/trajectory_io.hpp"
#include "voxmatch/mining/mining_options.hpp"

namespace {

namespace fs = std::filesystem;
using namespace voxmatch;

// A valid session: the files a session reader needs besides the one being fuzzed.
constexpr std::string_view kCamera =
    "image_width: 640\nimage_height: 480\ncamera_matrix:\n  rows: 3\n  cols: 3\n"
    "  data: [320, 0, 320, 0, 320, 240, 0, 0, 1]\ndistortion_model: none\n"
    "body_from_camera:\n  translation: [0.1, 0, 0.1]\n  quaternion: [-0.5, 0.5, -0.5, 0.5]\n";
constexpr std::string_view kTrajectory =
    "# timestamp tx ty tz qx qy qz qw\n0 0 0 0 0 0 0 1\n0.5 0.5 0 0 0 0 0 1\n"
    "1.0 1.0 0 0 0 0 0.0998334 0.9950042\n";
constexpr std::string_view kFrames = "frame_id,timestamp\n0,0\n1,0.25\n2,0.5\n3,0.75\n4,1.0\n";
constexpr std::string_view kDetections =
    "detection_id,frame_id,x_min,y_min,x_max,y_max,score,label,object_id\n"
    "0,0,100,200,150,260,0.9,sock,3\n1,1,110,205,165,270,0.8,sock,3\n"
    "2,1,400,300,460,380,0.7,shoe,4\n3,2,420,310,490,400,0.95,shoe,4\n";

fs::path& scratch() {
  static fs::path folder =
      fs::temp_directory_path() / ("voxmatch-fuzz-" + std::to_string(::getpid()));
  return folder;
}

void write(const fs::path& file, std::string_view content) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out.write(content.data(), static_cast<std::streamsize>(content.size()));
}

// A session folder holding the valid files except `fuzzed`, which gets `data`.
fs::path session(const std::string& fuzzed, std::string_view data) {
  const fs::path folder = scratch() / "session";
  fs::remove_all(folder);
  fs::create_directories(folder);
  write(folder / "camera.yaml", kCamera);
  write(folder / "trajectory.txt", kTrajectory);
  write(folder / "frames.csv", kFrames);
  if (fuzzed != "detections.json") write(folder / "detections.csv", kDetections);
  write(folder / fuzzed, data);
  return folder;
}

// The readers of one file, by target name.
using FileReader = void (*)(const fs::path&);
struct NamedFileReader {
  std::string_view name;
  FileReader read;
};
const NamedFileReader kFileReaders[] = {
    {"camera_yaml", [](const fs::path& f) { (void)io::readCamera(f); }},
    {"trajectory", [](const fs::path& f) { (void)io::readTumTrajectory(f); }},
    {"kitti_poses", [](const fs::path& f) { (void)io::readKittiPoses(f); }},
    {"kitti_labels", [](const fs::path& f) { (void)io::readKittiLabels(f); }},
    {"kitti_calibration", [](const fs::path& f) { (void)io::readKittiCalibration(f); }},
    {"objects_csv", [](const fs::path& f) { (void)io::readObjectsCsv(f); }},
    {"mine_config", [](const fs::path& f) { (void)mining::readMiningManifest(f); }},
    {"study_file", [](const fs::path& f) { (void)eval::readStudyConfig(f); }},
};
// The session files, read through readSession with the other files valid.
const std::pair<std::string_view, const char*> kSessionFiles[] = {
    {"frames_csv", "frames.csv"},
    {"detections_csv", "detections.csv"},
    {"coco_json", "detections.json"}};

void readOne(std::string_view data) {
  const std::string_view reader = VOXMATCH_FUZZ_READER;
  for (const auto& [name, read] : kFileReaders) {
    if (name != reader) continue;
    const fs::path file = scratch() / "input";
    write(file, data);
    read(file);
    return;
  }
  for (const auto& [name, file] : kSessionFiles) {
    if (name != reader) continue;
    (void)io::readSession(session(file, data));
    return;
  }
  __builtin_trap();  // an unknown reader name is a build mistake
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int* /*argc*/, char*** /*argv*/) {
  fs::create_directories(scratch());
  std::atexit([] {
    std::error_code ignored;
    fs::remove_all(scratch(), ignored);
  });
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    readOne(std::string_view(reinterpret_cast<const char*>(data), size));
  } catch (const DataError&) {
    // the reader's contract: one error naming the file
  } catch (const OptionError&) {
    // likewise, for option files
  }
  return 0;
}
