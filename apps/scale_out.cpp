#include "scale_out.hpp"

#include "voxmatch/dist/assignment.hpp"
#include "voxmatch/io/session.hpp"

namespace voxmatch::cli {

SessionPlan planSessions(dist::Cluster& cluster, const std::filesystem::path& dataset) {
  SessionPlan plan;
  cluster.agree("list the sessions", [&] {
    if (!cluster.root()) return;
    plan.sessions = io::listSessions(dataset);
    std::vector<double> costs;
    for (const auto& folder : plan.sessions) costs.push_back(dist::sessionCost(folder));
    plan.owner = dist::balancedAssignment(costs, cluster.size());
  });
  dist::Packer p;
  p.u64(plan.sessions.size());
  for (std::size_t i = 0; i < plan.sessions.size(); ++i) {
    p.str(plan.sessions[i].string());
    p.u64(static_cast<std::uint64_t>(plan.owner[i]));
  }
  const std::string bytes = cluster.broadcast(p.take());
  if (cluster.root()) return plan;
  dist::Unpacker u(bytes);
  const std::uint64_t n = u.u64();
  for (std::uint64_t i = 0; i < n; ++i) {
    plan.sessions.emplace_back(u.str());
    plan.owner.push_back(static_cast<int>(u.u64()));
  }
  return plan;
}

}  // namespace voxmatch::cli
