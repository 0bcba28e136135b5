#include "voxmatch/mining/voxel_miner.hpp"
#include "voxmatch/mining/detail/voxel_stages.hpp"

#include <octomap/OcTree.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <tuple>
#include <unordered_map>
#include <utility>

#include "shared_options.hpp"
#include "voxmatch/core/error.hpp"
#include "voxmatch/core/image_border.hpp"
#include "voxmatch/io/text.hpp"

namespace voxmatch::mining {
namespace {

// OctoMap keys cover 2¹⁶ voxels per axis, centred on the origin: key = index + 2¹⁵.
constexpr int kKeyOffset = 32768;

octomap::OcTreeKey octreeKey(const VoxelIndex& v) {
  return {static_cast<octomap::key_type>(v.x() + kKeyOffset),
          static_cast<octomap::key_type>(v.y() + kKeyOffset),
          static_cast<octomap::key_type>(v.z() + kKeyOffset)};
}

// A voxel's incidence key: its octomap::OcTreeKey, the three 16-bit words packed into 48 bits
// (x, y, z from the most significant), so that sorting keys sorts voxels by (x, y, z).
std::uint64_t packKey(int i, int j, int k) {
  return (static_cast<std::uint64_t>(i + kKeyOffset) << 32) |
         (static_cast<std::uint64_t>(j + kKeyOffset) << 16) |
         static_cast<std::uint64_t>(k + kKeyOffset);
}

VoxelIndex unpackKey(std::uint64_t key) {
  return {static_cast<int>((key >> 32) & 0xffffu) - kKeyOffset,
          static_cast<int>((key >> 16) & 0xffffu) - kKeyOffset,
          static_cast<int>(key & 0xffffu) - kKeyOffset};
}

// Carving buckets (cells of a few voxels in x, y), packed 21 bits per axis: far more than the
// 2¹⁶ voxels of OctoMap's key range, so voxels never share a clamped cell.
constexpr int kCellBits = 21;
constexpr std::int64_t kCellOffset = std::int64_t{1} << (kCellBits - 1);

std::uint64_t packCell(std::int64_t x, std::int64_t y) {
  x = std::clamp<std::int64_t>(x, -kCellOffset, kCellOffset - 1);
  y = std::clamp<std::int64_t>(y, -kCellOffset, kCellOffset - 1);
  return (static_cast<std::uint64_t>(x + kCellOffset) << kCellBits) |
         static_cast<std::uint64_t>(y + kCellOffset);
}

// OctoMap keys cover 2¹⁶ voxels per axis, centred on the origin.
void checkKeyRange(int i, int j, int k, double voxel_size_m) {
  for (const int v : {i, j, k}) {
    if (v < -32768 || v > 32767) {
      throw OptionError("voxel_size_m",
                        "too small for this dataset: OctoMap keys reach only 32768 voxels from the "
                        "origin (" +
                            io::formatDouble(32768 * voxel_size_m) + " m)",
                        io::formatDouble(voxel_size_m));
    }
  }
}

double logOdds(double p) { return std::log(p / (1.0 - p)); }

}  // namespace

const io::OptionSchema<VoxelMinerOptions>& voxelMinerOptionSchema() {
  static const io::OptionSchema<VoxelMinerOptions> schema = [] {
    using O = VoxelMinerOptions;
    constexpr double kInf = std::numeric_limits<double>::infinity();
    const io::OptionRange positive{0.0, kInf, true, false};
    const io::OptionRange probability{0.0, 1.0, true, true};
    io::OptionSchema<O> s;
    detail::addSharedOptions(s);
    const auto add = [&](auto spec) { s.push_back(std::move(spec)); };
    add(io::fieldSpec("voxel_size_m", "voxel-size", "m", "voxel: voxel edge", {0.0, 1.0, true},
                      &O::voxel_size_m));
    add(io::fieldSpec("near_m", "near", "m", "voxel: nearest depth (below max_depth_m)",
                      {0.0, kInf}, &O::near_m));
    add(io::fieldSpec("floor_slab", "slab", "", "voxel: bound frusta by the floor slab", {},
                      &O::floor_slab));
    add(io::fieldSpec("max_object_height_m", "max-object-height", "m", "voxel: floor slab height",
                      positive, &O::max_object_height_m));
    add(io::fieldSpec("floor_contact", "contact", "",
                      "voxel: bound frusta by the floor contact of the box bottom", {},
                      &O::floor_contact));
    add(io::fieldSpec("max_object_depth_m", "max-object-depth", "m",
                      "voxel: how far an object reaches beyond its box's floor contact", positive,
                      &O::max_object_depth_m));
    add(io::fieldSpec("contact_margin_m", "contact-margin", "m",
                      "voxel: how much nearer than its box's floor contact an object may start",
                      {0.0, kInf}, &O::contact_margin_m));
    add(io::fieldSpec("carve", "carve", "", "voxel: space carving (off: hits only)", {},
                      &O::carve));
    add(io::fieldSpec("prob_hit", "prob-hit", "", "voxel: OctoMap hit probability",
                      {0.5, 1.0, true, true}, &O::prob_hit));
    add(io::fieldSpec("prob_miss", "prob-miss", "", "voxel: OctoMap miss probability",
                      {0.0, 0.5, true, true}, &O::prob_miss));
    add(io::fieldSpec("occupancy_threshold", "occupancy-threshold", "", "voxel: occupied above",
                      probability, &O::occupancy_threshold));
    add(io::fieldSpec("clamping_min", "clamping-min", "",
                      "voxel: OctoMap's lower clamping bound (below the threshold)", probability,
                      &O::clamping_min));
    add(io::fieldSpec("clamping_max", "clamping-max", "",
                      "voxel: OctoMap's upper clamping bound (above the threshold)", probability,
                      &O::clamping_max));
    add(io::fieldSpec("min_shared", "min-shared", "", "voxel: shared voxels a pair needs",
                      {1.0, kInf}, &O::min_shared));
    add(io::fieldSpec("height_agreement_power", "height-agreement-power", "",
                      "voxel: score factor (lower / higher of the two boxes' heights over their "
                      "floor contacts) to this power (0: off)",
                      {0.0, 16.0}, &O::height_agreement_power));
    add(io::fieldSpec("position_agreement_sigma_m", "position-agreement-sigma", "m",
                      "voxel: score factor exp(-d^2 / 2 sigma^2), d the distance between the "
                      "places the two boxes give their object on the floor (0: off)",
                      {0.0, 10.0}, &O::position_agreement_sigma_m));
    add(io::fieldSpec("label_mismatch_factor", "label-mismatch-factor", "",
                      "voxel: score factor of a pair whose detections' labels differ (1: labels "
                      "ignored)",
                      {0.0, 1.0}, &O::label_mismatch_factor));
    add(io::fieldSpec("frame_exclusivity_power", "frame-exclusivity-power", "",
                      "voxel: score factor (score / the best score of the detection's candidates "
                      "in the other's frame) to this power, from both sides (0: off)",
                      {0.0, 16.0}, &O::frame_exclusivity_power));
    add(io::fieldSpec("neighbourhood_agreement_power", "neighbourhood-agreement-power", "",
                      "voxel: score factor (weighted Dice overlap of the two detections' "
                      "neighbourhoods among the candidate pairs) to this power (0: off)",
                      {0.0, 16.0}, &O::neighbourhood_agreement_power));
    add(io::fieldSpec("completion_weight", "completion-weight", "",
                      "voxel: pair detections that share candidates but no voxels with the "
                      "score weight · D², D their neighbourhoods' weighted Dice overlap (0: off)",
                      {0.0, 1.0}, &O::completion_weight));
    add(io::fieldSpec("min_score", "min-score", "",
                      "voxel: minimum score (shared / min(voxels) times the agreement factors)",
                      {0.0, 1.0}, &O::min_score));
    add(io::fieldSpec("track", "track", "",
                      "voxel: link detections of nearby frames into 2D tracks; pairs within a "
                      "track score 1, voxels score pairs across tracks",
                      {}, &O::track));
    for (auto& spec : io::nestedSchema(trackerOptionSchema(), &O::tracker)) add(std::move(spec));
    add(io::fieldSpec("track_support", "track-support", "",
                      "voxel: fraction of a track's members that must contain a voxel",
                      {0.0, 1.0, true, false}, &O::track_support));
    return s;
  }();
  return schema;
}

void VoxelMinerOptions::validate() const {
  io::checkRanges(voxelMinerOptionSchema(), *this);
  if (near_m >= max_depth_m) {
    throw OptionError("near_m", "must be in [0, max_depth_m)", io::formatDouble(near_m));
  }
  if (!(clamping_min < occupancy_threshold && occupancy_threshold < clamping_max)) {
    throw OptionError("clamping", "needs clamping_min < occupancy_threshold < clamping_max",
                      io::formatDouble(clamping_min) + " < " +
                          io::formatDouble(occupancy_threshold) + " < " +
                          io::formatDouble(clamping_max));
  }
}

FrustumBounds VoxelMinerOptions::bounds() const {
  return {voxel_size_m, near_m, max_depth_m, floor_slab, floor_z_m, max_object_height_m};
}

VoxelMiner::VoxelMiner(VoxelMinerOptions options) : options_(options) { options_.validate(); }

VoxelIndex VoxelIncidences::voxel(std::size_t v) const { return unpackKey(voxels[v]); }

namespace {

// Detection d's bounded frustum and its bounds (the frame's floor height).
std::pair<Frustum, FrustumBounds> boundedFrustum(const Episode& episode, std::size_t d,
                                                 const VoxelMinerOptions& o) {
  const Detection& det = episode.detections()[d];
  const Frame& frame = episode.frames()[*episode.frameIndex(det.frame_id)];
  FrustumBounds bounds = o.bounds();
  bounds.floor_z_m = frame.floorZ(o.floor_z_m, o.floor_below_body);
  Frustum frustum = makeFrustum(episode.camera(), episode.worldFromCamera(frame), det.box_px);
  if (o.floor_contact) {
    // A box cut by the image's bottom border hides its contact: bound only the far side.
    const bool truncated = borderCut(det.box_px, episode.camera()).bottom;
    boundByFloorContact(frustum, bounds.floor_z_m, o.max_object_depth_m,
                        truncated ? std::nullopt : std::optional<double>(o.contact_margin_m));
  }
  return {frustum, bounds};
}

}  // namespace

void checkWorldExtent(const Episode& episode, const VoxelMinerOptions& o) {
  // OctoMap keys reach 2^15 voxels from the origin; the frustum's columns reach max_depth_m
  // from the eye (and the slab a little above and below it).
  const double reach = 32768.0 * o.voxel_size_m;
  const double margin = o.max_depth_m + 2.0 * o.voxel_size_m;
  for (const Detection& det : episode.detections()) {
    const Frame& frame = episode.frames()[*episode.frameIndex(det.frame_id)];
    const Eigen::Vector3d eye = episode.worldFromCamera(frame).translation();
    if (!(eye.cwiseAbs().maxCoeff() + margin < reach)) {
      char where[160];
      std::snprintf(where, sizeof(where),
                    "the camera of frame %lld is at (%.2f, %.2f, %.2f) m, beyond the %.2f m",
                    static_cast<long long>(frame.id.value()), eye.x(), eye.y(), eye.z(),
                    reach - margin);
      throw DataError(episode.id(), 0,
                      std::string(where) + " from the world origin that an OctoMap of " +
                          io::formatDouble(o.voxel_size_m) + " m voxels reaches at max depth " +
                          io::formatDouble(o.max_depth_m) +
                          " m: give poses relative to a nearby origin, or use larger voxels");
    }
  }
}

double estimateIncidences(const Episode& episode, const VoxelMinerOptions& o) {
  const std::size_t n = episode.detections().size();
  if (n == 0) return 0.0;
  checkWorldExtent(episode, o);
  constexpr std::size_t kSamples = 32;
  const std::size_t samples = std::min(n, kSamples);
  // Counted on a grid no finer than max_depth / 64 (≤ 130² columns a frustum), then scaled
  // by the volume ratio: the count of a fine grid is the frustum's volume over a voxel's.
  VoxelMinerOptions coarse = o;
  coarse.voxel_size_m = std::max(o.voxel_size_m, o.max_depth_m / 64.0);
  const double scale = std::pow(coarse.voxel_size_m / o.voxel_size_m, 3);
  double total = 0.0;
  for (std::size_t s = 0; s < samples; ++s) {
    const std::size_t d = s * n / samples;
    const auto [frustum, bounds] = boundedFrustum(episode, d, coarse);
    total += static_cast<double>(countVoxelsInFrustum(frustum, bounds)) * scale;
  }
  return total * static_cast<double>(n) / static_cast<double>(samples);
}

namespace {

// One column of a detection's frustum: voxels (i, j, k0..k1).
struct FrustumColumn {
  int i, j, k0, k1;
  std::uint32_t detection;
};

int bitsFor(std::int64_t span) {  // bits to hold 0..span
  int bits = 0;
  while (bits < 63 && (std::int64_t{1} << bits) <= span) ++bits;
  return bits;
}

// Sorts `words` stably by their bits [low, low + bits) — every word is below 2^(low + bits) —
// least significant digit first, in passes of at most 11 bits.
void radixSortBits(std::vector<std::uint64_t>& words, int low, int bits) {
  if (bits == 0 || words.size() < 2) return;
  const int passes = (bits + 10) / 11;
  const int digit = (bits + passes - 1) / passes;
  const std::uint64_t mask = (std::uint64_t{1} << digit) - 1;
  std::vector<std::uint64_t> sorted(words.size());
  std::vector<std::size_t> next(std::size_t{1} << digit);
  for (int pass = 0; pass < passes; ++pass) {
    const int shift = low + pass * digit;
    std::fill(next.begin(), next.end(), 0);
    for (const std::uint64_t w : words) ++next[(w >> shift) & mask];
    std::size_t sum = 0;
    for (std::size_t& slot : next) sum += std::exchange(slot, sum);
    for (const std::uint64_t w : words) sorted[next[(w >> shift) & mask]++] = w;
    words.swap(sorted);
  }
}

}  // namespace

VoxelIncidences enumerateIncidences(const Episode& episode, const VoxelMinerOptions& o,
                                    std::uint64_t max_incidences) {
  const auto& dets = episode.detections();
  const std::size_t n = dets.size();
  checkWorldExtent(episode, o);
  VoxelIncidences out;
  out.frame_of.resize(n);
  std::vector<FrustumColumn> columns;
  std::uint64_t total = 0;
  int i_min = std::numeric_limits<int>::max(), j_min = i_min, k_min = i_min;
  int i_max = std::numeric_limits<int>::min(), j_max = i_max, k_max = i_max;
  for (std::size_t d = 0; d < n; ++d) {
    out.frame_of[d] = static_cast<std::uint32_t>(*episode.frameIndex(dets[d].frame_id));
    const auto [frustum, bounds] = boundedFrustum(episode, d, o);
    // A frustum that could take the incidences past the bound is counted before it is stored;
    // the cheap bound (every column of the depth disc full over the slab) spares the count on
    // ordinary settings.
    const double s = o.voxel_size_m;
    const double z_span = bounds.floor_slab ? bounds.slab_height_m : 2e3;
    const double most = 3.15 * std::pow(o.max_depth_m / s + 2.0, 2) * (z_span / s + 2.0);
    const double left = static_cast<double>(max_incidences) - static_cast<double>(total);
    if (most > left && static_cast<double>(countVoxelsInFrustum(frustum, bounds)) > left) {
      throw OptionError("max_memory",
                        "episode " + episode.id() + " has more than " +
                            std::to_string(max_incidences) +
                            " voxel incidences, this worker's share of the memory budget (at " +
                            "voxel_size_m " + io::formatDouble(o.voxel_size_m) + ", max_depth_m " +
                            io::formatDouble(o.max_depth_m) +
                            "): use larger voxels, a shorter max depth, floor_contact or "
                            "floor_slab, fewer threads, or a larger budget");
    }
    forEachColumnInFrustum(frustum, bounds, [&](int i, int j, int k0, int k1) {
      checkKeyRange(i, j, k0, o.voxel_size_m);
      checkKeyRange(i, j, k1, o.voxel_size_m);
      columns.push_back({i, j, k0, k1, static_cast<std::uint32_t>(d)});
      total += static_cast<std::uint64_t>(k1 - k0 + 1);
      i_min = std::min(i_min, i), i_max = std::max(i_max, i);
      j_min = std::min(j_min, j), j_max = std::max(j_max, j);
      k_min = std::min(k_min, k0), k_max = std::max(k_max, k1);
    });
  }
  if (total > std::numeric_limits<std::uint32_t>::max()) {
    throw OptionError("voxel_size_m",
                      "too small for this episode: more than 2^32 voxel incidences (" +
                          std::to_string(total) + ")",
                      io::formatDouble(o.voxel_size_m));
  }
  // Sorted by voxel, then detection: a CSR voxel → detections table. Each incidence is one
  // 64-bit word, its voxel's (x, y, z) offsets from the episode's least ones packed above the
  // detection index, so that the words sort in the order of (voxel key, detection).
  const int bits_k = columns.empty() ? 0 : bitsFor(std::int64_t{k_max} - k_min);
  const int bits_j = columns.empty() ? 0 : bitsFor(std::int64_t{j_max} - j_min);
  const int bits_i = columns.empty() ? 0 : bitsFor(std::int64_t{i_max} - i_min);
  // OctoMap's key range bounds each offset to 16 bits; when the offsets and the detection
  // index do not fit in 63 bits, (key, detection) pairs are sorted instead.
  const int bits_detection = n <= 1 ? 1 : bitsFor(static_cast<std::int64_t>(n - 1));
  const bool packed = bits_i + bits_j + bits_k + bits_detection < 64;
  out.detection.resize(total);
  const auto add_voxel = [&](std::uint64_t key, std::uint32_t row) {
    out.voxels.push_back(key);
    out.start.push_back(row);
  };
  if (packed) {
    std::vector<std::uint64_t> words;
    words.reserve(total);
    const int shift_k = bits_detection, shift_j = shift_k + bits_k, shift_i = shift_j + bits_j;
    for (const FrustumColumn& c : columns) {
      const std::uint64_t column = (static_cast<std::uint64_t>(c.i - i_min) << shift_i) |
                                   (static_cast<std::uint64_t>(c.j - j_min) << shift_j) |
                                   c.detection;
      for (int k = c.k0; k <= c.k1; ++k) {
        words.push_back(column | (static_cast<std::uint64_t>(k - k_min) << shift_k));
      }
    }
    // Stable by voxel: equal voxels keep the detections in the ascending order they came in.
    radixSortBits(words, bits_detection, bits_i + bits_j + bits_k);
    const std::uint64_t detection_mask = (std::uint64_t{1} << bits_detection) - 1;
    const std::uint64_t k_mask = (std::uint64_t{1} << bits_k) - 1;
    const std::uint64_t j_mask = (std::uint64_t{1} << bits_j) - 1;
    std::uint64_t previous = 0;
    for (std::size_t r = 0; r < words.size(); ++r) {
      const std::uint64_t voxel = words[r] >> bits_detection;
      if (r == 0 || voxel != previous) {
        const auto k = static_cast<int>((words[r] >> shift_k) & k_mask) + k_min;
        const auto j = static_cast<int>((words[r] >> shift_j) & j_mask) + j_min;
        const auto i = static_cast<int>(words[r] >> shift_i) + i_min;
        add_voxel(packKey(i, j, k), static_cast<std::uint32_t>(r));
        previous = voxel;
      }
      out.detection[r] = static_cast<std::uint32_t>(words[r] & detection_mask);
    }
  } else {
    std::vector<std::pair<std::uint64_t, std::uint32_t>> incidences;
    incidences.reserve(total);
    for (const FrustumColumn& c : columns) {
      for (int k = c.k0; k <= c.k1; ++k) incidences.emplace_back(packKey(c.i, c.j, k), c.detection);
    }
    std::sort(incidences.begin(), incidences.end());
    for (std::size_t r = 0; r < incidences.size(); ++r) {
      if (r == 0 || incidences[r].first != incidences[r - 1].first) {
        add_voxel(incidences[r].first, static_cast<std::uint32_t>(r));
      }
      out.detection[r] = incidences[r].second;
    }
  }
  out.start.push_back(static_cast<std::uint32_t>(total));
  // Voxels attributed by two or more frames: the only ones that can link detections.
  const std::size_t m = out.voxels.size();
  out.pairable.assign(m, false);
  for (std::size_t v = 0; v < m; ++v) {
    const std::uint32_t first_frame = out.frame_of[out.detection[out.start[v]]];
    for (std::uint32_t r = out.start[v] + 1; r < out.start[v + 1]; ++r) {
      if (out.frame_of[out.detection[r]] != first_frame) {
        out.pairable[v] = true;
        break;
      }
    }
  }
  return out;
}

namespace {

// A carving bucket: the pairable voxels of one cell (kCarveBucketVoxels voxels in x and y), their
// range in the bucket-sorted voxel list and the bounding box of their centres.
struct CarveBucket {
  std::uint64_t cell = 0;
  std::uint32_t begin = 0, end = 0;
  Eigen::Vector3d low, high;
};

// Small buckets are culled more often; each costs a box test per frame in reach.
constexpr double kCarveBucketVoxels = 3.0;
// Slack (m) by which a whole bucket must fail a test before its voxels are skipped unseen: far
// above the rounding of the voxel-wise test, so that skipping never changes a count.
constexpr double kCullSlackM = 1e-9;

// min over the bucket's box of u · (camera_from_world · p), an affine function of p, from the
// box's low corner and its three edges in the camera frame.
double boxMinimum(const Eigen::Vector3d& u, const Eigen::Vector3d& low_in_camera,
                  const Eigen::Matrix3d& edges_in_camera) {
  double m = u.dot(low_in_camera);
  for (int a = 0; a < 3; ++a) m += std::min(0.0, u.dot(edges_in_camera.col(a)));
  return m;
}

}  // namespace

std::vector<std::uint32_t> carveMisses(const Episode& episode, const VoxelIncidences& table,
                                       const VoxelMinerOptions& o) {
  const std::size_t m = table.voxels.size();
  std::vector<std::uint32_t> misses(m, 0);
  if (!o.carve) return misses;
  const double bucket = kCarveBucketVoxels * o.voxel_size_m;
  std::vector<std::pair<std::uint64_t, std::uint32_t>> by_bucket;  // (bucket key, voxel)
  std::vector<Eigen::Vector3d> centre(m);
  for (std::size_t v = 0; v < m; ++v) {
    if (!table.pairable[v]) continue;
    centre[v] = voxelCenter(table.voxel(v), o.voxel_size_m);
    by_bucket.emplace_back(packCell(static_cast<std::int64_t>(std::floor(centre[v].x() / bucket)),
                                    static_cast<std::int64_t>(std::floor(centre[v].y() / bucket))),
                           static_cast<std::uint32_t>(v));
  }
  std::sort(by_bucket.begin(), by_bucket.end());
  std::vector<CarveBucket> buckets;
  for (std::size_t r = 0; r < by_bucket.size(); ++r) {
    const Eigen::Vector3d& c = centre[by_bucket[r].second];
    if (r == 0 || by_bucket[r].first != by_bucket[r - 1].first) {
      buckets.push_back(
          {by_bucket[r].first, static_cast<std::uint32_t>(r), static_cast<std::uint32_t>(r), c, c});
    }
    CarveBucket& b = buckets.back();
    b.end = static_cast<std::uint32_t>(r + 1);
    b.low = b.low.cwiseMin(c);
    b.high = b.high.cwiseMax(c);
  }
  const Camera& camera = episode.camera();
  const Intrinsics intrinsics = camera.intrinsics();
  // A cheap test before projecting: the normalised image coordinates of anything in the
  // image lie within twice the pinhole half-extents (generous for any plausible distortion).
  const double max_x =
      2.0 * std::max(camera.K(0, 2), camera.width_px - camera.K(0, 2)) / camera.K(0, 0);
  const double max_y =
      2.0 * std::max(camera.K(1, 2), camera.height_px - camera.K(1, 2)) / camera.K(1, 1);
  // The half-spaces of camera-frame points that test outside: z <= 0, and x > max_x z, -x >
  // max_x z, y > max_y z, -y > max_y z (u · p > 0 for the u below).
  const std::array<Eigen::Vector3d, 4> beside = {
      Eigen::Vector3d(1.0, 0.0, -max_x), Eigen::Vector3d(-1.0, 0.0, -max_x),
      Eigen::Vector3d(0.0, 1.0, -max_y), Eigen::Vector3d(0.0, -1.0, -max_y)};
  const double near2 = o.near_m * o.near_m;
  const double far2 = o.max_depth_m * o.max_depth_m;
  for (std::size_t f = 0; f < episode.frames().size(); ++f) {
    const Eigen::Isometry3d world_from_camera = episode.worldFromCamera(episode.frames()[f]);
    const Eigen::Isometry3d camera_from_world = world_from_camera.inverse();
    const Eigen::Vector3d eye = world_from_camera.translation();
    if (!eye.allFinite()) continue;
    const auto cell = [&](double c) {
      return static_cast<std::int64_t>(std::clamp(std::floor(c / bucket),
                                                  -static_cast<double>(kCellOffset),
                                                  static_cast<double>(kCellOffset - 1)));
    };
    const std::int64_t bx0 = cell(eye.x() - o.max_depth_m), bx1 = cell(eye.x() + o.max_depth_m);
    const std::int64_t by0 = cell(eye.y() - o.max_depth_m), by1 = cell(eye.y() + o.max_depth_m);
    for (std::int64_t bx = bx0; bx <= bx1; ++bx) {
      const auto lo =
          std::lower_bound(buckets.begin(), buckets.end(), packCell(bx, by0),
                           [](const CarveBucket& b, std::uint64_t key) { return b.cell < key; });
      for (auto b = lo; b != buckets.end() && b->cell <= packCell(bx, by1); ++b) {
        // Whole buckets beyond the depth bounds or outside the cheap field-of-view test.
        const Eigen::Vector2d gap = (b->low.head<2>() - eye.head<2>())
                                        .cwiseMax(eye.head<2>() - b->high.head<2>())
                                        .cwiseMax(0.0);
        if (gap.squaredNorm() > far2 + kCullSlackM) continue;
        const Eigen::Vector2d reach = (b->low.head<2>() - eye.head<2>())
                                          .cwiseAbs()
                                          .cwiseMax((b->high.head<2>() - eye.head<2>()).cwiseAbs());
        if (reach.squaredNorm() < near2 - kCullSlackM) continue;
        const Eigen::Vector3d low_in_camera = camera_from_world * b->low;
        const Eigen::Matrix3d edges_in_camera =
            camera_from_world.linear() * (b->high - b->low).asDiagonal();
        if (-boxMinimum(Eigen::Vector3d(0.0, 0.0, -1.0), low_in_camera, edges_in_camera) <
            -kCullSlackM) {
          continue;  // every corner at z <= -slack: behind the camera
        }
        bool outside = false;
        for (const Eigen::Vector3d& u : beside) {
          if (boxMinimum(u, low_in_camera, edges_in_camera) > kCullSlackM) {
            outside = true;
            break;
          }
        }
        if (outside) continue;
        for (std::uint32_t r = b->begin; r < b->end; ++r) {
          const std::uint32_t v = by_bucket[r].second;
          const Eigen::Vector3d& c = centre[v];
          const double d2 = (c - eye).head<2>().squaredNorm();
          if (d2 < near2 || d2 > far2) continue;
          const Eigen::Vector3d p_in_camera = camera_from_world * c;
          if (!(p_in_camera.z() > 0.0) || std::abs(p_in_camera.x()) > max_x * p_in_camera.z() ||
              std::abs(p_in_camera.y()) > max_y * p_in_camera.z()) {
            continue;
          }
          // Camera::project without its depth test, which has just passed.
          if (!camera.contains(projectIntrinsics(intrinsics, p_in_camera))) {
            continue;  // outside the field of view
          }
          bool seen_in_a_box = false;
          for (std::uint32_t i = table.start[v]; i < table.start[v + 1] && !seen_in_a_box; ++i) {
            seen_in_a_box = table.frame_of[table.detection[i]] == f;
          }
          if (!seen_in_a_box) ++misses[v];
        }
      }
    }
  }
  return misses;
}

namespace {

// A voxel's one log-odds update: its hits times logit(prob_hit) plus its misses times
// logit(prob_miss).
double voxelUpdate(const VoxelIncidences& table, std::span<const std::uint32_t> misses,
                   std::size_t v, double l_hit, double l_miss) {
  return l_hit * (table.start[v + 1] - table.start[v]) + l_miss * misses[v];
}

}  // namespace

std::vector<bool> occupiedVoxels(const VoxelIncidences& table,
                                 std::span<const std::uint32_t> misses,
                                 const VoxelMinerOptions& o) {
  // OctoMap's arithmetic for a new leaf (log-odds 0) given one update: float log-odds, the
  // sum clamped to [clamping_min, clamping_max] (OccupancyOcTreeBase::updateNodeLogOdds),
  // occupied at or above the threshold (isNodeOccupied).
  const float clamp_min = octomap::logodds(o.clamping_min);
  const float clamp_max = octomap::logodds(o.clamping_max);
  const float threshold = octomap::logodds(o.occupancy_threshold);
  const double l_hit = logOdds(o.prob_hit);
  const double l_miss = logOdds(o.prob_miss);
  const std::size_t m = table.voxels.size();
  std::vector<bool> occupied(m, false);
  for (std::size_t v = 0; v < m; ++v) {
    const double update = voxelUpdate(table, misses, v, l_hit, l_miss);
    float value = 0.0f + static_cast<float>(update);
    if (value < clamp_min) {
      value = clamp_min;
    } else if (value > clamp_max) {
      value = clamp_max;
    }
    occupied[v] = value >= threshold;
  }
  return occupied;
}

std::vector<bool> fuseIntoOctree(const VoxelIncidences& table,
                                 std::span<const std::uint32_t> misses, const VoxelMinerOptions& o,
                                 octomap::OcTree& tree) {
  tree.setResolution(o.voxel_size_m);
  tree.setProbHit(o.prob_hit);
  tree.setProbMiss(o.prob_miss);
  tree.setOccupancyThres(o.occupancy_threshold);
  tree.setClampingThresMin(o.clamping_min);
  tree.setClampingThresMax(o.clamping_max);
  const double l_hit = logOdds(o.prob_hit);
  const double l_miss = logOdds(o.prob_miss);
  const std::size_t m = table.voxels.size();
  for (std::size_t v = 0; v < m; ++v) {
    const double update = voxelUpdate(table, misses, v, l_hit, l_miss);
    tree.updateNode(octreeKey(table.voxel(v)), static_cast<float>(update), true);
  }
  tree.updateInnerOccupancy();
  std::vector<bool> occupied(m, false);
  for (std::size_t v = 0; v < m; ++v) {
    const octomap::OcTreeNode* node = tree.search(octreeKey(table.voxel(v)));
    occupied[v] = node != nullptr && tree.isNodeOccupied(node);
  }
  return occupied;
}

std::vector<Pair> scoreVoxelPairs(const Episode& episode, const VoxelIncidences& table,
                                  const std::vector<bool>& occupied, const VoxelMinerOptions& o,
                                  std::span<const std::uint32_t> track_of) {
  const auto& dets = episode.detections();
  const std::size_t n = dets.size();
  const std::size_t m = table.voxels.size();
  const auto& frame_of = table.frame_of;
  const bool tracked = !track_of.empty();
  if (tracked && track_of.size() != n) {
    throw std::invalid_argument("scoreVoxelPairs: track_of needs one entry per detection");
  }
  // Which incidences count: those of occupied voxels and, with tracks, those their track
  // supports (at least ceil(track_support · members) of its members contain the voxel).
  std::vector<std::uint8_t> keep(table.detection.size(), 0);
  std::vector<std::uint32_t> members;
  std::vector<std::uint32_t> need;
  if (tracked) {
    std::uint32_t tracks = 0;
    for (const std::uint32_t t : track_of) tracks = std::max(tracks, t + 1);
    members.assign(tracks, 0);
    for (const std::uint32_t t : track_of) ++members[t];
    need.resize(tracks);
    for (std::uint32_t t = 0; t < tracks; ++t) {
      need[t] = std::max<std::uint32_t>(
          1, static_cast<std::uint32_t>(std::ceil(o.track_support * members[t] - 1e-9)));
    }
  }
  std::vector<std::uint32_t> here;
  for (std::size_t v = 0; v < m; ++v) {
    if (!occupied[v]) continue;
    if (!tracked) {
      std::fill(keep.begin() + table.start[v], keep.begin() + table.start[v + 1], 1);
      continue;
    }
    here.clear();
    for (std::uint32_t r = table.start[v]; r < table.start[v + 1]; ++r) {
      here.push_back(track_of[table.detection[r]]);
    }
    std::sort(here.begin(), here.end());
    for (std::uint32_t r = table.start[v]; r < table.start[v + 1]; ++r) {
      const std::uint32_t t = track_of[table.detection[r]];
      const auto [lo, hi] = std::equal_range(here.begin(), here.end(), t);
      keep[r] = static_cast<std::uint32_t>(hi - lo) >= need[t];
    }
  }
  // Each detection's height over its floor contact and place on the floor, where the
  // cross-view factors need them (NaN where its box has none).
  std::vector<double> height_of;
  std::vector<Eigen::Vector2d> place_of;
  const bool heights = o.height_agreement_power > 0.0 && o.floor_contact;
  const bool places = o.position_agreement_sigma_m > 0.0 && o.floor_contact;
  if (heights) height_of.assign(n, std::numeric_limits<double>::quiet_NaN());
  if (places) {
    place_of.assign(n, Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN()));
  }
  for (std::size_t d = 0; (heights || places) && d < n; ++d) {
    if (borderCut(dets[d].box_px, episode.camera()).bottom) continue;
    const auto [frustum, bounds] = boundedFrustum(episode, d, o);
    if (heights) {
      if (const std::optional<double> h = heightAtFloorContact(frustum, bounds.floor_z_m)) {
        height_of[d] = *h;
      }
    }
    if (places) {
      if (const std::optional<Eigen::Vector2d> p =
              footprintCentreAtFloorContact(frustum, bounds.floor_z_m)) {
        place_of[d] = *p;
      }
    }
  }
  const double position_scale =
      o.position_agreement_sigma_m > 0.0
          ? 1.0 / (2.0 * o.position_agreement_sigma_m * o.position_agreement_sigma_m)
          : 0.0;
  const auto agreement = [&](std::uint32_t a, std::uint32_t b) {
    double factor = dets[a].label == dets[b].label ? 1.0 : o.label_mismatch_factor;
    if (!height_of.empty() && std::isfinite(height_of[a]) && std::isfinite(height_of[b])) {
      const double lo = std::min(height_of[a], height_of[b]);
      const double hi = std::max(height_of[a], height_of[b]);
      factor *= hi > 0.0 ? std::pow(std::max(lo, 0.0) / hi, o.height_agreement_power) : 1.0;
    }
    if (!place_of.empty() && place_of[a].allFinite() && place_of[b].allFinite()) {
      factor *= std::exp(-(place_of[a] - place_of[b]).squaredNorm() * position_scale);
    }
    return factor;
  };
  // Voxels of each detection: the surviving entries of its column of A.
  std::vector<std::uint32_t> voxels_of(n, 0);
  for (std::size_t r = 0; r < keep.size(); ++r) {
    if (keep[r]) ++voxels_of[table.detection[r]];
  }
  // AᵀA off the diagonal, restricted to pairs of frames far enough apart: for each detection a,
  // the detections b > a after it in the rows of its occupied pairable voxels, counted in one
  // dense array; (a, b, count) ascending.
  const std::size_t gap = static_cast<std::size_t>(std::max(1, o.min_frame_gap));
  const auto frameGap = [&](std::uint32_t a, std::uint32_t b) -> std::size_t {
    return frame_of[a] > frame_of[b] ? frame_of[a] - frame_of[b] : frame_of[b] - frame_of[a];
  };
  struct Incidence {
    std::uint32_t row, row_end;  // its entry in A and the end of its voxel's row
  };
  std::vector<std::uint32_t> first_of(n + 1, 0);
  for (std::size_t v = 0; v < m; ++v) {
    if (!occupied[v] || !table.pairable[v]) continue;
    for (std::uint32_t r = table.start[v]; r < table.start[v + 1]; ++r) {
      if (keep[r]) ++first_of[table.detection[r] + 1];
    }
  }
  for (std::size_t d = 0; d < n; ++d) first_of[d + 1] += first_of[d];
  std::vector<Incidence> incidences_of(first_of[n]);
  {
    std::vector<std::uint32_t> next(first_of.begin(), first_of.end() - 1);
    for (std::size_t v = 0; v < m; ++v) {
      if (!occupied[v] || !table.pairable[v]) continue;
      for (std::uint32_t r = table.start[v]; r < table.start[v + 1]; ++r) {
        if (keep[r]) incidences_of[next[table.detection[r]]++] = {r, table.start[v + 1]};
      }
    }
  }
  struct Shared {
    std::uint32_t a, b, count;
  };
  std::vector<Shared> shared;
  {
    std::vector<std::uint32_t> count(n, 0);
    std::vector<std::uint32_t> touched;
    for (std::uint32_t a = 0; a < n; ++a) {
      for (std::uint32_t e = first_of[a]; e < first_of[a + 1]; ++e) {
        const Incidence& in = incidences_of[e];
        for (std::uint32_t q = in.row + 1; q < in.row_end; ++q) {
          const std::uint32_t b = table.detection[q];
          if (keep[q] == 0 || frameGap(a, b) < gap) continue;
          if (count[b]++ == 0) touched.push_back(b);
        }
      }
      std::sort(touched.begin(), touched.end());
      for (const std::uint32_t b : touched) {
        shared.push_back({a, b, count[b]});
        count[b] = 0;
      }
      touched.clear();
    }
  }
  const auto sharedVoxels = [&](std::uint32_t a, std::uint32_t b) -> std::uint32_t {
    const auto it =
        std::lower_bound(shared.begin(), shared.end(), std::make_pair(a, b),
                         [](const Shared& x, const std::pair<std::uint32_t, std::uint32_t>& key) {
                           return std::tie(x.a, x.b) < std::tie(key.first, key.second);
                         });
    return it != shared.end() && it->a == a && it->b == b ? it->count : 0;
  };
  const auto makePair = [&](std::uint32_t a, std::uint32_t b, double score, std::uint32_t count) {
    Pair p;
    p.anchor = dets[a].id;
    p.positive = dets[b].id;
    p.anchor_frame = dets[a].frame_id;
    p.positive_frame = dets[b].frame_id;
    p.score = score;
    p.extra = count;
    return p;
  };
  // Candidates: pairs of different tracks with enough shared voxels, and their scores before
  // the exclusivity factor.
  struct Candidate {
    std::uint32_t a, b, count;
    double score;
  };
  std::vector<Candidate> candidates;
  for (const auto& [a, b, count] : shared) {
    if (tracked && track_of[a] == track_of[b]) continue;  // paired below
    if (count < static_cast<std::uint32_t>(o.min_shared)) continue;
    candidates.push_back(
        {a, b, count,
         static_cast<double>(count) / std::min(voxels_of[a], voxels_of[b]) * agreement(a, b)});
  }
  // Exclusivity: an object shows at most once in a frame, so a detection's candidates in one
  // frame compete — each is scaled by (its score / the best of them)^frame_exclusivity_power,
  // from both of its detections' sides. The best of any frame's candidates is order-free.
  std::unordered_map<std::uint64_t, double> best_in_frame;
  const auto slot = [&](std::uint32_t d, std::uint32_t other) {
    return (static_cast<std::uint64_t>(d) << 32) | frame_of[other];
  };
  if (o.frame_exclusivity_power > 0.0) {
    for (const Candidate& c : candidates) {
      for (const std::uint64_t k : {slot(c.a, c.b), slot(c.b, c.a)}) {
        double& best = best_in_frame[k];
        best = std::max(best, c.score);
      }
    }
  }
  for (Candidate& c : candidates) {
    if (o.frame_exclusivity_power > 0.0 && c.score > 0.0) {
      c.score *= std::pow(c.score / best_in_frame.at(slot(c.a, c.b)), o.frame_exclusivity_power) *
                 std::pow(c.score / best_in_frame.at(slot(c.b, c.a)), o.frame_exclusivity_power);
    }
  }
  // The graph of candidate pairs: each detection's candidates in index order with their scores
  // (copies, so that a candidate's score can be replaced as it is computed), and the sum of
  // its scores.
  std::sort(candidates.begin(), candidates.end(), [](const Candidate& x, const Candidate& y) {
    return std::tie(x.a, x.b) < std::tie(y.a, y.b);
  });
  std::vector<std::vector<std::pair<std::uint32_t, double>>> neighbours;
  std::vector<double> weight_of;
  const auto buildGraph = [&] {
    neighbours.assign(n, {});
    weight_of.assign(n, 0.0);
    for (const Candidate& c : candidates) {
      neighbours[c.a].emplace_back(c.b, c.score);
      neighbours[c.b].emplace_back(c.a, c.score);
    }
    for (std::size_t d = 0; d < n; ++d) {
      std::sort(neighbours[d].begin(), neighbours[d].end());
      for (const auto& [other, w] : neighbours[d]) weight_of[d] += w;
    }
  };
  // Neighbourhood agreement: the weighted Dice overlap of the two detections' neighbourhoods in
  // the candidate graph (edge weights: the scores so far), the pair's own edge counted on both
  // sides. Candidates and neighbours in index order, so that every sum has one order.
  if (o.neighbourhood_agreement_power > 0.0) {
    buildGraph();
    for (Candidate& c : candidates) {
      const auto& x = neighbours[c.a];
      const auto& y = neighbours[c.b];
      double common = 0.0;
      for (std::size_t i = 0, j = 0; i < x.size() && j < y.size();) {
        if (x[i].first < y[j].first) {
          ++i;
        } else if (y[j].first < x[i].first) {
          ++j;
        } else {
          common += std::min(x[i].second, y[j].second);
          ++i;
          ++j;
        }
      }
      const double total = weight_of[c.a] + weight_of[c.b] + 2.0 * c.score;
      const double dice = total > 0.0 ? 2.0 * (common + c.score) / total : 0.0;
      c.score *= std::pow(dice, o.neighbourhood_agreement_power);
    }
  }
  std::vector<Pair> pairs;
  for (const Candidate& c : candidates) {
    if (c.score < o.min_score) continue;
    pairs.push_back(makePair(c.a, c.b, c.score, c.count));
  }
  // Completion: two detections that are no candidate but share candidates — the opposite sides
  // of one object, whose bands do not meet — are paired with the score w · D², D the weighted
  // Dice overlap of their neighbourhoods in the graph of the final candidate scores. For each
  // detection a, the detections c > a two steps away are accumulated over the paths a–b–c in
  // the order of b, so that every sum has one order.
  if (o.completion_weight > 0.0) {
    buildGraph();
    std::vector<double> common(n, 0.0);
    std::vector<std::uint8_t> state(n, 0);  // 1: a or a neighbour of a; 2: reached from a
    std::vector<std::uint32_t> reached;
    for (std::uint32_t a = 0; a < n; ++a) {
      if (neighbours[a].empty()) continue;
      state[a] = 1;
      for (const auto& [b, s_ab] : neighbours[a]) state[b] = 1;
      for (const auto& [b, s_ab] : neighbours[a]) {
        for (const auto& [c, s_bc] : neighbours[b]) {
          if (c <= a || state[c] == 1 || frameGap(a, c) < gap) continue;
          if (tracked && track_of[a] == track_of[c]) continue;  // paired as a track
          if (state[c] == 0) {
            state[c] = 2;
            reached.push_back(c);
          }
          common[c] += std::min(s_ab, s_bc);
        }
      }
      std::sort(reached.begin(), reached.end());
      for (const std::uint32_t c : reached) {
        const double dice = 2.0 * common[c] / (weight_of[a] + weight_of[c]);
        const double score = o.completion_weight * dice * dice;
        if (score >= o.min_score) pairs.push_back(makePair(a, c, score, sharedVoxels(a, c)));
        common[c] = 0.0;
        state[c] = 0;
      }
      reached.clear();
      state[a] = 0;
      for (const auto& [b, s_ab] : neighbours[a]) state[b] = 0;
    }
  }
  if (tracked) {
    // Every two members of a track, with their shared voxels for the record.
    std::vector<std::vector<std::uint32_t>> of_track(members.size());
    for (std::uint32_t d = 0; d < n; ++d) of_track[track_of[d]].push_back(d);
    for (const auto& track : of_track) {
      for (std::size_t i = 0; i < track.size(); ++i) {
        for (std::size_t j = i + 1; j < track.size(); ++j) {
          const std::uint32_t a = track[i];
          const std::uint32_t b = track[j];
          if (frameGap(a, b) < gap) continue;
          pairs.push_back(makePair(a, b, 1.0, sharedVoxels(a, b)));
        }
      }
    }
  }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& x, const Pair& y) {
    return std::tie(x.anchor, x.positive) < std::tie(y.anchor, y.positive);
  });
  return pairs;
}

