#include "scoring.hpp"

#include <optional>

#include "voxmatch/core/error.hpp"
#include "voxmatch/core/in_order.hpp"
#include "voxmatch/dist/assignment.hpp"
#include "voxmatch/mining/pair_io.hpp"

namespace voxmatch::cli {

ScoringShare readScoringShare(dist::Cluster& cluster, const std::filesystem::path& dataset,
                              const io::ReadOptions& read, const std::string& purpose) {
  ScoringShare share;
  share.plan = planSessions(cluster, dataset);
  const std::uint64_t n = share.plan.sessions.size();
  share.mine = dist::itemsOf(share.plan.owner, cluster.rank());
  const std::vector<std::size_t>& mine = share.mine;
  io::Dataset& local = share.local;
  local.episodes.resize(mine.size());
  local.sessions.resize(mine.size());
  local.objects.resize(mine.size());
  cluster.agree("score: read the sessions", [&](std::uint64_t& failure_key) {
    struct Read {
      std::optional<Episode> episode;
      io::SessionReport report;
      std::exception_ptr error;
    };
    forEachInOrder(
        mine.size(), read.threads,
        [&](std::size_t k) {
          Read r;
          try {
            r.episode = io::readSession(share.plan.sessions[mine[k]], read, &r.report);
          } catch (...) {
            r.error = std::current_exception();
          }
          return r;
        },
        [&](std::size_t k, Read& r) {
          if (r.error) {
            failure_key = mine[k];
            std::rethrow_exception(r.error);
          }
          local.episodes[k] = std::move(*r.episode);
          local.sessions[k] = std::move(r.report);
        });
  });
  cluster.agree("score: read the objects", [&](std::uint64_t& failure_key) {
    for (std::size_t k = 0; k < mine.size(); ++k) {
      failure_key = n + mine[k];
      local.objects[k] = io::readSessionObjects(local.sessions[k].folder, local.episodes[k]);
    }
  });
  cluster.agree("score: ground truth", [&](std::uint64_t& failure_key) {
    for (std::size_t k = 0; k < mine.size(); ++k) {
      if (!local.episodes[k].hasGroundTruth()) {
        failure_key = 2 * n + mine[k];
        break;
      }
    }
    local.requireGroundTruth(purpose);
  });
  // Every episode's id, for the rows of other ranks' episodes.
  dist::Packer ids;
  for (const Episode& e : local.episodes) ids.str(e.id());
  dist::Packer all;
  for (const std::string& part : cluster.gather(ids.take())) all.str(part);
  const std::string bytes = cluster.broadcast(all.take());
  dist::Unpacker parts(bytes);
  for (int r = 0; r < cluster.size(); ++r) {
    const std::string part = parts.str();
    dist::Unpacker u(part);
    while (!u.done()) share.elsewhere.insert(u.str());
  }
  for (const Episode& e : local.episodes) share.elsewhere.erase(e.id());
  return share;
}

Scores scoreShare(dist::Cluster& cluster, const ScoringShare& share,
                  const std::vector<std::filesystem::path>& pairs,
                  const std::vector<eval::EvaluationOptions>& options,
                  const eval::ExplainOptions* explain) {
  if (options.size() != pairs.size()) {
    throw std::invalid_argument("scoreShare: one EvaluationOptions per pairs file");
  }
  const std::vector<std::size_t>& mine = share.mine;
  const io::Dataset& local = share.local;
  const std::size_t n = share.plan.sessions.size();
  std::vector<mining::PairSet> pair_sets;
  cluster.agree("score: read the pairs", [&](std::uint64_t& failure_key) {
    for (std::size_t f = 0; f < pairs.size(); ++f) {
      try {
        pair_sets.push_back(mining::readPairsCsv(pairs[f], local.episodes, share.elsewhere));
      } catch (const DataError& e) {
        failure_key = (static_cast<std::uint64_t>(f) << 40) + e.line();
        throw;
      }
    }
  });
  // This rank's tallies (and breakdowns), each file's in its episodes' order.
  std::string tallies;
  cluster.agree("score: tally", [&] {
    dist::Packer p;
    for (std::size_t f = 0; f < pair_sets.size(); ++f) {
      const mining::PairSet& set = pair_sets[f];
      for (std::size_t k = 0; k < mine.size(); ++k) {
        p.str(eval::packTally(eval::tallyEpisode(local.episodes[k], mining::pairsOfEpisode(set, k),
                                                 local.objects[k], options[f])));
      }
      if (explain) {
        const eval::FalsePairBreakdown b =
            eval::explainFalsePairs(local.episodes, set, local.objects, *explain);
        p.u64(b.pairs);
        p.u64(b.wrong_pairs);
        for (const eval::FalsePairCause& c : b.causes) {
          p.str(c.cause);
          p.u64(c.pairs);
        }
      }
    }
    tallies = p.take();
  });
  const std::vector<std::string> parts = cluster.gather(tallies);
  Scores scores;
  cluster.agree("score: combine", [&] {
    if (!cluster.root()) return;
    std::vector<std::vector<eval::EvaluationTally>> per_file(pairs.size(),
                                                             std::vector<eval::EvaluationTally>(n));
    std::vector<std::vector<eval::FalsePairBreakdown>> breakdowns(pairs.size());
    const std::size_t causes = eval::combineBreakdowns({}).causes.size();
    for (int r = 0; r < cluster.size(); ++r) {
      const std::vector<std::size_t> items = dist::itemsOf(share.plan.owner, r);
      dist::Unpacker u(parts[static_cast<std::size_t>(r)]);
      for (std::size_t f = 0; f < pairs.size(); ++f) {
        for (const std::size_t i : items) per_file[f][i] = eval::unpackTally(u.str());
        if (!explain) continue;
        eval::FalsePairBreakdown b;
        b.pairs = u.u64();
        b.wrong_pairs = u.u64();
        for (std::size_t c = 0; c < causes; ++c) {
          eval::FalsePairCause cause;
          cause.cause = u.str();
          cause.pairs = u.u64();
          b.causes.push_back(cause);
        }
        breakdowns[f].push_back(b);
      }
    }
    for (std::size_t f = 0; f < pairs.size(); ++f) {
      // Every rank read the same method from the file's first row.
      scores.evaluations.push_back(
          eval::combineTallies(per_file[f], pair_sets[f].method, options[f]));
      if (explain) scores.breakdowns.push_back(eval::combineBreakdowns(breakdowns[f]));
    }
  });
  return scores;
}

}  // namespace voxmatch::cli
