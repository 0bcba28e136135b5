#pragma once
// Comparative studies of the miners (`voxmatch compare`): a grid of settings per dataset, the
// runs it expands to, and the reports of their evaluations — a Markdown table, CSV, JSON and
// PNG charts (precision–recall curves; precision, recall and balanced precision against max
// depth).
//
// A study names datasets (session folders, or simulator presets to generate) and a grid:
// methods × max depths, and for the voxel miner also × voxel sizes × carving on/off. The
// polygon miner has no voxel size or carving, so it contributes one run per dataset and depth.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "voxmatch/eval/metrics.hpp"
#include "voxmatch/eval/plot.hpp"
#include "voxmatch/mining/voxel_miner.hpp"

namespace voxmatch::eval {

/// One cell of a study: a dataset mined by one method with one setting.
struct RunSetting {
  std::string dataset;  ///< the dataset's name in the study
  std::string method;   ///< "polygon" or "voxel"
  double max_depth_m = 0.7;
  std::optional<double> voxel_size_m;  ///< voxel runs only
  std::optional<bool> carve;           ///< voxel runs only

  /// A file-name-safe id, unique within a study: `DATASET_polygon_d0.70`,
  /// `DATASET_voxel_d0.70_v0.020_carve` (or `_nocarve`).
  [[nodiscard]] std::string id() const;
  /// What the run is, for tables and legends: `polygon`, `voxel 2 cm` or
  /// `voxel 2 cm no carving` (the max depth is shown separately).
  [[nodiscard]] std::string variant() const;
};

/// The swept settings. Every list must be non-empty and hold no repeats.
struct StudyGrid {
  std::vector<std::string> methods = {"polygon", "voxel"};
  std::vector<double> max_depths_m = {0.7};
  std::vector<double> voxel_sizes_m = {0.02};
  std::vector<bool> carve = {mining::VoxelMinerOptions{}.carve};  ///< the miner's default

  /// Throws OptionError naming the list: empty, a repeat, an unknown method, a max depth
  /// outside (0, 100] m or a voxel size outside (0, 1] m.
  void validate() const;
  /// The runs of one dataset, in order: for each max depth, polygon (when listed), then the
  /// voxel runs by voxel size and carving. Validates first.
  [[nodiscard]] std::vector<RunSetting> expand(const std::string& dataset) const;
};

/// A dataset of a study: an existing folder, or a simulator preset to generate.
struct StudyDataset {
  std::string name;                    ///< unique in the study; letters, digits, '-', '_' and '.'
  std::filesystem::path path;          ///< session folder or folder of sessions; empty for a preset
  std::string preset;                  ///< tiny, demo or paper when path is empty
  std::optional<std::string> clutter;  ///< preset only: sparse, normal, cluttered or mixed
  std::optional<std::uint64_t> seed;   ///< preset only
  std::optional<int> homes;            ///< preset only
  /// A `voxmatch mine` YAML file applied to every run of this dataset (floor height, slab,
  /// …); the grid's settings override it.
  std::optional<std::filesystem::path> mine_config;
};

struct StudyConfig {
  std::vector<StudyDataset> datasets;
  StudyGrid grid;
  double target_precision = 0.95;  ///< for recall_at_precision

  /// Throws OptionError: no datasets, a repeated or ill-formed name, a dataset with both or
  /// neither of path and preset, an unknown preset or clutter level, preset-only fields on a
  /// folder, homes < 1, a bad grid, target_precision outside [0, 1].
  void validate() const;
};

/// Reads a study file:
///
///     datasets:
///       - {name: homes, preset: demo, seed: 7, clutter: [sparse, cluttered]}
///       - {name: kitti, path: kitti/, mine_config: road.yaml}
///     methods: [polygon, voxel]
///     max_depth_m: [0.5, 0.6, 0.7]     # or "0.5:1.0:0.1"
///     voxel_size_m: [0.02]
///     carve: [true, false]
///     target_precision: 0.95
///
/// A preset dataset with a list of clutter levels becomes one dataset per level, named
/// `NAME_LEVEL`. Relative paths are relative to the file's folder. Throws DataError naming the
/// file and line of malformed YAML, an unknown key, a value of the wrong type or an empty
/// `datasets:` list, and validates the result (OptionError). `datasets:` may be left out (the
/// command line then names the dataset): the grid is validated alone.
[[nodiscard]] StudyConfig readStudyConfig(const std::filesystem::path& file);

/// Parses a list of numbers: `0.5,0.6,0.7`, or a range `START:STOP:STEP` with STOP included
/// (`0.5:1.0:0.1` gives 0.5, 0.6, …, 1.0, each rounded to 1e-9). Throws OptionError naming
/// `option` for an empty list, a malformed or non-finite number, or a range whose step is not
/// positive, whose stop is below its start, or which has more than 1000 values.
[[nodiscard]] std::vector<double> parseNumberList(std::string_view text, const std::string& option);

/// A finished run: its setting, the evaluation of its pairs, and what it cost.
struct RunResult {
  RunSetting setting;
  Evaluation evaluation;
  double seconds = 0.0;              ///< wall time of the mining run (reading, mining, writing)
  double peak_rss_mib = 0.0;         ///< peak resident memory of the mining run
  std::filesystem::path pairs_file;  ///< relative to the study's output folder
};

/// The study as a Markdown document: per dataset a table with one row per run (pairs,
/// precision, recall, F1, balanced precision and recall, average precision, recall at the
/// target precision, B-cubed F1, coverage, seconds, peak memory, detections/s), then a line per
/// max depth comparing the best voxel run to polygon matching.
[[nodiscard]] std::string comparisonMarkdown(std::span<const RunResult> results,
                                             double target_precision);
/// One CSV row per run: the setting (voxel_size_m and carve empty for polygon runs), time,
/// memory, and every scalar metric of scalarMetrics() by name.
[[nodiscard]] std::string comparisonCsv(std::span<const RunResult> results);
/// The study as JSON: {"target_precision", "runs": [{setting, cost, metrics, per_class,
/// pr_curve}]}.
[[nodiscard]] std::string comparisonJson(std::span<const RunResult> results,
                                         double target_precision);

/// The study's charts with their file names: per dataset and max depth, `pr_DATASET_dD.png`
/// with the precision–recall curves of its runs (at most 10); per dataset with two or more max
/// depths, `precision_vs_depth_DATASET.png`, `recall_vs_depth_DATASET.png` and
/// `balanced_precision_vs_depth_DATASET.png`, a line per variant.
[[nodiscard]] std::vector<std::pair<std::string, Chart>> comparisonCharts(
    std::span<const RunResult> results);

}  // namespace voxmatch::eval
