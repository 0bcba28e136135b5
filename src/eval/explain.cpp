#include "voxmatch/eval/explain.hpp"

#include <array>
#include <cmath>
#include <stdexcept>
#include <unordered_map>

#include "voxmatch/core/error.hpp"
#include "voxmatch/io/text.hpp"
#include "voxmatch/mining/miner.hpp"

namespace voxmatch::eval {
namespace {

enum Cause : std::size_t {
  kFalsePositive,
  kUnlocated,
  kSamePlace,
  kDepthAmbiguity,
  kOther,
  kCauses
};
constexpr std::array<const char*, kCauses> kNames = {"false_positive", "unlocated", "same_place",
                                                     "depth_ambiguity", "other"};

// Whether `p_in_world` lies in front of the detection's camera within max depth (horizontal,
// as the miners bound it) and projects into its box.
bool seenInBox(const Episode& e, const Detection& d, const Eigen::Vector3d& p_in_world,
               double max_depth_m) {
  const Eigen::Isometry3d world_from_camera = e.worldFromCamera(e.frame(d.frame_id));
  if ((p_in_world - world_from_camera.translation()).head<2>().norm() > max_depth_m) return false;
  const Eigen::Vector3d p_in_camera = world_from_camera.inverse() * p_in_world;
  if (!(p_in_camera.z() > 0.0)) return false;
  const auto pixel = e.camera().project(p_in_camera);
  return pixel && pixel->x() >= d.box_px.x_min && pixel->x() <= d.box_px.x_max &&
         pixel->y() >= d.box_px.y_min && pixel->y() <= d.box_px.y_max;
}

}  // namespace

void ExplainOptions::validate() const {
  for (const auto& [v, name] :
       {std::pair{same_place_m, "same_place_m"}, std::pair{max_depth_m, "max_depth_m"}}) {
    if (!mining::kMaxDepthRange.contains(v)) {
      throw OptionError(name, mining::kMaxDepthRange.requirement(), io::formatDouble(v));
    }
  }
}

FalsePairBreakdown explainFalsePairs(std::span<const Episode> episodes,
                                     const mining::PairSet& pairs,
                                     std::span<const std::map<ObjectId, io::ObjectTruth>> objects,
                                     const ExplainOptions& options) {
  options.validate();
  std::vector<std::unordered_map<DetectionId, std::size_t>> index(episodes.size());
  for (std::size_t e = 0; e < episodes.size(); ++e) {
    const auto& dets = episodes[e].detections();
    for (std::size_t k = 0; k < dets.size(); ++k) {
      if (!dets[k].object_id) {
        throw std::invalid_argument("episode " + episodes[e].id() + " has no ground truth");
      }
      index[e].emplace(dets[k].id, k);
    }
  }
  std::array<std::size_t, kCauses> count{};
  FalsePairBreakdown out;
  for (const mining::Pair& p : pairs.pairs) {
    if (p.episode >= episodes.size()) throw std::invalid_argument("pair of an unknown episode");
    const Episode& e = episodes[p.episode];
    const auto a_it = index[p.episode].find(p.anchor);
    const auto b_it = index[p.episode].find(p.positive);
    if (a_it == index[p.episode].end() || b_it == index[p.episode].end()) {
      throw std::invalid_argument("pair names an unknown detection in episode " + e.id());
    }
    ++out.pairs;
    const Detection& a = e.detections()[a_it->second];
    const Detection& b = e.detections()[b_it->second];
    if (*a.object_id == *b.object_id && *a.object_id != kFalsePositiveObject) continue;
    ++out.wrong_pairs;
    if (*a.object_id == kFalsePositiveObject || *b.object_id == kFalsePositiveObject) {
      ++count[kFalsePositive];
      continue;
    }
    static const std::map<ObjectId, io::ObjectTruth> kNone;
    const auto& truth = p.episode < objects.size() ? objects[p.episode] : kNone;
    const auto oa = truth.find(*a.object_id);
    const auto ob = truth.find(*b.object_id);
    if (oa == truth.end() || ob == truth.end()) {
      ++count[kUnlocated];
    } else if ((oa->second.center - ob->second.center).head<2>().norm() < options.same_place_m) {
      ++count[kSamePlace];
    } else if (seenInBox(e, a, ob->second.center, options.max_depth_m) ||
               seenInBox(e, b, oa->second.center, options.max_depth_m)) {
      ++count[kDepthAmbiguity];
    } else {
      ++count[kOther];
    }
  }
  for (std::size_t c = 0; c < kCauses; ++c) {
    out.causes.push_back(
        {kNames[c], count[c],
         out.wrong_pairs > 0 ? static_cast<double>(count[c]) / out.wrong_pairs : 0.0});
  }
  return out;
}

FalsePairBreakdown combineBreakdowns(std::span<const FalsePairBreakdown> parts) {
  FalsePairBreakdown out;
  for (std::size_t c = 0; c < kCauses; ++c) out.causes.push_back({kNames[c], 0, 0.0});
  for (const FalsePairBreakdown& part : parts) {
    if (part.causes.size() != kCauses) {
      throw std::invalid_argument("combineBreakdowns: a part without every cause");
    }
    out.pairs += part.pairs;
    out.wrong_pairs += part.wrong_pairs;
    for (std::size_t c = 0; c < kCauses; ++c) {
      if (part.causes[c].cause != kNames[c]) {
        throw std::invalid_argument("combineBreakdowns: causes out of order");
      }
      out.causes[c].pairs += part.causes[c].pairs;
    }
  }
  for (FalsePairCause& cause : out.causes) {
    cause.share = out.wrong_pairs > 0
                      ? static_cast<double>(cause.pairs) / static_cast<double>(out.wrong_pairs)
                      : 0.0;
  }
  return out;
}

}  // namespace voxmatch::eval
