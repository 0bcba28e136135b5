#pragma once
// Mining outputs (all three written by every miner):
//  - pairs.csv: episode,anchor,positive,anchor_frame,positive_frame,score,method,<extra>
//    one row per pair (anchor < positive), <extra> the method's own column (overlap_area for
//    polygon matching, shared_voxels for the voxel miner);
//  - positives.jsonl: one JSON object per detection, in dataset order:
//    {"episode", "detection", "frame", "image", "crop", "box": [x_min, y_min, x_max, y_max],
//     "label", "positives": [{"detection", "frame", "image", "crop", "box", "score"}, …]}
//    (image: the frame's image as frames.csv names it, relative to the session folder, or
//    null; crop: the detection's crop relative to the crop root, SESSION/crops/ID.png, or
//    null when there is none; positives by descending score, then id);
//  - groups.csv: episode,detection,group — every detection, groups numbered per episode.

#include <filesystem>
#include <set>
#include <span>
#include <string>
#include <vector>

#include "voxmatch/core/episode.hpp"
#include "voxmatch/io/atomic_file.hpp"
#include "voxmatch/io/crops.hpp"
#include "voxmatch/mining/pair_set.hpp"

namespace voxmatch::mining {

[[nodiscard]] std::string formatPairsCsv(const PairSet& set);
[[nodiscard]] std::string formatGroupsCsv(std::span<const Episode> episodes, const PairSet& set);
/// `crops` (may be null: every crop null) says which detections have a crop.
[[nodiscard]] std::string formatPositivesJsonl(std::span<const Episode> episodes,
                                               const PairSet& set,
                                               const io::CropIndex* crops = nullptr);

/// One episode's share of the three files: what writeMiningFiles writes for it, headers aside.
struct EpisodeFilesText {
  std::string pairs_csv;
  std::string positives_jsonl;
  std::string groups_csv;
};

/// The rows of the three files for `episode`, from a normalised `set` that holds its pairs
/// alone (set.episodes == {episode.id()}, Pair::episode 0) and a `crops` index (may be null)
/// scanned for it alone. Appending these, episode after episode, to the headers gives the bytes
/// writeMiningFiles writes for the whole dataset. Throws std::invalid_argument when the set
/// holds another or more than one episode.
[[nodiscard]] EpisodeFilesText formatEpisodeFiles(const Episode& episode, const PairSet& set,
                                                  const io::CropIndex* crops = nullptr);

/// pairs.csv, positives.jsonl and groups.csv written episode by episode (streaming): the
/// constructor creates the files in an existing folder (meant to be a StagedFolder's) with
/// their headers, for a method whose pairs carry `extra_column` (PairSet::extra_column).
/// Throws DataError naming the file when one cannot be created or written.
class MiningFilesWriter {
 public:
  MiningFilesWriter(const std::filesystem::path& folder, const std::string& extra_column);
  /// Appends one episode's rows; episodes must come in dataset order.
  void append(const EpisodeFilesText& text);
  /// Flushes and closes the files; a write error surfaces here at the latest.
  void close();

 private:
  io::StagedFileStream pairs_;
  io::StagedFileStream positives_;
  io::StagedFileStream groups_;
};

/// Writes pairs.csv, positives.jsonl and groups.csv into an existing folder.
void writeMiningFiles(const std::filesystem::path& folder, std::span<const Episode> episodes,
                      const PairSet& set, const io::CropIndex* crops = nullptr);

/// Writes pairs.csv, positives.jsonl and groups.csv into `folder`, built under a temporary
/// name and renamed into place. Throws DataError when the folder exists and
/// `replace_existing` is false.
void writeMiningOutputs(const std::filesystem::path& folder, std::span<const Episode> episodes,
                        const PairSet& set, bool replace_existing,
                        const io::CropIndex* crops = nullptr);

/// A pairs.csv read back, matched against a dataset: Pair::episode indexes `episodes`.
/// Throws DataError(file, line, …) for a missing column, a malformed number, an unknown
/// episode, detection or frame, a frame that is not the detection's, a pair of one frame,
/// a score outside [0, 1], mixed methods, or a duplicate pair.
[[nodiscard]] PairSet readPairsCsv(const std::filesystem::path& file,
                                   std::span<const Episode> episodes);

/// readPairsCsv for the part of a dataset that `episodes` holds (one rank's share): rows of
/// the dataset's other episodes, named in `elsewhere`, are checked up to their detections
/// (episode, numbers, score, method) and then left out, so that the error at the first bad
/// line is the one the whole file gives, as long as the episodes holding the rows are read
/// by someone.
[[nodiscard]] PairSet readPairsCsv(const std::filesystem::path& file,
                                   std::span<const Episode> episodes,
                                   const std::set<std::string>& elsewhere);

}  // namespace voxmatch::mining
