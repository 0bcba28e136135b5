#pragma once
// Quality of mined pairs against ground-truth object ids.
//
// Truth: two detections of different frames of one episode show the same object when they
// carry the same object_id ≥ 0. Detections with object_id −1 are the detector's false
// positives: every pair touching one is wrong. Classes are the detections' labels.

#include <map>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "voxmatch/core/episode.hpp"
#include "voxmatch/io/objects_csv.hpp"
#include "voxmatch/mining/pair_set.hpp"

namespace voxmatch::eval {

struct EvaluationOptions {
  /// A truth pair is "reachable" when both detections' objects lie within this horizontal
  /// distance of their cameras (object centres from objects.csv): the pairs a miner bounded
  /// by this max depth could find at all.
  double max_depth_m = 0.7;
  /// Points of the precision–recall curve kept in the output (evenly spaced in rank).
  int curve_points = 101;
  /// The precision a high-precision operating point must reach (recall_at_precision).
  double target_precision = 0.95;

  /// Throws OptionError naming the field (max_depth_m in (0, 100], curve_points in 2–10000,
  /// target_precision in [0, 1]).
  void validate() const;
};

struct ClassMetrics {
  std::string label;
  std::size_t predicted = 0;  ///< positives (directed) of detections of this class
  std::size_t right = 0;      ///< … of which right
  std::size_t truth = 0;      ///< true positives (directed) of detections of this class
  double precision = 0.0;     ///< right / predicted (0 when nothing was predicted)
  double recall = 0.0;        ///< right / truth (0 when there is no truth)
};

struct CurvePoint {
  double threshold = 0.0;  ///< pairs with score ≥ threshold
  double precision = 0.0;
  double recall = 0.0;
};

struct Evaluation {
  std::string method;
  std::size_t episodes = 0;
  std::size_t detections = 0;
  // Pairs.
  std::size_t pairs = 0;
  std::size_t right_pairs = 0;
  std::size_t truth_pairs = 0;  ///< cross-frame same-object pairs
  double precision = 0.0;
  double recall = 0.0;
  double f1 = 0.0;
  /// Only when every episode has objects.csv.
  std::optional<std::size_t> reachable_truth_pairs;
  std::optional<double> reachable_recall;
  // Anchors.
  double anchor_precision = 0.0;  ///< mean over detections with positives of the right share
  double coverage = 0.0;          ///< share of detections with ≥ 1 positive
  double right_coverage = 0.0;    ///< share of detections with ≥ 1 right positive
  double class_purity = 0.0;      ///< share of pairs whose two detections share a label
  // Classes (labels with truth or predictions), and their macro (balanced) means over the
  // classes that have predictions (precision) or truth (recall).
  std::vector<ClassMetrics> per_class;
  double macro_precision = 0.0;
  double macro_recall = 0.0;
  // Groups (union-find of the pairs) against objects (false positives as singletons).
  double bcubed_precision = 0.0;
  double bcubed_recall = 0.0;
  double bcubed_f1 = 0.0;
  double fowlkes_mallows = 0.0;
  // Ranking by pair score.
  std::vector<CurvePoint> pr_curve;
  double average_precision = 0.0;  ///< Σ (R_k − R_{k−1}) · P_k over distinct thresholds
  /// The highest recall of any score threshold whose precision reaches target_precision
  /// (0 when none does): what the method yields as a high-precision miner.
  double recall_at_precision = 0.0;
  // View diversity of right positives.
  std::optional<double>
      median_view_angle_deg;  ///< between camera→object directions; needs objects.csv
  std::optional<double> median_frame_gap;  ///< frames apart, in episode frame order
};

/// Evaluates `pairs` (normalised, Pair::episode indexing `episodes`). `objects[i]` is the
/// objects.csv of episode i, or empty when it has none (then reachability and view angles
/// are left out for the whole dataset). Throws std::invalid_argument when an episode has no
/// ground truth or a pair names an unknown detection.
[[nodiscard]] Evaluation evaluate(std::span<const Episode> episodes, const mining::PairSet& pairs,
                                  std::span<const std::map<ObjectId, io::ObjectTruth>> objects,
                                  const EvaluationOptions& options);

/// One episode's share of an Evaluation: its counts, its sums and its pairs' scores, which
/// combineTallies adds up. Episodes tallied apart — on several threads or MPI ranks — and
/// combined in dataset order give exactly what evaluate() gives for them together.
struct EvaluationTally {
  std::size_t detections = 0;
  std::size_t pairs = 0;
  std::size_t right_pairs = 0;
  double truth_pairs = 0.0;
  bool has_objects = false;  ///< the episode has objects.csv (reachability, view angles)
  double reachable_truth = 0.0;
  std::size_t reachable_right = 0;
  std::size_t pure = 0;  ///< pairs within one label
  double anchor_precision_sum = 0.0;
  std::size_t anchors = 0;
  std::size_t covered_right = 0;
  double bcubed_p = 0.0;
  double bcubed_r = 0.0;
  double fm_tp = 0.0;
  double fm_p = 0.0;
  double fm_q = 0.0;
  std::map<std::string, ClassMetrics> classes;  ///< counts only (precision, recall 0)
  std::vector<std::pair<double, bool>> ranked;  ///< (score, right) per pair, in pair order
  std::vector<double> gaps;                     ///< frame gaps of right pairs
  std::vector<double> angles;                   ///< view angles of right pairs (with objects)
};

/// The tally of one episode and its pairs (`pairs` all of that episode; Pair::episode is
/// ignored); `objects` its objects.csv, or empty. Throws std::invalid_argument when the
/// episode has no ground truth or a pair names a detection it does not have.
[[nodiscard]] EvaluationTally tallyEpisode(const Episode& episode,
                                           std::span<const mining::Pair> pairs,
                                           const std::map<ObjectId, io::ObjectTruth>& objects,
                                           const EvaluationOptions& options);

/// The Evaluation of episodes from their tallies, in dataset order (`method`: the pairs'
/// method). Reachability and view angles are reported only when every episode has objects.
[[nodiscard]] Evaluation combineTallies(std::span<const EvaluationTally> tallies,
                                        const std::string& method,
                                        const EvaluationOptions& options);

/// A tally as bytes (to send between processes), and back: unpackTally(packTally(t)) equals
/// t field for field. unpackTally throws std::runtime_error on bytes cut short.
[[nodiscard]] std::string packTally(const EvaluationTally& tally);
[[nodiscard]] EvaluationTally unpackTally(std::string_view bytes);

/// (name, value) of every scalar metric of `e`, in print order (episodes, detections, pairs,
/// right_pairs, truth_pairs, precision, recall, f1, [reachable_truth_pairs, reachable_recall,]
/// anchor_precision, …, recall_at_precision[, median_view_angle_deg][, median_frame_gap]);
/// absent optional metrics are left out. Counts are given as doubles.
[[nodiscard]] std::vector<std::pair<std::string, double>> scalarMetrics(const Evaluation& e);

}  // namespace voxmatch::eval
