#include "voxmatch/dist/assignment.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>
#include <system_error>

namespace voxmatch::dist {

std::vector<int> balancedAssignment(std::span<const double> costs, int ranks) {
  if (ranks < 1) throw std::invalid_argument("balancedAssignment: ranks must be >= 1");
  for (const double c : costs) {
    if (!std::isfinite(c) || c < 0.0) {
      throw std::invalid_argument("balancedAssignment: a cost is negative or not finite (" +
                                  std::to_string(c) + ")");
    }
  }
  std::vector<std::size_t> order(costs.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return costs[a] > costs[b]; });
  std::vector<double> load(static_cast<std::size_t>(ranks), 0.0);
  std::vector<int> owner(costs.size(), 0);
  for (const std::size_t i : order) {
    // The first rank with the least load: std::min_element keeps the first of equals.
    const auto least = std::min_element(load.begin(), load.end());
    owner[i] = static_cast<int>(least - load.begin());
    *least += costs[i];
  }
  return owner;
}

std::vector<std::size_t> itemsOf(std::span<const int> owner, int rank) {
  std::vector<std::size_t> items;
  for (std::size_t i = 0; i < owner.size(); ++i) {
    if (owner[i] == rank) items.push_back(i);
  }
  return items;
}

double sessionCost(const std::filesystem::path& folder) {
  double bytes = 0.0;
  for (const char* name : {"detections.csv", "detections.json", "frames.csv", "trajectory.txt"}) {
    std::error_code ec;
    const auto size = std::filesystem::file_size(folder / name, ec);
    if (!ec) bytes += static_cast<double>(size);
  }
  return bytes;
}

}  // namespace voxmatch::dist
