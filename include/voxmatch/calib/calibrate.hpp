#pragma once
// Calibration of a camera's mounting from a dataset: the alternation of mining and refinement,
// the check, and the report.
//
// Round r mines every episode with the current body_from_camera (the logged one in round 1),
// groups each episode's pairs into objects (union-find), and refines the extrinsic from those
// associations (refineExtrinsic), starting from the previous round's estimate; it stops when
// the estimate moves less than converged_deg and converged_m, when a round gives no estimate,
// or after `rounds` rounds. The check (check.hpp) judges the last round's estimate against the
// logged extrinsic.

#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "voxmatch/calib/check.hpp"
#include "voxmatch/calib/extrinsic_refiner.hpp"
#include "voxmatch/core/episode.hpp"
#include "voxmatch/mining/miner.hpp"
#include "voxmatch/mining/voxel_miner.hpp"

namespace voxmatch::calib {

/// The voxel miner's options for the associations a calibration uses, on top of `base` (a
/// config's or the defaults): min_score kAssociationMinScore, and the score on shared voxels
/// alone with carving on and a 5 cm contact margin — no height, position, label, exclusivity or
/// neighbourhood factor and no completion (docs/calibration.md was measured with these).
/// `voxmatch calibrate` starts from them.
[[nodiscard]] mining::VoxelMinerOptions associationVoxelOptions(
    mining::VoxelMinerOptions base = {});

struct CalibrationOptions {
  RefinerOptions refiner;
  CheckOptions check;
  int rounds = 3;               ///< at most this many mine-then-refine rounds
  double converged_deg = 0.01;  ///< a round that moves the rotation less …
  double converged_m = 0.001;   ///< … and the translation less than this is the last
  int threads = 0;              ///< mining threads (0: every core)
  double max_memory_bytes = 0;  ///< mining's memory budget (mining::MiningRun; 0: no bound)

  /// Throws OptionError naming the field: rounds < 1, a negative or non-finite convergence
  /// bound, negative threads, and the refiner's and the check's options.
  void validate() const;
};

struct CalibrationReport {
  RefinementResult refinement;  ///< the last round's
  CheckResult check;            ///< of the last round's refinement
  int rounds = 0;               ///< rounds run
};

/// Progress of a calibration: (round, 1-based; what it is doing — "mining", "refining", "no
/// estimate", "the estimate moved 0.123 deg, 1.2 mm").
using CalibrationProgress = std::function<void(int round, const std::string& what)>;

/// The episodes with another body_from_camera (the same frames and detections).
[[nodiscard]] std::vector<Episode> withMounting(std::span<const Episode> episodes,
                                                const Eigen::Isometry3d& body_from_camera);

/// The index of the first episode whose camera (K and body_from_camera) differs from the first
/// episode's, or std::nullopt when they all share one.
[[nodiscard]] std::optional<std::size_t> firstCameraMismatch(std::span<const Episode> episodes);

/// The mining step of a round: for every episode, in order, the group of each of its
/// detections (mining::groupDetections of its pairs) when the episodes' camera is mounted at
/// `body_from_camera`.
using RoundGroups =
    std::function<std::vector<std::vector<std::size_t>>(const Eigen::Isometry3d& body_from_camera)>;

/// The mining step in this process: mines withMounting(episodes, body_from_camera) with
/// `miner` (options.threads, options.max_memory_bytes) and groups each episode's pairs.
[[nodiscard]] std::vector<std::vector<std::size_t>> mineGroups(
    std::span<const Episode> episodes, const mining::Miner& miner,
    const CalibrationOptions& options, const Eigen::Isometry3d& body_from_camera);

/// Calibrates the camera the episodes share (the first episode's is the logged extrinsic) with
/// associations mined by `miner` (see the top of this file). Validates the options; throws
/// DataError naming the episode when the episodes do not share one camera
/// (firstCameraMismatch), std::invalid_argument for no episodes. `progress` may be empty.
/// `round_groups`, when given, does each round's mining instead of mineGroups (elsewhere: on
/// the ranks of an MPI job); it must give what mineGroups would, for the same result.
[[nodiscard]] CalibrationReport calibrate(std::span<const Episode> episodes,
                                          const mining::Miner& miner,
                                          const CalibrationOptions& options,
                                          const CalibrationProgress& progress = {},
                                          const RoundGroups& round_groups = {});

/// What the report's JSON and text say beside the figures.
struct ReportContext {
  std::string dataset;             ///< as given
  std::string method;              ///< the miner
  bool with_check = false;         ///< include the verdict
  std::optional<std::string> out;  ///< the refined camera file written, if any
};

/// The report as JSON (pretty-printed, two spaces, ending in a newline): dataset, method,
/// estimate, failure, counts, the solver's figures, per axis (axis, unit, held, status, delta,
/// sigma), body_from_camera, and with the check the verdict, its reason and the tolerances.
[[nodiscard]] std::string reportJson(const CalibrationReport& report,
                                     const CalibrationOptions& options,
                                     const ReportContext& context);

/// The report as text: a summary line, the RMS, the drift model and guided matching, a table
/// of the axes, and with the check the verdict line.
[[nodiscard]] std::string reportText(const CalibrationReport& report,
                                     const CalibrationOptions& options,
                                     const ReportContext& context);

}  // namespace voxmatch::calib
