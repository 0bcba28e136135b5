// voxmatch import-kitti ROOT --out DATASET: KITTI tracking sequences to session folders.

#include <algorithm>
#include <iostream>
#include <map>
#include <memory>

#include "commands.hpp"
#include "perturbation_options.hpp"
#include "voxmatch/core/error.hpp"
#include "voxmatch/io/atomic_file.hpp"
#include "voxmatch/io/kitti.hpp"
#include "voxmatch/io/session.hpp"

namespace voxmatch::cli {
namespace {

namespace fs = std::filesystem;

struct ImportArgs {
  fs::path root;
  fs::path out;
  std::vector<std::string> sequences;
  std::string poses = "oxts";
  fs::path calibration;
  std::string image_size = "1242x375";
  std::vector<double> perturb_rotation;
  std::vector<double> perturb_translation;
  bool static_only = false;
  double static_radius = 1.0;
  bool force = false;
};

fs::path findCalibration(const fs::path& root) {
  const fs::path folder = root / "calib";
  if (!fs::is_directory(folder)) throw DataError(folder, 0, "calibration folder not found");
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(folder)) {
    if (entry.path().extension() == ".txt") files.push_back(entry.path());
  }
  if (files.size() != 1) {
    throw DataError(folder, 0, "expected exactly one calibration .txt file; name one with --calib",
                    std::to_string(files.size()) + " found");
  }
  return files.front();
}

std::vector<std::string> findSequences(const fs::path& root) {
  const fs::path folder = root / "label_02";
  if (!fs::is_directory(folder)) throw DataError(folder, 0, "label folder not found");
  std::vector<std::string> sequences;
  for (const auto& entry : fs::directory_iterator(folder)) {
    if (entry.path().extension() == ".txt") sequences.push_back(entry.path().stem().string());
  }
  std::sort(sequences.begin(), sequences.end());
  if (sequences.empty()) throw DataError(folder, 0, "no label files (NNNN.txt)");
  return sequences;
}

// Written into every imported session: derived data keeps the source's attribution.
constexpr const char* kAttribution =
    "# Attribution\n\n"
    "This session folder was converted by `voxmatch import-kitti` from the KITTI Vision\n"
    "Benchmark Suite, object tracking benchmark: Andreas Geiger, Philip Lenz, Raquel Urtasun,\n"
    "\"Are we ready for Autonomous Driving? The KITTI Vision Benchmark Suite\", CVPR 2012.\n"
    "Licence: Creative Commons Attribution-NonCommercial-ShareAlike 3.0 (CC BY-NC-SA 3.0).\n";

int runImportKitti(const ImportArgs& args) {
  io::KittiImportOptions options;
  if (args.poses == "oxts") {
    options.pose_source = io::KittiPoseSource::kOxts;
  } else if (args.poses == "orbslam3") {
    options.pose_source = io::KittiPoseSource::kOrbSlam3;
  } else {
    throw OptionError("--poses", "must be oxts or orbslam3", args.poses);
  }
  int width = 0;
  int height = 0;
  char extra = 0;
  if (std::sscanf(args.image_size.c_str(), "%dx%d%c", &width, &height, &extra) != 2) {
    throw OptionError("--image-size", "expected WIDTHxHEIGHT", args.image_size);
  }
  options.static_only = args.static_only;
  options.static_radius_m = args.static_radius;
  options.image_width_px = width;
  options.image_height_px = height;
  options.calibration = args.calibration.empty() ? findCalibration(args.root) : args.calibration;
  io::requireOutputApart(
      "--out", args.out,
      {{"the KITTI root", args.root}, {"the --calib file", options.calibration}});
  const std::vector<std::string> sequences =
      args.sequences.empty() ? findSequences(args.root) : args.sequences;
  const std::string pose_folder = args.poses == "oxts" ? "oxts_tum" : "orbslam3";

  // A deliberately wrong logged extrinsic (to exercise calibration checks): the published one
  // perturbed about the body axes, as `simulate --perturb-*` perturbs the true one.
  const sim::ExtrinsicPerturbation perturbation =
      perturbationFromOptions(args.perturb_rotation, args.perturb_translation);

  // Convert everything first, so that a bad sequence leaves no output at all.
  std::vector<io::KittiSequence> converted;
  for (const std::string& sequence : sequences) {
    options.labels = args.root / "label_02" / (sequence + ".txt");
    options.poses = args.root / pose_folder / (sequence + ".txt");
    // Which objects stand still is decided with the reference (OXTS) poses.
    if (args.static_only) options.reference_poses = args.root / "oxts_tum" / (sequence + ".txt");
    const std::string name = "kitti_" + sequence +
                             (options.pose_source == io::KittiPoseSource::kOxts ? "" : "_orbslam3");
    io::KittiSequence s = io::importKittiSequence(options, name);
    if (!perturbation.isZero()) {
      Camera logged = s.episode.camera();
      logged.body_from_camera = perturbation.apply(logged.body_from_camera);
      s.episode = Episode(s.episode.id(), logged, s.episode.frames(), s.episode.detections());
    }
    converted.push_back(std::move(s));
  }
  for (const auto& s : converted) {
    if (!args.force && fs::exists(args.out / s.episode.id())) {
      throw DataError(args.out / s.episode.id(), 0,
                      "output already exists (pass --force to replace it)");
    }
  }
  fs::create_directories(args.out);
  for (const auto& s : converted) {
    std::map<std::string, std::string> extra = {{"ATTRIBUTION.md", kAttribution}};
    // The centres of static objects are places: objects.csv lets evaluate count reachable
    // pairs and view angles.
    if (args.static_only) extra.emplace("objects.csv", io::kittiObjectsCsv(s.tracks));
    io::writeSession(args.out / s.episode.id(), s.episode, s.trajectory, args.force, extra);
    std::cerr << "wrote " << (args.out / s.episode.id()).string() << ": "
              << s.episode.frames().size() << " frames, " << s.episode.detections().size()
              << " detections";
    if (args.static_only) std::cerr << " of " << s.tracks.size() << " static objects";
    std::cerr << "\n";
  }
  return kExitOk;
}

}  // namespace

