#pragma once
// Scoring pairs files against a dataset's ground truth across the ranks of a run (one process
// or an MPI job): what `voxmatch evaluate` does, also run by `voxmatch compare` for its runs.

#include <cstddef>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "scale_out.hpp"
#include "voxmatch/dist/cluster.hpp"
#include "voxmatch/eval/explain.hpp"
#include "voxmatch/eval/metrics.hpp"
#include "voxmatch/io/dataset.hpp"
#include "voxmatch/io/session.hpp"

namespace voxmatch::cli {

/// The part of a dataset one rank scores.
struct ScoringShare {
  SessionPlan plan;                 ///< every session and its rank
  std::vector<std::size_t> mine;    ///< this rank's sessions (indices into plan.sessions)
  io::Dataset local;                ///< their episodes, session reports and objects, in order
  std::set<std::string> elsewhere;  ///< the ids of the other ranks' episodes
};

/// Collective: each rank reads its share of `dataset` (planSessions) with its objects and
/// checks its ground truth. Every rank throws the error one process would meet first: reading
/// a session, then an objects.csv, then a session without ground truth (named for `purpose`,
/// as io::Dataset::requireGroundTruth does).
[[nodiscard]] ScoringShare readScoringShare(dist::Cluster& cluster,
                                            const std::filesystem::path& dataset,
                                            const io::ReadOptions& read,
                                            const std::string& purpose);

/// What the scores of several pairs files are: one Evaluation (and, when asked, one breakdown)
/// per file, in order.
struct Scores {
  std::vector<eval::Evaluation> evaluations;
  std::vector<eval::FalsePairBreakdown> breakdowns;
};

/// Collective: scores each pairs file with its options (`options[f]` for `pairs[f]`; the two
/// have the same size) and, when `explain` is given, classifies its false pairs. Each rank reads
/// every file and tallies the rows of its episodes; the root combines the tallies in dataset
/// order (eval::combineTallies), so the figures are those of eval::evaluate on the whole
/// dataset, for any number of ranks. Returns the scores on the root and nothing elsewhere.
/// Every rank throws the error of the first bad row in file order, as mining::readPairsCsv
/// reads them one file after another.
[[nodiscard]] Scores scoreShare(dist::Cluster& cluster, const ScoringShare& share,
                                const std::vector<std::filesystem::path>& pairs,
                                const std::vector<eval::EvaluationOptions>& options,
                                const eval::ExplainOptions* explain);

}  // namespace voxmatch::cli
