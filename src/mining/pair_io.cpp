#include "voxmatch/mining/pair_io.hpp"

#include <algorithm>
#include <charconv>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <unordered_map>
#include <utility>

#include "voxmatch/core/error.hpp"
#include "voxmatch/io/atomic_file.hpp"
#include "voxmatch/io/csv.hpp"
#include "voxmatch/io/text.hpp"

namespace voxmatch::mining {
namespace {

using io::formatDouble;
using nlohmann::json;

std::string pairsCsvHeader(const std::string& extra_column) {
  std::string header = "episode,anchor,positive,anchor_frame,positive_frame,score,method";
  if (!extra_column.empty()) header += ',' + extra_column;
  return header + '\n';
}

void appendPairsRows(std::ostream& out, const PairSet& set) {
  for (const Pair& p : set.pairs) {
    out << io::csvField(set.episodes[p.episode]) << ',' << p.anchor.value() << ','
        << p.positive.value() << ',' << p.anchor_frame.value() << ',' << p.positive_frame.value()
        << ',' << formatDouble(p.score) << ',' << set.method;
    if (!set.extra_column.empty()) out << ',' << formatDouble(p.extra);
    out << '\n';
  }
}

// groups.csv rows of episode `e` of `set`.
void appendGroupsRows(std::ostream& out, const Episode& episode, const PairSet& set,
                      std::size_t e) {
  const auto groups = groupDetections(episode, pairsOfEpisode(set, e));
  const auto& detections = episode.detections();
  for (std::size_t i = 0; i < detections.size(); ++i) {
    out << io::csvField(episode.id()) << ',' << detections[i].id.value() << ',' << groups[i]
        << '\n';
  }
}

// Appends the decimal digits of an integer.
template <typename Int>
void appendInt(std::string& out, Int value) {
  char buffer[24];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof(buffer), value);
  out.append(buffer, end);
}

// positives.jsonl lines of episode `e` of `set` (and of `crops`): the bytes dump() gives for the
// objects of pair_io.hpp, whose keys it writes in sorted order. Each value is written by one
// nlohmann::json serializer (the one dump() and operator<< use, kept for the whole episode
// instead of one per value), so numbers and strings are its bytes without building the objects
// around them.
void appendPositives(std::string& out, const Episode& episode, const PairSet& set, std::size_t e,
                     const io::CropIndex* crops) {
  nlohmann::detail::serializer<json> serializer(nlohmann::detail::output_adapter<char>(out), ' ');
  const auto value = [&](const json& j) { serializer.dump(j, false, false, 0); };
  const auto writeBox = [&](const Box& b) {
    out += '[';
    value(b.x_min);
    out += ',';
    value(b.y_min);
    out += ',';
    value(b.x_max);
    out += ',';
    value(b.y_max);
    out += ']';
  };
  const auto writeCrop = [&](DetectionId id) {
    const auto path = crops ? crops->path(e, id) : std::nullopt;
    if (path) {
      value(*path);
    } else {
      out += "null";
    }
  };
  const auto writeImage = [&](const Frame& f) {
    if (f.image) {
      value(f.image->generic_string());
    } else {
      out += "null";
    }
  };
  std::unordered_map<DetectionId, const Detection*> by_id;
  for (const Detection& d : episode.detections()) by_id.emplace(d.id, &d);
  std::unordered_map<DetectionId, std::vector<std::pair<double, DetectionId>>> positives;
  for (const Pair& p : pairsOfEpisode(set, e)) {
    positives[p.anchor].emplace_back(p.score, p.positive);
    positives[p.positive].emplace_back(p.score, p.anchor);
  }
  const std::string episode_id = json(episode.id()).dump();
  for (const Detection& d : episode.detections()) {
    out += "{\"box\":";
    writeBox(d.box_px);
    out += ",\"crop\":";
    writeCrop(d.id);
    out += ",\"detection\":";
    appendInt(out, d.id.value());
    out += ",\"episode\":";
    out += episode_id;
    out += ",\"frame\":";
    appendInt(out, d.frame_id.value());
    out += ",\"image\":";
    writeImage(episode.frame(d.frame_id));
    out += ",\"label\":";
    value(d.label);
    out += ",\"positives\":[";
    auto it = positives.find(d.id);
    if (it != positives.end()) {
      auto& list = it->second;
      std::sort(list.begin(), list.end(), [](const auto& a, const auto& b) {
        return a.first != b.first ? a.first > b.first : a.second < b.second;
      });
      bool first = true;
      for (const auto& [score, id] : list) {
        const Detection& other = *by_id.at(id);
        out += first ? "{\"box\":" : ",{\"box\":";
        first = false;
        writeBox(other.box_px);
        out += ",\"crop\":";
        writeCrop(id);
        out += ",\"detection\":";
        appendInt(out, id.value());
        out += ",\"frame\":";
        appendInt(out, other.frame_id.value());
        out += ",\"image\":";
        writeImage(episode.frame(other.frame_id));
        out += ",\"score\":";
        value(score);
        out += '}';
      }
    }
    out += "]}\n";
  }
}

const char* const kGroupsCsvHeader = "episode,detection,group\n";

}  // namespace

