#include "voxmatch/mining/pair_set.hpp"

#include <algorithm>
#include <numeric>
#include <stdexcept>
#include <unordered_map>

namespace voxmatch::mining {

void PairSet::normalize() {
  for (Pair& p : pairs) {
    if (p.anchor == p.positive) {
      throw std::invalid_argument("pair links detection " + std::to_string(p.anchor.value()) +
                                  " to itself");
    }
    if (p.positive < p.anchor) {
      std::swap(p.anchor, p.positive);
      std::swap(p.anchor_frame, p.positive_frame);
    }
  }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) {
    return std::tie(a.episode, a.anchor, a.positive) < std::tie(b.episode, b.anchor, b.positive);
  });
  const auto duplicate =
      std::adjacent_find(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) {
        return a.episode == b.episode && a.anchor == b.anchor && a.positive == b.positive;
      });
  if (duplicate != pairs.end()) {
    throw std::invalid_argument("duplicate pair " + std::to_string(duplicate->anchor.value()) +
                                "-" + std::to_string(duplicate->positive.value()));
  }
}

std::span<const Pair> pairsOfEpisode(const PairSet& set, std::size_t index) {
  const auto lo = std::lower_bound(set.pairs.begin(), set.pairs.end(), index,
                                   [](const Pair& p, std::size_t e) { return p.episode < e; });
  const auto hi = std::upper_bound(lo, set.pairs.end(), index,
                                   [](std::size_t e, const Pair& p) { return e < p.episode; });
  return {lo, hi};
}

std::vector<std::size_t> groupDetections(const Episode& episode, std::span<const Pair> pairs) {
  const auto& detections = episode.detections();
  std::unordered_map<DetectionId, std::size_t> index;
  index.reserve(detections.size());
  for (std::size_t i = 0; i < detections.size(); ++i) index.emplace(detections[i].id, i);
  std::vector<std::size_t> parent(detections.size());
  std::iota(parent.begin(), parent.end(), 0);
  const auto find = [&](std::size_t x) {
    while (parent[x] != x) {
      parent[x] = parent[parent[x]];
      x = parent[x];
    }
    return x;
  };
  for (const Pair& p : pairs) {
    const auto a = index.find(p.anchor);
    const auto b = index.find(p.positive);
    if (a == index.end() || b == index.end()) {
      throw std::invalid_argument("pair names a detection not in episode " + episode.id());
    }
    const std::size_t ra = find(a->second);
    const std::size_t rb = find(b->second);
    if (ra != rb) parent[std::max(ra, rb)] = std::min(ra, rb);  // the root is the first member
  }
  std::vector<std::size_t> group(detections.size());
  std::unordered_map<std::size_t, std::size_t> number;
  for (std::size_t i = 0; i < detections.size(); ++i) {
    const std::size_t root = find(i);
    const auto [it, inserted] = number.emplace(root, number.size());
    group[i] = it->second;
  }
  return group;
}

}  // namespace voxmatch::mining
