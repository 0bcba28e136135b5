#pragma once
// Detections as COCO results JSON (detections.json in a session folder):
//
//   {
//     "images":      [{"id": 7, "frame_id": 0, "file_name": "images/000000.png"}, ...],
//     "categories":  [{"id": 1, "name": "sock"}, ...],                       (optional)
//     "annotations": [{"image_id": 7, "category_id": 1, "bbox": [x, y, w, h],
//                      "score": 0.9, "id": 12, "object_id": 3}, ...]
//   }
//
// `annotations` may also be called `results`. A bare JSON list of results (the plain COCO
// results format) is accepted too: its image_id is then the frame id. Each image maps to a frame by
// `frame_id`, or else by `file_name` equal to a frame's image in frames.csv. A detection's id is
// its `id`, or else its index in the list; its label is the category name, or else the category id;
// `object_id` is optional ground truth (on every annotation or on none).

#include <filesystem>
#include <string>
#include <vector>

#include "voxmatch/core/episode.hpp"

namespace voxmatch::io {

/// A detection with where it came from, for error messages.
struct DetectionRecord {
  Detection detection;
  std::size_t line = 0;  ///< 1-based line in a CSV file; 0 for JSON
  std::string location;  ///< "annotations[3]" for JSON; empty for CSV
};

/// Reads detections.json, mapping images to the given frames. Throws DataError naming the
/// file, the JSON location and the value: malformed JSON (with its line), a missing or
/// mistyped field, an image mapping to no frame, an unknown image_id or category_id, a
/// bbox that is not four finite numbers with positive width and height.
[[nodiscard]] std::vector<DetectionRecord> readCocoDetections(const std::filesystem::path& file,
                                                              const std::vector<Frame>& frames);

}  // namespace voxmatch::io
