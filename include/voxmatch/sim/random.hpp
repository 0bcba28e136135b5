#pragma once
// A small, portable random source for the simulator. The engine is std::mt19937_64, whose
// output the C++ standard fixes; the distributions are written out here (the standard
// library's are implementation-defined), so a seed gives the same home on every platform.

#include <cmath>
#include <cstdint>
#include <random>
#include <span>
#include <utility>

namespace voxmatch::sim {

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}

  /// An independent stream for sub-task `index` of this seed (e.g. one per home), so the
  /// result does not depend on the order in which threads run the sub-tasks.
  [[nodiscard]] static Rng forStream(std::uint64_t seed, std::uint64_t index);

  /// Uniform in [0, 1), 53 random bits.
  [[nodiscard]] double uniform() {
    return static_cast<double>(engine_() >> 11) * (1.0 / 9007199254740992.0);
  }
  /// Uniform in [lo, hi).
  [[nodiscard]] double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Uniform integer in [lo, hi] (inclusive).
  [[nodiscard]] std::int64_t integer(std::int64_t lo, std::int64_t hi);
  /// Normal(mean, stddev) by the Box–Muller transform.
  [[nodiscard]] double normal(double mean = 0.0, double stddev = 1.0);
  /// True with probability p.
  [[nodiscard]] bool bernoulli(double p) { return uniform() < p; }
  /// Index drawn with probability proportional to weights (which must not all be zero).
  [[nodiscard]] std::size_t weighted(std::span<const double> weights);
  /// Fisher–Yates shuffle: for k = n − 1 down to 1, swaps item k with item integer(0, k).
  template <typename T>
  void shuffle(std::span<T> items) {
    for (std::size_t k = items.size(); k-- > 1;) {
      std::swap(items[k],
                items[static_cast<std::size_t>(integer(0, static_cast<std::int64_t>(k)))]);
    }
  }

 private:
  std::mt19937_64 engine_;
};

}  // namespace voxmatch::sim
