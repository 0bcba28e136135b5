#pragma once
// Which rank takes which item (an episode to mine, a session to evaluate): a deterministic,
// size-balanced assignment that every rank computes alike.

#include <cstddef>
#include <filesystem>
#include <span>
#include <vector>

namespace voxmatch::dist {

/// owner[i] for each item i: the longest-processing-time-first rule. Items are taken by
/// decreasing cost (ties: lower index first) and each goes to the rank with the least cost so
/// far (ties: the lower rank), so that the largest load exceeds the mean by at most the
/// largest single cost (and is within 4/3 of the best possible). The result depends on the
/// costs and `ranks` alone. Throws std::invalid_argument when ranks < 1 or a cost is negative
/// or not finite.
[[nodiscard]] std::vector<int> balancedAssignment(std::span<const double> costs, int ranks);

/// The items of `rank`, in increasing index order.
[[nodiscard]] std::vector<std::size_t> itemsOf(std::span<const int> owner, int rank);

/// What a session folder costs to mine, as a proxy: the bytes of its detections and frames
/// lists and its trajectory (files that are missing count 0). Throws nothing.
[[nodiscard]] double sessionCost(const std::filesystem::path& folder);

}  // namespace voxmatch::dist
