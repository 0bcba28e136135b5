#pragma once
// Strongly typed integer ids. A FrameId cannot be passed where a DetectionId is expected;
// the underlying value is a signed 64-bit integer as written in the session files.

#include <compare>
#include <cstdint>
#include <functional>
#include <ostream>

namespace voxmatch {

template <typename Tag>
class StrongId {
 public:
  using ValueType = std::int64_t;

  constexpr StrongId() = default;
  constexpr explicit StrongId(ValueType value) : value_(value) {}

  [[nodiscard]] constexpr ValueType value() const { return value_; }

  constexpr auto operator<=>(const StrongId&) const = default;

  friend std::ostream& operator<<(std::ostream& os, const StrongId& id) { return os << id.value_; }

 private:
  ValueType value_ = 0;
};

using FrameId = StrongId<struct FrameIdTag>;
using DetectionId = StrongId<struct DetectionIdTag>;
/// Ground-truth object id. `kFalsePositiveObject` (-1) marks a detection of no real object.
using ObjectId = StrongId<struct ObjectIdTag>;

inline constexpr ObjectId kFalsePositiveObject{-1};

}  // namespace voxmatch

template <typename Tag>
struct std::hash<voxmatch::StrongId<Tag>> {
  std::size_t operator()(const voxmatch::StrongId<Tag>& id) const noexcept {
    return std::hash<std::int64_t>{}(id.value());
  }
};