std::string formatPairsCsv(const PairSet& set) {
  std::ostringstream out;
  out << pairsCsvHeader(set.extra_column);
  appendPairsRows(out, set);
  return out.str();
}

std::string formatGroupsCsv(std::span<const Episode> episodes, const PairSet& set) {
  std::ostringstream out;
  out << kGroupsCsvHeader;
  for (std::size_t e = 0; e < episodes.size(); ++e) appendGroupsRows(out, episodes[e], set, e);
  return out.str();
}

std::string formatPositivesJsonl(std::span<const Episode> episodes, const PairSet& set,
                                 const io::CropIndex* crops) {
  std::string out;
  for (std::size_t e = 0; e < episodes.size(); ++e) {
    appendPositives(out, episodes[e], set, e, crops);
  }
  return out;
}

EpisodeFilesText formatEpisodeFiles(const Episode& episode, const PairSet& set,
                                    const io::CropIndex* crops) {
  if (set.episodes.size() != 1 || set.episodes.front() != episode.id()) {
    throw std::invalid_argument("formatEpisodeFiles: the set must hold this episode alone");
  }
  std::ostringstream pairs, groups;
  std::string positives;
  appendPairsRows(pairs, set);
  appendPositives(positives, episode, set, 0, crops);
  appendGroupsRows(groups, episode, set, 0);
  return {pairs.str(), std::move(positives), groups.str()};
}

MiningFilesWriter::MiningFilesWriter(const std::filesystem::path& folder,
                                     const std::string& extra_column)
    : pairs_(folder / "pairs.csv"),
      positives_(folder / "positives.jsonl"),
      groups_(folder / "groups.csv") {
  pairs_.append(pairsCsvHeader(extra_column));
  groups_.append(kGroupsCsvHeader);
}

void MiningFilesWriter::append(const EpisodeFilesText& text) {
  pairs_.append(text.pairs_csv);
  positives_.append(text.positives_jsonl);
  groups_.append(text.groups_csv);
}

void MiningFilesWriter::close() {
  pairs_.close();
  positives_.close();
  groups_.close();
}

void writeMiningFiles(const std::filesystem::path& folder, std::span<const Episode> episodes,
                      const PairSet& set, const io::CropIndex* crops) {
  io::writeFileAtomically(folder / "pairs.csv", formatPairsCsv(set));
  io::writeFileAtomically(folder / "positives.jsonl", formatPositivesJsonl(episodes, set, crops));
  io::writeFileAtomically(folder / "groups.csv", formatGroupsCsv(episodes, set));
}

void writeMiningOutputs(const std::filesystem::path& folder, std::span<const Episode> episodes,
                        const PairSet& set, bool replace_existing, const io::CropIndex* crops) {
  io::StagedFolder staged(folder, replace_existing);
  writeMiningFiles(staged.path(), episodes, set, crops);
  staged.commit();
}

PairSet readPairsCsv(const std::filesystem::path& file, std::span<const Episode> episodes) {
  return readPairsCsv(file, episodes, {});
}

