#pragma once
// What the subcommands that scale out share: the plan of which rank reads which session.

#include <filesystem>
#include <vector>

#include "voxmatch/dist/cluster.hpp"

namespace voxmatch::cli {

struct SessionPlan {
  std::vector<std::filesystem::path> sessions;  ///< io::listSessions order
  std::vector<int> owner;                       ///< the rank of each session
};

/// Collective: rank 0 lists the dataset's sessions (io::listSessions) and shares them out by
/// size (dist::balancedAssignment of dist::sessionCost); every rank receives the same plan, so
/// that no rank depends on what its own view of a shared file system says. Throws on every
/// rank what listing throws on rank 0.
[[nodiscard]] SessionPlan planSessions(dist::Cluster& cluster,
                                       const std::filesystem::path& dataset);

}  // namespace voxmatch::cli
