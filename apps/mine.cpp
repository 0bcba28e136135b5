// voxmatch mine DATASET --out DIR --method polygon: mine positive pairs.

#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>

#include <octomap/OcTree.h>

#include "commands.hpp"
#include "map_output.hpp"
#include "mine_config.hpp"
#include "voxmatch/core/error.hpp"
#include "voxmatch/io/atomic_file.hpp"
#include "voxmatch/io/session.hpp"
#include "voxmatch/io/text.hpp"
#include "voxmatch/mining/pair_io.hpp"
#include "voxmatch/mining/polygon_miner.hpp"
#include "voxmatch/mining/voxel_miner.hpp"
#include "voxmatch/sim/scene_io.hpp"

namespace voxmatch::cli {

void readConfig(const std::filesystem::path& file, std::string& method,
                mining::PolygonMinerOptions& p, mining::VoxelMinerOptions& v) {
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
      if (key == "polygon" || key == "voxel" || key == "method") continue;
      if (!value.IsScalar()) throw DataError(file, line, key + ": expected a value");
      const auto number = [&] { return io::parseDouble(value.Scalar(), file, line, key); };
      const auto integer = [&] {
        return static_cast<int>(io::parseInt(value.Scalar(), file, line, key));
      };
      const auto boolean = [&] {
        if (value.Scalar() == "true") return true;
        if (value.Scalar() == "false") return false;
        throw DataError(file, line, key + ": expected true or false", value.Scalar());
      };
      if (key == "max_depth_m") {
        p.max_depth_m = v.max_depth_m = number();
      } else if (key == "min_frame_gap") {
        p.min_frame_gap = v.min_frame_gap = integer();
      } else if (key == "floor_z_m") {
        p.floor_z_m = v.floor_z_m = number();
      } else if (key == "floor_below_body") {
        p.floor_below_body = v.floor_below_body = boolean();
      } else if (key == "min_iou") {
        p.min_iou = number();
      } else if (key == "voxel_size_m") {
        v.voxel_size_m = number();
      } else if (key == "near_m") {
        v.near_m = number();
      } else if (key == "max_object_height_m") {
        v.max_object_height_m = number();
      } else if (key == "max_object_depth_m") {
        v.max_object_depth_m = number();
      } else if (key == "contact_margin_m") {
        v.contact_margin_m = number();
      } else if (key == "floor_contact") {
        v.floor_contact = boolean();
      } else if (key == "floor_slab") {
        v.floor_slab = boolean();
      } else if (key == "carve") {
        v.carve = boolean();
      } else if (key == "prob_hit") {
        v.prob_hit = number();
      } else if (key == "prob_miss") {
        v.prob_miss = number();
      } else if (key == "occupancy_threshold") {
        v.occupancy_threshold = number();
      } else if (key == "min_shared") {
        v.min_shared = integer();
      } else if (key == "min_score") {
        v.min_score = number();
      } else if (key == "track") {
        v.track = boolean();
      } else if (key == "track_min_iou") {
        v.tracker.min_iou = number();
      } else if (key == "track_max_frame_gap") {
        v.tracker.max_frame_gap = integer();
      } else if (key == "track_support") {
        v.track_support = number();
      } else {
        throw DataError(
            file, line,
            "unknown option (max_depth_m, min_frame_gap, floor_z_m, floor_below_body, min_iou, "
            "voxel_size_m, "
            "near_m, max_object_height_m, floor_slab, max_object_depth_m, contact_margin_m, "
            "floor_contact, carve, "
            " prob_hit, prob_miss, "
            "occupancy_threshold, min_shared, min_score, track, track_min_iou, "
            "track_max_frame_gap, track_support)",
            key);
      }
    }
  };
  if (root["method"]) method = root["method"].as<std::string>();
  apply(root);
  for (const char* section : {"polygon", "voxel"}) {
    if (!root[section]) continue;
    if (!root[section].IsMap()) {
      throw DataError(file, static_cast<std::size_t>(root[section].Mark().line + 1),
                      std::string(section) + ": expected a map");
    }
    apply(root[section]);
  }
}

