#include "voxmatch/io/crops.hpp"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <map>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "voxmatch/core/error.hpp"
#include "voxmatch/core/threads.hpp"
#include "voxmatch/io/atomic_file.hpp"
#include "voxmatch/io/csv.hpp"
#include "voxmatch/io/image_io.hpp"
#include "voxmatch/io/text.hpp"

namespace voxmatch::io {
namespace fs = std::filesystem;

void CropOptions::validate() const {
  if (size_px < 8 || size_px > 1024) {
    throw OptionError("crop_size", "must be 8-1024 px", std::to_string(size_px));
  }
  if (!std::isfinite(margin) || margin < 0.0 || margin > 2.0) {
    throw OptionError("crop_margin", "must be in [0, 2]", formatDouble(margin));
  }
}

Box cropWindow(const Box& box, double margin) {
  const double cx = 0.5 * (box.x_min + box.x_max), cy = 0.5 * (box.y_min + box.y_max);
  const double side = std::max(box.x_max - box.x_min, box.y_max - box.y_min) * (1.0 + 2.0 * margin);
  return {cx - 0.5 * side, cy - 0.5 * side, cx + 0.5 * side, cy + 0.5 * side};
}

Image cutCrop(const Image& frame, const Box& window, int size_px) {
  if (frame.empty() || (frame.channels != 1 && frame.channels != 3)) {
    throw std::invalid_argument("cutCrop: empty frame or one of other than 1 or 3 channels");
  }
  if (size_px < 1 || size_px > 4096) throw std::invalid_argument("cutCrop: size 1-4096");
  const double values[4] = {window.x_min, window.y_min, window.x_max, window.y_max};
  for (const double v : values) {
    if (!std::isfinite(v) || std::abs(v) > 1e7) {
      throw std::invalid_argument("cutCrop: window not finite");
    }
  }
  const int x0 = static_cast<int>(std::lround(window.x_min));
  const int y0 = static_cast<int>(std::lround(window.y_min));
  const int x1 = std::max(x0 + 1, static_cast<int>(std::lround(window.x_max)));
  const int y1 = std::max(y0 + 1, static_cast<int>(std::lround(window.y_max)));
  const int type = frame.channels == 3 ? CV_8UC3 : CV_8UC1;
  const cv::Mat source(frame.height, frame.width, type,
                       const_cast<std::uint8_t*>(frame.pixels.data()));
  // The window, black outside the frame.
  cv::Mat region(y1 - y0, x1 - x0, type, cv::Scalar::all(0));
  const cv::Rect inside =
      cv::Rect(x0, y0, x1 - x0, y1 - y0) & cv::Rect(0, 0, frame.width, frame.height);
  if (inside.area() > 0) {
    source(inside).copyTo(
        region(cv::Rect(inside.x - x0, inside.y - y0, inside.width, inside.height)));
  }
  cv::Mat resized;
  const bool shrinking = region.cols > size_px || region.rows > size_px;
  cv::resize(region, resized, cv::Size(size_px, size_px), 0, 0,
             shrinking ? cv::INTER_AREA : cv::INTER_LINEAR);
  Image out(size_px, size_px, frame.channels);
  for (int y = 0; y < size_px; ++y) {
    const std::uint8_t* row = resized.ptr<std::uint8_t>(y);
    std::copy(row, row + static_cast<std::ptrdiff_t>(size_px) * frame.channels,
              out.pixels.begin() + static_cast<std::ptrdiff_t>(y) * size_px * frame.channels);
  }
  return out;
}

std::string cropPath(const Episode& episode, DetectionId detection) {
  return episode.id() + "/crops/" + std::to_string(detection.value()) + ".png";
}

CropIndex CropIndex::scan(std::span<const Episode> episodes,
                          std::span<const fs::path> session_folders) {
  if (episodes.size() != session_folders.size()) {
    throw std::invalid_argument("CropIndex::scan: one session folder per episode");
  }
  CropIndex index;
  for (std::size_t e = 0; e < episodes.size(); ++e) {
    const Episode& episode = episodes[e];
    index.episode_ids_.push_back(episode.id());
    std::set<DetectionId> found;
    const fs::path folder = session_folders[e] / "crops";
    std::error_code ec;
    if (fs::is_directory(folder, ec)) {
      std::set<DetectionId> known;
      for (const Detection& d : episode.detections()) known.insert(d.id);
      for (const auto& entry : fs::directory_iterator(folder, ec)) {
        const std::string name = entry.path().filename().string();
        if (name.size() <= 4 || name.substr(name.size() - 4) != ".png") continue;
        std::int64_t id = 0;
        const char* end = name.data() + name.size() - 4;
        const auto [ptr, err] = std::from_chars(name.data(), end, id);
        if (err != std::errc() || ptr != end) continue;
        std::error_code file_ec;
        if (!entry.is_regular_file(file_ec)) continue;
        if (known.count(DetectionId(id)) != 0) found.insert(DetectionId(id));
      }
    }
    index.crops_.push_back(std::move(found));
  }
  return index;
}

std::optional<std::string> CropIndex::path(std::size_t episode, DetectionId detection) const {
  if (episode >= crops_.size() || crops_[episode].count(detection) == 0) return std::nullopt;
  return episode_ids_[episode] + "/crops/" + std::to_string(detection.value()) + ".png";
}

std::size_t CropIndex::size() const {
  std::size_t n = 0;
  for (const auto& s : crops_) n += s.size();
  return n;
}

namespace {

// The line of each frame id in a session's frames.csv, for error messages.
std::map<std::int64_t, std::size_t> frameLines(const fs::path& frames_csv) {
  std::map<std::int64_t, std::size_t> lines;
  const CsvTable table = CsvTable::read(frames_csv);
  const std::size_t c_id = table.column("frame_id");
  for (const CsvTable::Row& row : table.rows()) {
    std::int64_t id = 0;
    const std::string& f = row.fields[c_id];
    const auto [ptr, err] = std::from_chars(f.data(), f.data() + f.size(), id);
    if (err == std::errc() && ptr == f.data() + f.size()) lines.emplace(id, row.line);
  }
  return lines;
}

struct FrameJob {
  std::size_t episode = 0;
  const Frame* frame = nullptr;
  fs::path image;
  std::vector<const Detection*> detections;
};

}  // namespace

CropRun writeDatasetCrops(const Dataset& dataset, const fs::path& out, const CropOptions& options,
                          int threads) {
  options.validate();
  std::vector<FrameJob> jobs;
  for (std::size_t e = 0; e < dataset.episodes.size(); ++e) {
    const Episode& episode = dataset.episodes[e];
    const fs::path& folder = dataset.sessions.at(e).folder;
    std::map<FrameId, FrameJob> by_frame;
    for (const Detection& d : episode.detections()) {
      FrameJob& job = by_frame[d.frame_id];
      job.detections.push_back(&d);
    }
    std::optional<std::map<std::int64_t, std::size_t>> lines;
    const auto fail = [&](FrameId frame, const std::string& what, const std::string& value) {
      if (!lines) lines = frameLines(folder / "frames.csv");
      const auto it = lines->find(frame.value());
      throw DataError(folder / "frames.csv", it == lines->end() ? 0 : it->second, what, value);
    };
    for (auto& [frame_id, job] : by_frame) {
      job.episode = e;
      job.frame = &episode.frame(frame_id);
      if (!job.frame->image) {
        fail(frame_id,
             "frame " + std::to_string(frame_id.value()) + " holds detections but names no image",
             "image column empty or absent");
      }
      job.image = folder / *job.frame->image;
      std::error_code ec;
      const fs::file_status status = fs::status(job.image, ec);
      if (ec || !fs::exists(status)) fail(frame_id, "image: no such file", job.image.string());
      if (!fs::is_regular_file(status)) {
        fail(frame_id, "image: not a regular file", job.image.string());
      }
      if (fs::file_size(job.image, ec) > kMaxImageFileBytes || ec) {
        fail(frame_id, "image: larger than 64 MiB", job.image.string());
      }
      jobs.push_back(std::move(job));
    }
    fs::create_directories(out / episode.id() / "crops");
  }
  tbb::task_arena arena(workerThreads(threads));
  // Decoding errors are found in parallel; report the first in dataset order.
  std::vector<std::optional<DataError>> errors(jobs.size());
  arena.execute([&] {
    tbb::parallel_for(std::size_t{0}, jobs.size(), [&](std::size_t i) {
      const FrameJob& job = jobs[i];
      const Episode& episode = dataset.episodes[job.episode];
      Image image;
      try {
        image = readImage(job.image, 3);
        if (image.width != episode.camera().width_px ||
            image.height != episode.camera().height_px) {
          throw DataError(job.image, 0,
                          "image is " + std::to_string(image.width) + "x" +
                              std::to_string(image.height) + ", camera.yaml says " +
                              std::to_string(episode.camera().width_px) + "x" +
                              std::to_string(episode.camera().height_px));
        }
      } catch (const DataError& e) {
        errors[i] = e;
        return;
      }
      for (const Detection* d : job.detections) {
        const Image crop = cutCrop(image, cropWindow(d->box_px, options.margin), options.size_px);
        writeStagedFile(out / episode.id() / "crops" / (std::to_string(d->id.value()) + ".png"),
                        encodePng(crop, PngCompression::kStored));
      }
    });
  });
  CropRun run;
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    if (errors[i]) {
      const fs::path& folder = dataset.sessions.at(jobs[i].episode).folder;
      const auto lines = frameLines(folder / "frames.csv");
      const auto it = lines.find(jobs[i].frame->id.value());
      throw DataError(folder / "frames.csv", it == lines.end() ? 0 : it->second,
                      "image: " + errors[i]->message(), jobs[i].image.string());
    }
    run.crops += jobs[i].detections.size();
  }
  run.frames = jobs.size();
  return run;
}

}  // namespace voxmatch::io
