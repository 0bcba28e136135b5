#pragma once
// Session folders (one episode each) and datasets (a folder of session folders).
//
//   episode_0001/
//     camera.yaml       intrinsics + body_from_camera (see camera_yaml.hpp)
//     trajectory.txt    TUM world_from_body (see trajectory_io.hpp)
//     frames.csv        frame_id,timestamp[,image]
//     detections.csv    detection_id,frame_id,x_min,y_min,x_max,y_max,score,label[,object_id]
//       or detections.json (COCO results, see coco_json.hpp)
//     objects.csv       optional ground truth (read by the modules that use it)
//
// The format is specified field by field in docs/dataset-format.md.

#include <filesystem>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "voxmatch/core/episode.hpp"
#include "voxmatch/core/trajectory.hpp"
#include "voxmatch/io/coco_json.hpp"

namespace voxmatch::io {

struct ReadOptions {
  /// A frame whose timestamp lies outside the trajectory's time span is an error (false) or
  /// is dropped with its detections and counted in SessionReport (true).
  bool drop_frames_outside_trajectory = false;
  /// A box may reach beyond the image border by at most this fraction of the image width
  /// (left/right) or height (top/bottom); a box further out, or one that does not overlap
  /// the image at all, is an error. Detectors clip at the border, so 0.5 is generous.
  double max_box_outside_fraction = 0.5;
  /// Sessions readDataset reads at once (≤ 0: every core). The episodes, and the error of a
  /// bad dataset (that of its first bad session in order), are the same for any number.
  int threads = 0;

  /// Throws OptionError naming the field when a value is out of range
  /// (max_box_outside_fraction must be finite and in [0, 10]).
  void validate() const;
};

/// What reading a session did besides building the episode.
struct SessionReport {
  std::string episode;
  std::filesystem::path folder;
  std::size_t dropped_frames = 0;
  std::size_t dropped_detections = 0;
};

/// Checks one detection against its camera: x_min < x_max, y_min < y_max, the box overlapping
/// the image and reaching beyond it by no more than options allow, score in [0, 1], a
/// non-empty label, object_id >= -1. Throws DataError(file, record.line, "[location: ]what",
/// value) for the first problem.
void checkDetection(const DetectionRecord& record, const Camera& camera, const ReadOptions& options,
                    const std::filesystem::path& file);

/// Whether a folder looks like a session: it holds camera.yaml, trajectory.txt or frames.csv.
[[nodiscard]] bool isSessionFolder(const std::filesystem::path& folder);

/// Reads one session folder into an Episode whose id is the folder name; frame poses are
/// interpolated from the trajectory. Throws DataError(file, line, message, value) on any
/// problem: a missing file or column, a malformed or non-finite number, a duplicate id, an
/// unknown frame id, a box with x_max <= x_min or y_max <= y_min or far outside the image, a
/// score outside [0, 1], frame timestamps not strictly increasing, a frame outside the
/// trajectory's span (unless dropped by option), both detections.csv and detections.json.
[[nodiscard]] Episode readSession(const std::filesystem::path& folder,
                                  const ReadOptions& options = {}, SessionReport* report = nullptr);

/// The session folders of a dataset, in the order readDataset reads them: `path` itself when it
/// is a session folder; its session subfolders sorted by name when it is another folder; and,
/// when it is a file, the folders that manifest lists, one per line in its order (paths
/// relative to the manifest's folder or absolute; blank lines and lines starting with '#'
/// skipped). Throws DataError when the path is missing or holds no session, and
/// DataError(manifest, line, …) for a listed folder that is missing or not a session, or
/// whose name (the episode id) an earlier line already gave.
[[nodiscard]] std::vector<std::filesystem::path> listSessions(const std::filesystem::path& path);

/// Reads a dataset: `path` is one session folder, a folder whose session subfolders (sorted
/// by name) are the episodes (other subfolders are ignored), or a manifest (listSessions). Throws
/// DataError when the path is missing or holds no session, or the first bad session's error
/// (in the sessions' order), reading sessions in parallel (ReadOptions::threads).
[[nodiscard]] std::vector<Episode> readDataset(const std::filesystem::path& path,
                                               const ReadOptions& options = {},
                                               std::vector<SessionReport>* reports = nullptr);

/// readDataset for the session folders listed (listSessions order): the first bad session's
/// error, in the given order.
[[nodiscard]] std::vector<Episode> readSessions(std::span<const std::filesystem::path> sessions,
                                                const ReadOptions& options = {},
                                                std::vector<SessionReport>* reports = nullptr);

/// The sessions of one robot: the session folders that one folder holds.
struct RobotSessions {
  std::string name;                             ///< that folder's name
  std::vector<std::filesystem::path> sessions;  ///< in the order given
};

/// `sessions` (listSessions order) grouped by robot: the folder holding each session folder
/// (its absolute, normalised parent) is its robot, named by that folder's name; robots come in
/// the order of their first session. Throws DataError(dataset, 0) when two different folders
/// have the same name (both named), since a robot's name is its only key in the outputs.
[[nodiscard]] std::vector<RobotSessions> groupByRobot(
    std::span<const std::filesystem::path> sessions, const std::filesystem::path& dataset);

/// frames.csv text of an episode (image column only when some frame has an image).
[[nodiscard]] std::string formatFramesCsv(const Episode& episode);
/// detections.csv text (object_id column only when the episode has ground truth).
[[nodiscard]] std::string formatDetectionsCsv(const Episode& episode);

/// Writes camera.yaml, trajectory.txt, frames.csv and detections.csv, plus `extra_files`
/// (name → content, e.g. an attribution README), into `folder`, built under a temporary name
/// and renamed into place. Throws DataError when the folder exists and `replace_existing` is
/// false, or on a write error (nothing is left behind).
void writeSession(const std::filesystem::path& folder, const Episode& episode,
                  const Trajectory& trajectory, bool replace_existing = false,
                  const std::map<std::string, std::string>& extra_files = {});

}  // namespace voxmatch::io
