#include "voxmatch/core/episode.hpp"

#include <stdexcept>
#include <utility>

namespace voxmatch {

Episode::Episode(std::string id, Camera camera, std::vector<Frame> frames,
                 std::vector<Detection> detections)
    : id_(std::move(id)),
      camera_(std::move(camera)),
      frames_(std::move(frames)),
      detections_(std::move(detections)) {
  camera_.validate();
  for (std::size_t i = 0; i < frames_.size(); ++i) {
    if (i > 0 && !(frames_[i].timestamp_s > frames_[i - 1].timestamp_s)) {
      throw std::invalid_argument("Episode " + id_ + ": frame timestamps not strictly increasing");
    }
    if (!frame_index_.add(frames_[i].id)) {
      throw std::invalid_argument("Episode " + id_ + ": duplicate frame id " +
                                  std::to_string(frames_[i].id.value()));
    }
  }
  IdIndex<DetectionId> seen;
  std::size_t with_truth = 0;
  for (const Detection& d : detections_) {
    if (!seen.add(d.id)) {
      throw std::invalid_argument("Episode " + id_ + ": duplicate detection id " +
                                  std::to_string(d.id.value()));
    }
    if (!frame_index_.contains(d.frame_id)) {
      throw std::invalid_argument("Episode " + id_ + ": detection " + std::to_string(d.id.value()) +
                                  " of unknown frame " + std::to_string(d.frame_id.value()));
    }
    if (d.object_id) ++with_truth;
  }
  if (with_truth != 0 && with_truth != detections_.size()) {
    throw std::invalid_argument("Episode " + id_ + ": object_id on some detections only");
  }
  has_ground_truth_ = with_truth == detections_.size();
}

std::optional<std::size_t> Episode::frameIndex(FrameId id) const { return frame_index_.find(id); }

const Frame& Episode::frame(FrameId id) const {
  const auto index = frameIndex(id);
  if (!index) throw std::out_of_range("unknown frame id " + std::to_string(id.value()));
  return frames_[*index];
}

}  // namespace voxmatch
