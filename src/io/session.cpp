#include "voxmatch/io/session.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <map>
#include <sstream>
#include <unordered_map>
#include <unordered_set>

#include "voxmatch/core/error.hpp"
#include "voxmatch/core/id_index.hpp"
#include "voxmatch/core/in_order.hpp"
#include "voxmatch/io/atomic_file.hpp"
#include "voxmatch/io/camera_yaml.hpp"
#include "voxmatch/io/coco_json.hpp"
#include "voxmatch/io/csv.hpp"
#include "voxmatch/io/text.hpp"
#include "voxmatch/io/trajectory_io.hpp"

namespace voxmatch::io {
namespace {

namespace fs = std::filesystem;

struct FrameRecord {
  FrameId id;
  double timestamp_s = 0.0;
  std::optional<fs::path> image;
  std::size_t line = 0;
};

// frames.csv: its rows in order, and the index of their ids (which also finds duplicates).
struct FramesCsv {
  std::vector<FrameRecord> records;
  IdIndex<FrameId> ids;
};

FramesCsv readFramesCsv(const fs::path& file) {
  const CsvTable table = CsvTable::read(file);
  const std::size_t c_id = table.column("frame_id");
  const std::size_t c_time = table.column("timestamp");
  const auto c_image = table.findColumn("image");
  FramesCsv result;
  std::vector<FrameRecord>& frames = result.records;
  IdIndex<FrameId>& ids = result.ids;
  for (const auto& row : table.rows()) {
    FrameRecord f;
    f.line = row.line;
    f.id = FrameId(parseInt(row.fields[c_id], file, row.line, "frame_id"));
    f.timestamp_s = parseDouble(row.fields[c_time], file, row.line, "timestamp");
    if (c_image && !row.fields[*c_image].empty()) f.image = fs::path(row.fields[*c_image]);
    if (!ids.add(f.id)) {
      throw DataError(file, row.line, "duplicate frame_id", row.fields[c_id]);
    }
    if (!frames.empty() && !(f.timestamp_s > frames.back().timestamp_s)) {
      throw DataError(file, row.line, "timestamp out of order (not after the previous frame's)",
                      row.fields[c_time]);
    }
    frames.push_back(std::move(f));
  }
  return result;
}

std::vector<DetectionRecord> readDetectionsCsv(const fs::path& file) {
  const CsvTable table = CsvTable::read(file);
  const std::size_t c_id = table.column("detection_id");
  const std::size_t c_frame = table.column("frame_id");
  const std::size_t c_box[4] = {table.column("x_min"), table.column("y_min"), table.column("x_max"),
                                table.column("y_max")};
  static constexpr const char* kBoxNames[4] = {"x_min", "y_min", "x_max", "y_max"};
  const std::size_t c_score = table.column("score");
  const std::size_t c_label = table.column("label");
  const auto c_object = table.findColumn("object_id");
  std::vector<DetectionRecord> records;
  records.reserve(table.rows().size());
  for (const auto& row : table.rows()) {
    DetectionRecord r;
    r.line = row.line;
    Detection& d = r.detection;
    d.id = DetectionId(parseInt(row.fields[c_id], file, row.line, "detection_id"));
    d.frame_id = FrameId(parseInt(row.fields[c_frame], file, row.line, "frame_id"));
    double b[4];
    for (int i = 0; i < 4; ++i)
      b[i] = parseDouble(row.fields[c_box[i]], file, row.line, kBoxNames[i]);
    d.box_px = {b[0], b[1], b[2], b[3]};
    d.score = parseDouble(row.fields[c_score], file, row.line, "score");
    d.label = row.fields[c_label];
    if (c_object)
      d.object_id = ObjectId(parseInt(row.fields[*c_object], file, row.line, "object_id"));
    records.push_back(std::move(r));
  }
  return records;
}

std::string boxText(const Box& b) {
  return formatDouble(b.x_min) + " " + formatDouble(b.y_min) + " " + formatDouble(b.x_max) + " " +
         formatDouble(b.y_max);
}

// The folder's own name, also for "a/b/" and ".".
std::string folderName(const fs::path& folder) {
  return fs::weakly_canonical(fs::absolute(folder)).filename().string();
}

}  // namespace

void ReadOptions::validate() const {
  if (!std::isfinite(max_box_outside_fraction) || max_box_outside_fraction < 0.0 ||
      max_box_outside_fraction > 10.0) {
    throw OptionError("max_box_outside_fraction", "must be in [0, 10]",
                      formatDouble(max_box_outside_fraction));
  }
}

void checkDetection(const DetectionRecord& r, const Camera& camera, const ReadOptions& options,
                    const fs::path& file) {
  const auto fail = [&](const std::string& message, const std::string& value) {
    throw DataError(file, r.line, r.location.empty() ? message : r.location + ": " + message,
                    value);
  };
  const Detection& d = r.detection;
  const Box& b = d.box_px;
  if (!(b.x_max > b.x_min)) fail("box has x_max <= x_min", boxText(b));
  if (!(b.y_max > b.y_min)) fail("box has y_max <= y_min", boxText(b));
  const double w = camera.width_px;
  const double h = camera.height_px;
  const double mx = options.max_box_outside_fraction * w;
  const double my = options.max_box_outside_fraction * h;
  const bool overlaps = b.x_max > 0.0 && b.x_min < w && b.y_max > 0.0 && b.y_min < h;
  if (!overlaps || b.x_min < -mx || b.x_max > w + mx || b.y_min < -my || b.y_max > h + my) {
    fail("box far outside the " + std::to_string(camera.width_px) + "x" +
             std::to_string(camera.height_px) + " image",
         boxText(b));
  }
  if (!(d.score >= 0.0 && d.score <= 1.0)) fail("score outside [0, 1]", formatDouble(d.score));
  if (d.label.empty()) fail("empty label", "");
  if (d.object_id && d.object_id->value() < -1) {
    fail("object_id must be >= 0, or -1 for a false positive",
         std::to_string(d.object_id->value()));
  }
}

bool isSessionFolder(const fs::path& folder) {
  return fs::is_directory(folder) &&
         (fs::exists(folder / "camera.yaml") || fs::exists(folder / "trajectory.txt") ||
          fs::exists(folder / "frames.csv"));
}

Episode readSession(const fs::path& folder, const ReadOptions& options, SessionReport* report) {
  options.validate();
  if (!fs::is_directory(folder)) throw DataError(folder, 0, "session folder not found");
  const Camera camera = readCamera(folder / "camera.yaml");
  const fs::path trajectory_file = folder / "trajectory.txt";
  const Trajectory trajectory = readTumTrajectory(trajectory_file);
  const fs::path frames_file = folder / "frames.csv";
  const FramesCsv frames_csv = readFramesCsv(frames_file);
  const std::vector<FrameRecord>& frame_records = frames_csv.records;
  if (frame_records.empty()) throw DataError(frames_file, 0, "no frames");

  std::vector<Frame> frames;
  std::unordered_set<FrameId> dropped;
  frames.reserve(frame_records.size());
  for (const FrameRecord& r : frame_records) {
    const auto pose = trajectory.poseAt(r.timestamp_s);
    if (!pose) {
      if (options.drop_frames_outside_trajectory) {
        dropped.insert(r.id);
        continue;
      }
      throw DataError(frames_file, r.line,
                      "frame outside the trajectory's time span [" +
                          formatDouble(trajectory.startTime()) + ", " +
                          formatDouble(trajectory.endTime()) + "]",
                      formatDouble(r.timestamp_s));
    }
    frames.push_back({r.id, r.timestamp_s, *pose, r.image});
  }

  const fs::path csv_file = folder / "detections.csv";
  const fs::path json_file = folder / "detections.json";
  const bool have_csv = fs::exists(csv_file);
  const bool have_json = fs::exists(json_file);
  if (have_csv && have_json) {
    throw DataError(folder, 0, "both detections.csv and detections.json present; keep one");
  }
  if (!have_csv && !have_json) throw DataError(csv_file, 0, "file not found");
  const fs::path detections_file = have_csv ? csv_file : json_file;
  // COCO images map to frames by id or image path: every frame of frames.csv, dropped or not.
  const auto readJson = [&] {
    std::vector<Frame> all_frames;
    for (const FrameRecord& r : frame_records)
      all_frames.push_back({r.id, r.timestamp_s, {}, r.image});
    return readCocoDetections(json_file, all_frames);
  };
  const std::vector<DetectionRecord> records = have_csv ? readDetectionsCsv(csv_file) : readJson();

  const IdIndex<FrameId>& known = frames_csv.ids;  // every frame of frames.csv, dropped or not
  IdIndex<DetectionId> ids;
  std::vector<Detection> detections;
  detections.reserve(records.size());
  std::size_t dropped_detections = 0;
  std::size_t with_truth = 0;
  for (const DetectionRecord& r : records) {
    const auto where = [&](const std::string& message) {
      return r.location.empty() ? message : r.location + ": " + message;
    };
    if (!ids.add(r.detection.id)) {
      throw DataError(detections_file, r.line, where("duplicate detection_id"),
                      std::to_string(r.detection.id.value()));
    }
    if (!known.contains(r.detection.frame_id)) {
      throw DataError(detections_file, r.line, where("unknown frame_id (not in frames.csv)"),
                      std::to_string(r.detection.frame_id.value()));
    }
    checkDetection(r, camera, options, detections_file);
    if (r.detection.object_id) ++with_truth;
    if (dropped.contains(r.detection.frame_id)) {
      ++dropped_detections;
      continue;
    }
    detections.push_back(r.detection);
  }
  if (with_truth != 0 && with_truth != records.size()) {
    throw DataError(detections_file, 0, "object_id given for some detections only");
  }
  if (frames.empty()) {
    throw DataError(frames_file, 0, "every frame lies outside the trajectory's time span");
  }
  Episode episode(folderName(folder), camera, std::move(frames), std::move(detections));
  if (report) {
    report->episode = episode.id();
    report->folder = folder;
    report->dropped_frames = dropped.size();
    report->dropped_detections = dropped_detections;
  }
  return episode;
}

namespace {

// The session folders a manifest lists, in its order; relative paths are taken from the
// manifest's own folder.
std::vector<fs::path> manifestSessions(const fs::path& manifest) {
  std::vector<fs::path> sessions;
  std::map<std::string, std::size_t> line_of_name;
  for (const TextLine& line : readTextLines(manifest)) {
    const std::string_view text = line.text;
    const auto first = text.find_first_not_of(" \t");
    const auto last = text.find_last_not_of(" \t");
    const std::string entry(text.substr(first, last - first + 1));
    fs::path folder(entry);
    if (folder.is_relative()) folder = manifest.parent_path() / folder;
    folder = folder.lexically_normal();
    if (!folder.has_filename()) folder = folder.parent_path();
    std::error_code ec;
    if (!fs::is_directory(folder, ec)) {
      throw DataError(manifest, line.number, "session folder not found", entry);
    }
    if (!isSessionFolder(folder)) {
      throw DataError(manifest, line.number,
                      "not a session folder (no camera.yaml, trajectory.txt or frames.csv)", entry);
    }
    // The folder name is the episode id, which must be unique in a dataset.
    const auto [it, fresh] = line_of_name.emplace(folder.filename().string(), line.number);
    if (!fresh) {
      throw DataError(manifest, line.number,
                      "a second session named " + folder.filename().string() +
                          " (episode ids are folder names; the first is on line " +
                          std::to_string(it->second) + ")",
                      entry);
    }
    sessions.push_back(folder);
  }
  if (sessions.empty()) {
    throw DataError(manifest, 0, "empty dataset manifest: no session folder listed");
  }
  return sessions;
}

}  // namespace

std::vector<fs::path> listSessions(const fs::path& path) {
  if (!fs::exists(path)) throw DataError(path, 0, "dataset not found");
  if (!fs::is_directory(path)) {
    if (fs::is_regular_file(path)) return manifestSessions(path);
    throw DataError(path, 0, "dataset must be a folder or a manifest file");
  }
  std::vector<fs::path> sessions;
  const fs::path normalized = path.filename().empty() ? path.parent_path() : path;
  if (isSessionFolder(normalized)) {
    sessions.push_back(normalized);
  } else {
    for (const auto& entry : fs::directory_iterator(normalized)) {
      if (isSessionFolder(entry.path())) sessions.push_back(entry.path());
    }
    std::sort(sessions.begin(), sessions.end());
  }
  if (sessions.empty()) {
    throw DataError(path, 0,
                    "empty dataset: no session folder (one holding camera.yaml, trajectory.txt "
                    "or frames.csv) here or in its subfolders");
  }
  return sessions;
}

std::vector<Episode> readSessions(std::span<const fs::path> sessions, const ReadOptions& options,
                                  std::vector<SessionReport>* reports) {
  options.validate();
  std::vector<Episode> episodes;
  episodes.reserve(sessions.size());
  forEachInOrder(
      sessions.size(), options.threads,
      [&](std::size_t i) {
        SessionReport report;
        Episode episode = readSession(sessions[i], options, &report);
        return std::make_pair(std::move(episode), std::move(report));
      },
      [&](std::size_t, std::pair<Episode, SessionReport>& read) {
        episodes.push_back(std::move(read.first));
        if (reports) reports->push_back(std::move(read.second));
      });
  return episodes;
}

std::vector<Episode> readDataset(const fs::path& path, const ReadOptions& options,
                                 std::vector<SessionReport>* reports) {
  options.validate();
  const std::vector<fs::path> sessions = listSessions(path);
  return readSessions(sessions, options, reports);
}

std::vector<RobotSessions> groupByRobot(std::span<const fs::path> sessions,
                                        const fs::path& dataset) {
  std::vector<RobotSessions> robots;
  std::map<fs::path, std::size_t> index;      // robot folder → robot
  std::map<std::string, fs::path> folder_of;  // name → robot folder
  for (const fs::path& session : sessions) {
    const fs::path folder = fs::absolute(session).lexically_normal().parent_path();
    auto [it, added] = index.emplace(folder, robots.size());
    if (added) {
      const std::string name = folder.filename().string();
      const auto [other, fresh] = folder_of.emplace(name, folder);
      if (!fresh) {
        throw DataError(dataset, 0,
                        "two robots named " + name + ": " + other->second.string() + " and " +
                            folder.string() + " (a robot is the folder holding its sessions)",
                        name);
      }
      robots.push_back({name, {}});
    }
    robots[it->second].sessions.push_back(session);
  }
  return robots;
}

std::string formatFramesCsv(const Episode& episode) {
  const bool with_images = std::any_of(episode.frames().begin(), episode.frames().end(),
                                       [](const Frame& f) { return f.image.has_value(); });
  std::ostringstream out;
  out << (with_images ? "frame_id,timestamp,image\n" : "frame_id,timestamp\n");
  for (const Frame& f : episode.frames()) {
    out << f.id.value() << ',' << formatDouble(f.timestamp_s);
    if (with_images) out << ',' << (f.image ? csvField(f.image->generic_string()) : "");
    out << '\n';
  }
  return out.str();
}

std::string formatDetectionsCsv(const Episode& episode) {
  const bool truth = episode.hasGroundTruth();
  std::ostringstream out;
  out << "detection_id,frame_id,x_min,y_min,x_max,y_max,score,label"
      << (truth ? ",object_id\n" : "\n");
  for (const Detection& d : episode.detections()) {
    out << d.id.value() << ',' << d.frame_id.value() << ',' << formatDouble(d.box_px.x_min) << ','
        << formatDouble(d.box_px.y_min) << ',' << formatDouble(d.box_px.x_max) << ','
        << formatDouble(d.box_px.y_max) << ',' << formatDouble(d.score) << ',' << csvField(d.label);
    if (truth) out << ',' << d.object_id->value();
    out << '\n';
  }
  return out.str();
}

void writeSession(const fs::path& folder, const Episode& episode, const Trajectory& trajectory,
                  bool replace_existing, const std::map<std::string, std::string>& extra_files) {
  StagedFolder staged(folder, replace_existing);
  writeCamera(staged.path() / "camera.yaml", episode.camera());
  writeTumTrajectory(staged.path() / "trajectory.txt", trajectory);
  writeFileAtomically(staged.path() / "frames.csv", formatFramesCsv(episode));
  writeFileAtomically(staged.path() / "detections.csv", formatDetectionsCsv(episode));
  for (const auto& [name, content] : extra_files)
    writeFileAtomically(staged.path() / name, content);
  staged.commit();
}

}  // namespace voxmatch::io
