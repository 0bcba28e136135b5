#pragma once
// Positions of ids in a sequence, for the ids of a session's frames and detections: ids that
// count up by one from the first, as loggers and the simulator write them, need no table;
// any other order falls back to a hash map from the first id that breaks the run.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <unordered_map>

#include "voxmatch/core/ids.hpp"

namespace voxmatch {

template <typename Id>
class IdIndex {
 public:
  /// Gives `id` the next position, size(), and returns true; returns false and adds nothing
  /// when `id` already has one.
  bool add(Id id) {
    if (dense_) {
      if (size_ == 0) first_ = id.value();
      // first_ + size_ without overflow: the run's ids are first_ … first_ + size_ - 1.
      const auto offset =
          static_cast<std::uint64_t>(id.value()) - static_cast<std::uint64_t>(first_);
      if (offset == size_ && (size_ == 0 || id.value() > first_)) {
        ++size_;
        return true;
      }
      if (id.value() >= first_ && offset < size_) return false;
      // The run ends here: the positions so far move into the table.
      dense_ = false;
      table_.reserve(2 * size_ + 1);
      for (std::size_t i = 0; i < size_; ++i) {
        table_.emplace(Id(first_ + static_cast<typename Id::ValueType>(i)), i);
      }
    }
    if (!table_.emplace(id, size_).second) return false;
    ++size_;
    return true;
  }

  /// The position of `id`, or std::nullopt when it has none. O(1).
  [[nodiscard]] std::optional<std::size_t> find(Id id) const {
    if (dense_) {
      if (id.value() < first_) return std::nullopt;
      const auto offset =
          static_cast<std::uint64_t>(id.value()) - static_cast<std::uint64_t>(first_);
      if (offset >= size_) return std::nullopt;
      return static_cast<std::size_t>(offset);
    }
    const auto it = table_.find(id);
    if (it == table_.end()) return std::nullopt;
    return it->second;
  }

  [[nodiscard]] bool contains(Id id) const { return find(id).has_value(); }
  [[nodiscard]] std::size_t size() const { return size_; }

 private:
  typename Id::ValueType first_ = 0;
  std::size_t size_ = 0;
  bool dense_ = true;  ///< the ids so far are first_, first_ + 1, … (no table)
  std::unordered_map<Id, std::size_t> table_;
};

}  // namespace voxmatch