PairSet readPairsCsv(const std::filesystem::path& file, std::span<const Episode> episodes,
                     const std::set<std::string>& elsewhere) {
  const io::CsvTable table = io::CsvTable::read(file);
  const std::size_t c_episode = table.column("episode");
  const std::size_t c_anchor = table.column("anchor");
  const std::size_t c_positive = table.column("positive");
  const std::size_t c_anchor_frame = table.column("anchor_frame");
  const std::size_t c_positive_frame = table.column("positive_frame");
  const std::size_t c_score = table.column("score");
  const std::size_t c_method = table.column("method");
  PairSet set;
  for (const Episode& e : episodes) set.episodes.push_back(e.id());
  std::map<std::string, std::size_t> episode_index;
  for (std::size_t i = 0; i < episodes.size(); ++i) episode_index.emplace(episodes[i].id(), i);
  // The method's own column, when there is one after the standard seven.
  std::optional<std::size_t> c_extra;
  for (std::size_t i = 0; i < table.header().size(); ++i) {
    if (i != c_episode && i != c_anchor && i != c_positive && i != c_anchor_frame &&
        i != c_positive_frame && i != c_score && i != c_method) {
      c_extra = i;
      set.extra_column = table.header()[i];
      break;
    }
  }
  std::vector<std::unordered_map<DetectionId, const Detection*>> detection_of(episodes.size());
  for (std::size_t i = 0; i < episodes.size(); ++i) {
    for (const Detection& d : episodes[i].detections()) detection_of[i].emplace(d.id, &d);
  }
  std::map<std::tuple<std::size_t, std::int64_t, std::int64_t>, std::size_t> seen;
  for (const auto& row : table.rows()) {
    const auto fail = [&](const std::string& message, const std::string& value) {
      throw DataError(file, row.line, message, value);
    };
    const auto e = episode_index.find(row.fields[c_episode]);
    const bool here = e != episode_index.end();
    if (!here && elsewhere.count(row.fields[c_episode]) == 0)
      fail("unknown episode (not in the dataset)", row.fields[c_episode]);
    Pair p;
    p.episode = here ? e->second : 0;
    p.anchor = DetectionId(io::parseInt(row.fields[c_anchor], file, row.line, "anchor"));
    p.positive = DetectionId(io::parseInt(row.fields[c_positive], file, row.line, "positive"));
    p.anchor_frame =
        FrameId(io::parseInt(row.fields[c_anchor_frame], file, row.line, "anchor_frame"));
    p.positive_frame =
        FrameId(io::parseInt(row.fields[c_positive_frame], file, row.line, "positive_frame"));
    p.score = io::parseDouble(row.fields[c_score], file, row.line, "score");
    if (c_extra) p.extra = io::parseDouble(row.fields[*c_extra], file, row.line, set.extra_column);
    if (!(p.score >= 0.0 && p.score <= 1.0)) fail("score outside [0, 1]", row.fields[c_score]);
    if (set.method.empty()) set.method = row.fields[c_method];
    if (row.fields[c_method] != set.method)
      fail("mixed methods in one file (first was " + set.method + ")", row.fields[c_method]);
    if (!here) continue;  // the rest needs the episode's detections: its reader checks it
    const Episode& episode = episodes[e->second];
    for (const auto& [id, frame, name] : {std::tuple{p.anchor, p.anchor_frame, "anchor"},
                                          std::tuple{p.positive, p.positive_frame, "positive"}}) {
      const auto it = detection_of[p.episode].find(id);
      if (it == detection_of[p.episode].end()) {
        fail(std::string(name) + ": unknown detection in episode " + episode.id(),
             std::to_string(id.value()));
      }
      if (it->second->frame_id != frame) {
        fail(std::string(name) + "_frame: not the detection's frame (" +
                 std::to_string(it->second->frame_id.value()) + ")",
             std::to_string(frame.value()));
      }
    }
    if (p.anchor_frame == p.positive_frame)
      fail("pair within one frame", std::to_string(p.anchor_frame.value()));
    const auto key = std::make_tuple(p.episode, std::min(p.anchor, p.positive).value(),
                                     std::max(p.anchor, p.positive).value());
    if (!seen.emplace(key, row.line).second) {
      fail("duplicate pair (first on line " + std::to_string(seen[key]) + ")",
           std::to_string(p.anchor.value()) + "-" + std::to_string(p.positive.value()));
    }
    set.pairs.push_back(p);
  }
  set.normalize();
  return set;
}

}  // namespace voxmatch::mining
