// voxmatch mine DATASET --out DIR --method polygon: mine positive pairs.

#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <iostream>
#include <memory>
#include <sstream>

#include "commands.hpp"
#include "voxmatch/core/error.hpp"
#include "voxmatch/io/session.hpp"
#include "voxmatch/io/text.hpp"
#include "voxmatch/mining/pair_io.hpp"
#include "voxmatch/mining/polygon_miner.hpp"

namespace voxmatch::cli {
namespace {

struct MineArgs {
  std::string dataset;
  std::filesystem::path out;
  std::string method = "polygon";
  std::optional<std::filesystem::path> config;
  std::optional<double> max_depth;
  std::optional<double> min_iou;
  std::optional<int> min_frame_gap;
  std::optional<double> floor_z;
  int threads = 0;
  bool force = false;
  io::ReadOptions read;
};

// Reads polygon options from a YAML config: keys at the top level or under `polygon:`.
void readConfig(const std::filesystem::path& file, std::string& method,
                mining::PolygonMinerOptions& o) {
  YAML::Node root;
  try {
    root = YAML::Load(io::readFile(file));
  } catch (const YAML::Exception& e) {
    throw DataError(file, static_cast<std::size_t>(e.mark.line + 1), "malformed YAML", e.msg);
  }
  if (!root.IsMap()) throw DataError(file, 1, "expected a YAML map of options");
  const auto apply = [&](const YAML::Node& map) {
    for (const auto& item : map) {
      const std::string key = item.first.as<std::string>();
      const YAML::Node& value = item.second;
      const auto line = static_cast<std::size_t>(value.Mark().line + 1);
      if (key == "polygon" || key == "method") continue;
      if (!value.IsScalar()) throw DataError(file, line, key + ": expected a value");
      if (key == "max_depth_m") {
        o.max_depth_m = io::parseDouble(value.Scalar(), file, line, key);
      } else if (key == "min_iou") {
        o.min_iou = io::parseDouble(value.Scalar(), file, line, key);
      } else if (key == "min_frame_gap") {
        o.min_frame_gap = static_cast<int>(io::parseInt(value.Scalar(), file, line, key));
      } else if (key == "floor_z_m") {
        o.floor_z_m = io::parseDouble(value.Scalar(), file, line, key);
      } else {
        throw DataError(file, line,
                        "unknown option (max_depth_m, min_iou, min_frame_gap, floor_z_m)", key);
      }
    }
  };
  if (root["method"]) method = root["method"].as<std::string>();
  apply(root);
  if (root["polygon"]) {
    if (!root["polygon"].IsMap())
      throw DataError(file, static_cast<std::size_t>(root["polygon"].Mark().line + 1),
                      "polygon: expected a map");
    apply(root["polygon"]);
  }
}

int runMine(const MineArgs& args) {
  std::string method = args.method;
  mining::PolygonMinerOptions options;
  if (args.config) readConfig(*args.config, method, options);
  if (method != "polygon") throw OptionError("--method", "must be polygon", method);
  if (args.max_depth) options.max_depth_m = *args.max_depth;
  if (args.min_iou) options.min_iou = *args.min_iou;
  if (args.min_frame_gap) options.min_frame_gap = *args.min_frame_gap;
  if (args.floor_z) options.floor_z_m = *args.floor_z;
  if (args.threads < 0)
    throw OptionError("--threads", "must be >= 0 (0: every core)", std::to_string(args.threads));
  const mining::PolygonMiner miner(options);
  if (std::filesystem::exists(args.out) && !args.force) {
    throw DataError(args.out, 0, "output already exists (pass --force to replace it)");
  }

  const auto start = std::chrono::steady_clock::now();
  const std::vector<Episode> episodes = io::readDataset(args.dataset, args.read);
  const bool show_progress = ::isatty(STDERR_FILENO) != 0;
  const mining::PairSet pairs =
      mining::mineDataset(miner, episodes, args.threads, [&](std::size_t done, std::size_t total) {
        if (show_progress) std::cerr << "\rmining episodes: " << done << "/" << total << std::flush;
      });
  if (show_progress) std::cerr << "\n";
  mining::writeMiningOutputs(args.out, episodes, pairs, args.force);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  std::size_t detections = 0;
  std::vector<std::size_t> positives;
  for (std::size_t e = 0; e < episodes.size(); ++e) {
    std::unordered_map<DetectionId, std::size_t> count;
    for (const auto& p : mining::pairsOfEpisode(pairs, e)) {
      ++count[p.anchor];
      ++count[p.positive];
    }
    for (const Detection& d : episodes[e].detections()) {
      ++detections;
      const auto it = count.find(d.id);
      positives.push_back(it == count.end() ? 0 : it->second);
    }
  }
  const std::size_t with_positive = static_cast<std::size_t>(
      std::count_if(positives.begin(), positives.end(), [](std::size_t n) { return n > 0; }));
  std::sort(positives.begin(), positives.end());
  const double median = positives.empty() ? 0.0
                        : positives.size() % 2 == 1
                            ? static_cast<double>(positives[positives.size() / 2])
                            : 0.5 * static_cast<double>(positives[positives.size() / 2 - 1] +
                                                        positives[positives.size() / 2]);
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(1);
  out << "mined " << episodes.size() << " episode" << (episodes.size() == 1 ? "" : "s") << " with "
      << method << " matching (max depth " << options.max_depth_m << " m): " << detections
      << " detections, " << pairs.pairs.size() << " pairs, " << with_positive
      << " detections with >= 1 positive ("
      << (detections > 0
              ? 100.0 * static_cast<double>(with_positive) / static_cast<double>(detections)
              : 0.0)
      << " %), median " << median << " positives per detection, in " << seconds << " s\n"
      << "wrote " << (args.out / "pairs.csv").string() << ", positives.jsonl, groups.csv\n";
  std::cout << out.str();
  return kExitOk;
}

}  // namespace

void registerMine(CLI::App& app, Runner& runner) {
  auto args = std::make_shared<MineArgs>();
  CLI::App* sub = app.add_subcommand(
      "mine", "Mine positive pairs of detections (pairs.csv, positives.jsonl, groups.csv)");
  sub->add_option("dataset", args->dataset, "session folder, or folder of session folders")
      ->required();
  sub->add_option("--out", args->out, "output folder")->required();
  sub->add_option("--method", args->method, "polygon (the paper's floor-polygon baseline)")
      ->capture_default_str();
  sub->add_option("--config", args->config, "YAML file with the options below (flags override it)")
      ->check(CLI::ExistingFile);
  sub->add_option("--max-depth", args->max_depth, "maximum depth, m (default 0.7)");
  sub->add_option("--min-iou", args->min_iou,
                  "minimum IoU of floor polygons (default 0: any overlap)");
  sub->add_option("--min-frame-gap", args->min_frame_gap,
                  "pairs need frames at least this far apart (default 0)");
  sub->add_option("--floor-z", args->floor_z, "floor height in the world frame, m (default 0)");
  sub->add_option("--threads", args->threads, "worker threads (0: every core)")
      ->capture_default_str();
  sub->add_flag("--drop-frames-outside-trajectory", args->read.drop_frames_outside_trajectory,
                "drop (and count) frames outside the trajectory's time span instead of failing");
  sub->add_flag("--force", args->force, "replace an existing output folder");
  sub->callback([args, &runner] { runner = [args] { return runMine(*args); }; });
}

}  // namespace voxmatch::cli