namespace {

struct MineArgs {
  std::string dataset;
  std::filesystem::path out;
  std::optional<std::string> method;  ///< overrides the config's; default polygon
  std::optional<std::filesystem::path> config;
  std::optional<double> max_depth;
  std::optional<double> min_iou;
  std::optional<int> min_frame_gap;
  std::optional<double> floor_z;
  std::optional<double> voxel_size;
  std::optional<double> near;
  std::optional<double> max_object_height;
  std::optional<double> prob_hit;
  std::optional<double> prob_miss;
  std::optional<double> occupancy_threshold;
  std::optional<int> min_shared;
  std::optional<double> min_score;
  bool no_slab = false;
  bool floor_below_body = false;
  std::optional<double> max_object_depth;
  std::optional<double> contact_margin;
  bool no_contact = false;
  bool no_carve = false;
  bool track = false;
  bool no_track = false;
  std::optional<double> track_min_iou;
  std::optional<int> track_max_frame_gap;
  std::optional<double> track_support;
  bool no_maps = false;
  int threads = 0;
  bool force = false;
  io::ReadOptions read;
};

// Reads options from a YAML config: `method:`, shared keys at the top level, and each
// method's keys at the top level or under `polygon:` / `voxel:`.
int runMine(const MineArgs& args) {
  std::string method = "polygon";
  mining::PolygonMinerOptions polygon;
  mining::VoxelMinerOptions voxel;
  if (args.config) readConfig(*args.config, method, polygon, voxel);
  if (args.method) method = *args.method;  // the command line overrides the config
  if (method != "polygon" && method != "voxel") {
    throw OptionError("--method", "must be polygon or voxel", method);
  }
  if (args.max_depth) polygon.max_depth_m = voxel.max_depth_m = *args.max_depth;
  if (args.min_frame_gap) polygon.min_frame_gap = voxel.min_frame_gap = *args.min_frame_gap;
  if (args.floor_z) polygon.floor_z_m = voxel.floor_z_m = *args.floor_z;
  if (args.min_iou) polygon.min_iou = *args.min_iou;
  if (args.voxel_size) voxel.voxel_size_m = *args.voxel_size;
  if (args.near) voxel.near_m = *args.near;
  if (args.max_object_height) voxel.max_object_height_m = *args.max_object_height;
  if (args.prob_hit) voxel.prob_hit = *args.prob_hit;
  if (args.prob_miss) voxel.prob_miss = *args.prob_miss;
  if (args.occupancy_threshold) voxel.occupancy_threshold = *args.occupancy_threshold;
  if (args.min_shared) voxel.min_shared = *args.min_shared;
  if (args.min_score) voxel.min_score = *args.min_score;
  if (args.no_slab) voxel.floor_slab = false;
  if (args.floor_below_body) polygon.floor_below_body = voxel.floor_below_body = true;
  if (args.max_object_depth) voxel.max_object_depth_m = *args.max_object_depth;
  if (args.contact_margin) voxel.contact_margin_m = *args.contact_margin;
  if (args.no_contact) voxel.floor_contact = false;
  if (args.no_carve) voxel.carve = false;
  if (args.track && args.no_track) throw OptionError("--track/--no-track", "choose one");
  if (args.track) voxel.track = true;
  if (args.no_track) voxel.track = false;
  if (args.track_min_iou) voxel.tracker.min_iou = *args.track_min_iou;
  if (args.track_max_frame_gap) voxel.tracker.max_frame_gap = *args.track_max_frame_gap;
  if (args.track_support) voxel.track_support = *args.track_support;
  if (args.threads < 0) {
    throw OptionError("--threads", "must be >= 0 (0: every core)", std::to_string(args.threads));
  }
  std::unique_ptr<mining::Miner> chosen;
  mining::VoxelMiner* voxel_miner = nullptr;
  if (method == "polygon") {
    chosen = std::make_unique<mining::PolygonMiner>(polygon);
  } else {
    auto miner = std::make_unique<mining::VoxelMiner>(voxel);
    voxel_miner = miner.get();
    chosen = std::move(miner);
  }
  const mining::Miner& miner = *chosen;
  const double max_depth = method == "polygon" ? polygon.max_depth_m : voxel.max_depth_m;
  io::StagedFolder staged(args.out, args.force);
  const auto start = std::chrono::steady_clock::now();
  std::vector<io::SessionReport> reports;
  const std::vector<Episode> episodes = io::readDataset(args.dataset, args.read, &reports);
  if (voxel_miner && !args.no_maps) {
    // Simulated homes carry scene.json: the bird's-eye picture then shows the true objects.
    // Read them all before mining so that a malformed one fails before any work is done.
    auto scenes = std::make_shared<std::map<std::string, sim::Scene>>();
    for (const io::SessionReport& r : reports) {
      const auto file = r.folder / "scene.json";
      if (std::filesystem::exists(file)) scenes->emplace(r.episode, sim::readSceneJson(file));
    }
    const auto maps = staged.path() / "maps";
    std::filesystem::create_directories(maps);
    voxel_miner->setMapSink([maps, scenes, size = voxel.voxel_size_m](
                                const Episode& e, std::span<const mining::Pair> pairs,
                                const mining::CarvedMap& map, octomap::OcTree& tree) {
      const auto folder = maps / e.id();
      std::filesystem::create_directories(folder);
      const auto scene = scenes->find(e.id());
      mining::writeVoxelMap(folder, e, pairs, map, tree, size,
                            scene == scenes->end() ? nullptr : &scene->second);
    });
  }
  const bool show_progress = ::isatty(STDERR_FILENO) != 0;
  const auto mining_start = std::chrono::steady_clock::now();
  const mining::PairSet pairs =
      mining::mineDataset(miner, episodes, args.threads, [&](std::size_t done, std::size_t total) {
        if (show_progress) std::cerr << "\rmining episodes: " << done << "/" << total << std::flush;
      });
  if (show_progress) std::cerr << "\n";
  const double mining_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - mining_start).count();
  mining::writeMiningFiles(staged.path(), episodes, pairs);
  staged.commit();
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
      << method << " matching (max depth " << max_depth << " m): " << detections << " detections, "
      << pairs.pairs.size() << " pairs, " << with_positive << " detections with >= 1 positive ("
      << (detections > 0
              ? 100.0 * static_cast<double>(with_positive) / static_cast<double>(detections)
              : 0.0)
      << " %), median " << median << " positives per detection, in " << seconds << " s\n";
  if (voxel_miner) {
    const auto totals = voxel_miner->totals();
    const auto count = [](double n) {
      char text[32];
      if (n >= 1e6) {
        std::snprintf(text, sizeof(text), "%.1f M", n / 1e6);
      } else if (n >= 1e4) {
        std::snprintf(text, sizeof(text), "%.0f k", n / 1e3);
      } else {
        std::snprintf(text, sizeof(text), "%.0f", n);
      }
      return std::string(text);
    };
    const auto incidences = static_cast<double>(totals.incidences);
    out << "voxels: " << count(incidences) << " incidences ("
        << count(mining_seconds > 0 ? incidences / mining_seconds : 0.0) << "/s while mining), "
        << count(static_cast<double>(totals.voxels)) << " distinct voxels, "
        << count(static_cast<double>(totals.carved_voxels)) << " carved or below the threshold\n";
  }
  out << "wrote " << (args.out / "pairs.csv").string() << ", positives.jsonl, groups.csv"
      << (voxel_miner && !args.no_maps ? ", and maps/EPISODE/map.bt, voxels.ply, voxels.png" : "")
      << "\n";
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
  sub->add_option("--method", args->method,
                  "polygon (the paper's floor-polygon baseline, the default) or voxel (3D)");
  sub->add_option("--config", args->config, "YAML file with the options below (flags override it)")
      ->check(CLI::ExistingFile);
  const mining::PolygonMinerOptions polygon_defaults;
  const mining::VoxelMinerOptions voxel_defaults;
  const auto dflt = [](double v) { return " (default " + io::formatDouble(v) + ")"; };
  sub->add_option("--max-depth", args->max_depth,
                  "maximum depth, m" + dflt(polygon_defaults.max_depth_m));
  sub->add_option(
      "--min-iou", args->min_iou,
      "minimum IoU of floor polygons" + dflt(polygon_defaults.min_iou) + "; 0: any overlap");
  sub->add_option("--min-frame-gap", args->min_frame_gap,
                  "pairs need frames at least this far apart" +
                      dflt(static_cast<double>(polygon_defaults.min_frame_gap)));
  sub->add_option("--floor-z", args->floor_z,
                  "floor height in the world frame, m" + dflt(polygon_defaults.floor_z_m));
  sub->add_flag("--floor-below-body", args->floor_below_body,
                "measure --floor-z from each frame's body origin (road data: the road below the "
                "vehicle)");
  sub->add_option("--voxel-size", args->voxel_size,
                  "voxel: voxel edge, m" + dflt(voxel_defaults.voxel_size_m));
  sub->add_option("--near", args->near, "voxel: nearest depth, m" + dflt(voxel_defaults.near_m));
  sub->add_option("--max-object-height", args->max_object_height,
                  "voxel: floor slab height, m" + dflt(voxel_defaults.max_object_height_m));
  sub->add_flag("--no-slab", args->no_slab, "voxel: do not bound frusta by the floor slab");
  sub->add_option("--max-object-depth", args->max_object_depth,
                  "voxel: how far an object reaches beyond its box's floor contact, m" +
                      dflt(voxel_defaults.max_object_depth_m));
  sub->add_option("--contact-margin", args->contact_margin,
                  "voxel: how much nearer than its box's floor contact an object may start, m" +
                      dflt(voxel_defaults.contact_margin_m));
  sub->add_flag("--no-contact", args->no_contact,
                "voxel: do not bound frusta by the floor contact of the box bottom");
  sub->add_flag("--no-carve", args->no_carve, "voxel: no space carving (hits only)");
  sub->add_flag("--track", args->track,
                "voxel: link detections of nearby frames into 2D tracks; pairs within a track "
                "score 1, voxels score pairs across tracks");
  sub->add_flag("--no-track", args->no_track, "voxel: no tracking (overrides the config)");
  sub->add_option("--track-min-iou", args->track_min_iou,
                  "voxel: IoU with a track's predicted box that continues it" +
                      dflt(voxel_defaults.tracker.min_iou));
  sub->add_option("--track-max-frame-gap", args->track_max_frame_gap,
                  "voxel: frames a track may skip" +
                      dflt(static_cast<double>(voxel_defaults.tracker.max_frame_gap)));
  sub->add_option("--track-support", args->track_support,
                  "voxel: fraction of a track's members that must contain a voxel" +
                      dflt(voxel_defaults.track_support));
  sub->add_flag("--no-maps", args->no_maps, "voxel: skip maps/EPISODE/map.bt and voxels.ply");
  sub->add_option("--prob-hit", args->prob_hit,
                  "voxel: OctoMap hit probability" + dflt(voxel_defaults.prob_hit));
  sub->add_option("--prob-miss", args->prob_miss,
                  "voxel: OctoMap miss probability" + dflt(voxel_defaults.prob_miss));
  sub->add_option("--occupancy-threshold", args->occupancy_threshold,
                  "voxel: occupied above" + dflt(voxel_defaults.occupancy_threshold));
  sub->add_option(
      "--min-shared", args->min_shared,
      "voxel: shared voxels a pair needs" + dflt(static_cast<double>(voxel_defaults.min_shared)));
  sub->add_option("--min-score", args->min_score,
                  "voxel: minimum shared / min(voxels)" + dflt(voxel_defaults.min_score));
  sub->add_option("--threads", args->threads, "worker threads (0: every core)")
      ->capture_default_str();
  sub->add_flag("--drop-frames-outside-trajectory", args->read.drop_frames_outside_trajectory,
                "drop (and count) frames outside the trajectory's time span instead of failing");
  sub->add_flag("--force", args->force, "replace an existing output folder");
  sub->callback([args, &runner] { runner = [args] { return runMine(*args); }; });
}

}  // namespace voxmatch::cli