void registerImportKitti(CLI::App& app, Runner& runner) {
  auto args = std::make_shared<ImportArgs>();
  CLI::App* sub = app.add_subcommand(
      "import-kitti",
      "Convert KITTI tracking sequences (label_02, oxts_tum or orbslam3 poses, calib) into "
      "session folders");
  sub->add_option("root", args->root,
                  "KITTI folder holding label_02/, oxts_tum/ or orbslam3/, and calib/")
      ->required()
      ->check(CLI::ExistingDirectory);
  sub->add_option("--out", args->out, "dataset folder to write (one session per sequence)")
      ->required();
  sub->add_option("--sequence", args->sequences,
                  "sequence(s) to convert, e.g. 0000 (default: every label file)")
      ->delimiter(',');
  sub->add_option("--poses", args->poses, "pose source: oxts (reference) or orbslam3 (VSLAM)")
      ->capture_default_str();
  sub->add_option("--calib", args->calibration,
                  "calibration file (default: the single .txt under ROOT/calib)");
  sub->add_option("--image-size", args->image_size, "image_02 size, WIDTHxHEIGHT")
      ->capture_default_str();
  sub->add_flag("--static-only", args->static_only,
                "keep only static objects (labelled positions within --static-radius of their "
                "mean, with OXTS poses) and write objects.csv");
  sub->add_option("--static-radius", args->static_radius,
                  "static: largest horizontal distance of a track's labelled positions from their "
                  "mean, m")
      ->capture_default_str();
  sub->add_option("--perturb-rotation", args->perturb_rotation,
                  "log a wrong extrinsic: rotate the published one by roll,pitch,yaw degrees "
                  "(body axes) in camera.yaml, to test calibration checks")
      ->delimiter(',');
  sub->add_option("--perturb-translation", args->perturb_translation,
                  "log a wrong extrinsic: shift the published one by x,y,z metres (body axes)")
      ->delimiter(',');
  sub->add_flag("--force", args->force, "replace existing session folders");
  sub->callback([args, &runner] { runner = [args] { return runImportKitti(*args); }; });
}

}  // namespace voxmatch::cli
