#pragma once
// voxmatch's own method: volumetric association by frustum carving into an OctoMap.
//
// 1. Every detection's frustum, bounded by near_m … max_depth_m (horizontal distance, as in
//    polygon matching) and by default the floor slab, is enumerated voxel by voxel
//    (frustum.hpp) into flat (voxel, detection) incidence arrays: each is a hit.
// 2. Space carving (with `carve`): every frame observes each voxel that two or more frames
//    attributed (only those can link detections) and that lies inside its field of view
//    within the depth bounds; when the voxel projects into none of that frame's boxes it gets
//    a miss. Empty space is never swept.
// 3. Hits and misses are fused once per voxel into an octomap::OcTree with OctoMap's
//    log-odds model (prob_hit, prob_miss, clamping); voxels that end at or below the
//    occupancy threshold are carved and their attributions dropped. Without carving every hit
//    voxel stays occupied.
// 4. Shared voxels between detections of different frames are the entries of AᵀA for the
//    surviving voxel × detection incidence matrix A (counted exactly, per voxel); a pair's
//    score is shared / min(voxels of either detection), with voxels of a detection the
//    surviving entries of its column, times the pair's cross-view consistency factors
//    (height agreement, label agreement, exclusivity within a frame, neighbourhood agreement:
//    VoxelMinerOptions).
// 5. Completion: two detections that are no such pair but share pairs — views of one object
//    from opposite sides, whose bands share no voxel — are paired by how much their
//    neighbourhoods overlap (VoxelMinerOptions::completion_weight).
// With `track` on, a 2D tracker (tracker.hpp) first links detections of nearby frames into
// tracks. Every two members of a track become a pair of score 1; a voxel counts for a member
// only when at least ceil(track_support · n) of its track's n members contain it, so that a
// track's views, taken from a moving camera, localise its object along the rays; and stage 4
// scores only pairs of different tracks, which 3D association joins across revisits.

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "voxmatch/mining/frustum.hpp"
#include "voxmatch/mining/miner.hpp"
#include "voxmatch/mining/tracker.hpp"

namespace octomap {
class OcTree;
}

namespace voxmatch::mining {

struct VoxelMinerOptions {
  double voxel_size_m = 0.02;
  double near_m = 0.05;
  double max_depth_m = 0.7;  ///< the same default as polygon matching, to compare like for like
  bool floor_slab = true;    ///< bound frusta by the floor slab (floor robots)
  double floor_z_m = 0.0;
  /// As PolygonMinerOptions::floor_below_body: the floor (slab and contact) of each frame at
  /// z(world_from_body) + floor_z_m.
  bool floor_below_body = false;
  double max_object_height_m = 0.3;  ///< slab height
  /// Bound frusta by the floor contact of the box's bottom edge (frustum.hpp): an object rests
  /// on the floor where the rays through its box's bottom corners meet it, so what the box saw
  /// lies between contact_margin_m nearer than that line (measurement error) and
  /// max_object_depth_m beyond it. A box cut by the image's bottom border (within 2 px) gets
  /// only the far bound.
  bool floor_contact = true;
  double max_object_depth_m = 0.25;
  double contact_margin_m = 0.1;
  /// Space carving (stage 2). Off by default: a frame's missing box is evidence that a voxel is
  /// free only as far as the detector fires on what it sees (docs/method.md).
  bool carve = false;
  // OctoMap's sensor model. prob_hit, the threshold and the clamping are OctoMap's defaults;
  // prob_miss is weaker than OctoMap's 0.4 because a detector misses most objects in most
  // frames that see them (the simulator's fires in about one of five), so a frame without a
  // box over a voxel is weak evidence that it is free.
  double prob_hit = 0.7;
  double prob_miss = 0.48;
  double occupancy_threshold = 0.5;
  double clamping_min = 0.1192;
  double clamping_max = 0.971;
  int min_shared = 1;  ///< shared voxels a pair needs
  /// Cross-view consistency of a pair, as factors on its voxel score (shared / min(voxels of
  /// either)). Height: each detection with a floor contact (floor_contact on, its bottom not
  /// cut by the image border) estimates its object's height from its box's top edge over that
  /// contact (heightAtFloorContact); a pair whose two estimates are h_lo ≤ h_hi gets the factor
  /// (h_lo / h_hi)^height_agreement_power — one physical object has one height from any view,
  /// two neighbours seldom do. 0 turns it off; a pair with an estimate missing gets 1.
  double height_agreement_power = 4.0;
  /// Position: each detection with a floor contact (as for height) places its object on the
  /// floor from its box alone (footprintCentreAtFloorContact); a pair whose two places lie d
  /// apart gets the factor exp(−d² / (2 position_agreement_sigma_m²)). 0 turns it off; a pair
  /// with a place missing gets 1.
  double position_agreement_sigma_m = 0.1;
  /// Labels: a pair whose two detections carry different labels gets this factor (1: labels
  /// ignored, 0: such pairs dropped).
  double label_mismatch_factor = 0.1;
  /// Exclusivity: one object shows at most once in a frame, so the candidates that pair one
  /// detection with several detections of another frame compete. Each candidate's score
  /// (after the factors above) is multiplied by (score / best)^frame_exclusivity_power, best
  /// being the highest score among that detection's candidates in that frame, once from each
  /// of its two detections' sides; the best candidate keeps its score. 0 turns it off. Pairs
  /// within a track (score 1) are not candidates.
  double frame_exclusivity_power = 4.0;
  /// Neighbourhood agreement: views of one object share their other matches. With the scores
  /// after the factors above as edge weights of the graph of candidate pairs (S_d: the sum of
  /// detection d's), a pair (a, b) of score s gets the factor D^neighbourhood_agreement_power,
  /// D = 2 (s + Σ_c min(s_ac, s_bc)) / (S_a + S_b + 2 s) over the detections c paired with
  /// both: in (0, 1), ½ when neither has another match, near 1 when they share many matches.
  /// 0 turns it off.
  double neighbourhood_agreement_power = 2.0;
  /// Completion: views of one object from opposite sides often share no voxel — each box's
  /// band reaches only max_object_depth_m past its own contact — but share the views between
  /// them. Two detections a, c of frames at least the frame gap apart (and of different tracks)
  /// that are no candidate pair but share candidates get the score completion_weight · D², D =
  /// 2 Σ_b min(s_ab, s_cb) / (S_a + S_c) over the detections b paired with both, with the final
  /// candidate scores (after every factor above, before min_score) as edge weights; its record
  /// (Pair::extra) keeps the voxels it shares, fewer than min_shared (so 0 by default). Such a
  /// pair scores at most completion_weight. 0 turns it off.
  double completion_weight = 0.3;
  double min_score = 0.00033;  ///< the score (voxel score times the factors) a pair needs
  int min_frame_gap = 0;       ///< as in polygon matching
  /// Temporal continuity: link detections into 2D tracks (tracker.hpp), pair every two members
  /// of a track with score 1, and score voxels only between tracks (see the top of this file).
  bool track = false;
  TrackerOptions tracker;
  /// With `track`: the fraction of a track's members whose frusta must contain a voxel for it
  /// to count for any of them (1: every member; a track of one member keeps its frustum).
  double track_support = 0.5;