double VoxelMiner::estimateBytes(const Episode& episode) const {
  return estimateIncidences(episode, options_) * kBytesPerIncidence;
}

EpisodeMining VoxelMiner::mine(const Episode& episode, const MineRequest& request) const {
  const std::uint64_t max_incidences =
      request.max_bytes > 0 ? static_cast<std::uint64_t>(request.max_bytes / kBytesPerIncidence)
                            : std::numeric_limits<std::uint64_t>::max();
  const VoxelIncidences table = enumerateIncidences(episode, options_, max_incidences);
  const std::vector<std::uint32_t> misses = carveMisses(episode, table, options_);
  // The OctoMap is built for the map alone; without one, the same occupancy is computed
  // directly.
  std::shared_ptr<octomap::OcTree> tree;
  std::vector<bool> occupied;
  if (request.with_map) {
    tree = std::make_shared<octomap::OcTree>(options_.voxel_size_m);
    occupied = fuseIntoOctree(table, misses, options_, *tree);
  } else {
    occupied = occupiedVoxels(table, misses, options_);
  }
  const std::vector<std::uint32_t> tracks =
      options_.track ? trackDetections(episode, options_.tracker) : std::vector<std::uint32_t>{};
  EpisodeMining result;
  result.pairs = scoreVoxelPairs(episode, table, occupied, options_, tracks);

  const std::size_t m = table.voxels.size();
  result.statistics.incidences = table.detection.size();
  result.statistics.voxels = m;
  for (std::size_t v = 0; v < m; ++v) result.statistics.carved_voxels += occupied[v] ? 0 : 1;
  if (request.with_map) {
    auto map = std::make_shared<CarvedMap>();
    map->incidences = result.statistics.incidences;
    map->voxels = m;
    map->carved_voxels = result.statistics.carved_voxels;
    for (std::size_t v = 0; v < m; ++v) {
      map->observed_voxels += table.pairable[v] ? 1 : 0;
      map->misses += misses[v];
      if (!occupied[v]) continue;
      map->occupied.push_back(table.voxel(v));
      map->occupied_detections.emplace_back(table.detection.begin() + table.start[v],
                                            table.detection.begin() + table.start[v + 1]);
    }
    result.map = std::move(map);
    result.tree = std::move(tree);
  }
  return result;
}

}  // namespace voxmatch::mining