  /// Throws OptionError naming the field outside its range in voxelMinerOptionSchema() —
  /// voxel size not in (0, 1] m, near negative, max depth not in (0, 100] m, slab height,
  /// object depth not positive, contact margin negative, prob_hit not in (0.5, 1), prob_miss
  /// not in (0, 0.5), threshold and clamping not in (0, 1), min_shared < 1, min_score not in
  /// [0, 1], completion_weight not in [0, 1], height_agreement_power, frame_exclusivity_power or
  /// neighbourhood_agreement_power not in [0, 16],
  /// label_mismatch_factor not in [0, 1], position_agreement_sigma_m not in [0, 10] m,
  /// min_frame_gap < 0, track_support not in (0, 1], the tracker's options
  /// (TrackerOptions::validate) — and when near is not below max depth or the clamping is not
  /// ordered around the threshold.
  void validate() const;
  [[nodiscard]] FrustumBounds bounds() const;
};

/// Every option of VoxelMinerOptions: key, flag, unit, range, doc (io/option_schema.hpp).
[[nodiscard]] const io::OptionSchema<VoxelMinerOptions>& voxelMinerOptionSchema();

/// What mining one episode built: the fused map and the surviving attributions.
struct CarvedMap {
  std::size_t incidences = 0;       ///< (voxel, detection) pairs enumerated
  std::size_t voxels = 0;           ///< distinct voxels hit
  std::size_t observed_voxels = 0;  ///< voxels attributed by ≥ 2 frames (carving candidates)
  std::size_t carved_voxels = 0;    ///< … of which fell to or below the threshold
  std::size_t misses = 0;
  /// Surviving (occupied) voxels and, for each, the indices into episode.detections() that
  /// cover it; sorted by voxel.
  std::vector<VoxelIndex> occupied;
  std::vector<std::vector<std::uint32_t>> occupied_detections;
};

class VoxelMiner : public Miner {
 public:
  /// Validates the options.
  explicit VoxelMiner(VoxelMinerOptions options);
  [[nodiscard]] std::string name() const override { return "voxel"; }
  [[nodiscard]] std::string extraColumn() const override { return "shared_voxels"; }
  /// The pairs, the statistics (from the CarvedMap's counts) and, with request.with_map, the
  /// carved map and the fused OctoMap.
  [[nodiscard]] EpisodeMining mine(const Episode& episode,
                                   const MineRequest& request) const override;
  /// The estimated incidences (estimateIncidences) times kBytesPerIncidence.
  [[nodiscard]] double estimateBytes(const Episode& episode) const override;

  /// The peak memory mining takes per (voxel, detection) incidence: the incidence list while
  /// it grows and is sorted, the CSR table, misses and scores.
  static constexpr double kBytesPerIncidence = 48.0;

  [[nodiscard]] const VoxelMinerOptions& options() const { return options_; }

 private:
  VoxelMinerOptions options_;
};

}  // namespace voxmatch::mining
