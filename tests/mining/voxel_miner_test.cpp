#include "voxmatch/mining/voxel_miner.hpp"

#include "voxmatch/mining/detail/voxel_stages.hpp"

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "test_util.hpp"
#include "voxmatch/core/error.hpp"
#include "voxmatch/core/transform.hpp"
#include "voxmatch/sim/simulator.hpp"

namespace voxmatch::mining {
namespace {

using test::TempDir;

// The camera 10 cm up on the body, looking along body x.
Camera pinhole() { return test::forwardCamera(320, 0.1); }

Eigen::Isometry3d bodyAt(double x, double y, double yaw) {
  return makeRigid(Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())),
                   Eigen::Vector3d(x, y, 0));
}

// The image bound of a 10 cm cube on the floor centred at (x, y).
Box boxOf(const Camera& c, const Eigen::Isometry3d& world_from_body, double x, double y) {
  const Eigen::Isometry3d camera_from_world = (world_from_body * c.body_from_camera).inverse();
  Box b{1e9, 1e9, -1e9, -1e9};
  for (const double dx : {-0.05, 0.05}) {
    for (const double dy : {-0.05, 0.05}) {
      for (const double z : {0.0, 0.1}) {
        const auto p = *c.project(camera_from_world * Eigen::Vector3d(x + dx, y + dy, z));
        b = {std::min(b.x_min, p.x()), std::min(b.y_min, p.y()), std::max(b.x_max, p.x()),
             std::max(b.y_max, p.y())};
      }
    }
  }
  return b;
}

struct View {
  Eigen::Isometry3d world_from_body;
  std::vector<std::pair<Eigen::Vector2d, std::int64_t>> seen;  // object centre, object id
};

Episode episodeOf(const std::vector<View>& views) {
  const Camera c = pinhole();
  std::vector<Frame> frames;
  std::vector<Detection> dets;
  for (std::size_t f = 0; f < views.size(); ++f) {
    frames.push_back({FrameId(static_cast<std::int64_t>(f)),
                      static_cast<double>(f),
                      views[f].world_from_body,
                      {}});
    for (const auto& [centre, object] : views[f].seen) {
      Detection d;
      d.id = DetectionId(static_cast<std::int64_t>(dets.size()));
      d.frame_id = FrameId(static_cast<std::int64_t>(f));
      d.box_px = boxOf(c, views[f].world_from_body, centre.x(), centre.y());
      d.label = "toy";
      d.object_id = ObjectId(object);
      dets.push_back(d);
    }
  }
  return Episode("e", c, frames, dets);
}

// Carving on or off; the floor-contact bound off unless asked for, so that frusta reach to the
// max depth as the carving scenes need; the score on shared voxels alone (no agreement factor)
// and a 5 cm contact margin.
VoxelMinerOptions options(bool carve, bool floor_contact = false) {
  VoxelMinerOptions o;
  o.max_depth_m = 2.0;
  o.carve = carve;
  o.floor_contact = floor_contact;
  o.contact_margin_m = 0.05;
  o.prob_miss = 0.3;
  o.height_agreement_power = 0.0;
  o.position_agreement_sigma_m = 0.0;
  o.label_mismatch_factor = 1.0;
  o.frame_exclusivity_power = 0.0;
  o.neighbourhood_agreement_power = 0.0;
  o.completion_weight = 0.0;
  o.min_score = 0.0;
  return o;
}

// Objects A (1, 0.5) and B (1, −0.5). View 0 at (0, −0.5) sees A, view 1 at (0, 0.5) sees
// B: their frusta cross at (0.5, 0), in front of both objects. Views 2–4 from behind
// (−0.5, ·) look through the crossing and see nothing there.
Episode crossing(bool with_empty_views) {
  std::vector<View> views = {{bodyAt(0, -0.5, std::atan2(1.0, 1.0)), {{{1, 0.5}, 0}}},
                             {bodyAt(0, 0.5, std::atan2(-1.0, 1.0)), {{{1, -0.5}, 1}}}};
  if (with_empty_views) {
    for (const double y : {-0.05, 0.0, 0.05}) views.push_back({bodyAt(-0.5, y, 0), {}});
  }
  return episodeOf(views);
}

bool hasPair(const std::vector<Pair>& pairs, std::int64_t a, std::int64_t b) {
  return std::any_of(pairs.begin(), pairs.end(), [&](const Pair& p) {
    return p.anchor == DetectionId(std::min(a, b)) && p.positive == DetectionId(std::max(a, b));
  });
}

TEST(VoxelMiner, CrossingFrustaMakeAFalsePairThatCarvingRemoves) {
  const Episode e = crossing(true);
  const auto kept = VoxelMiner(options(false)).mineEpisode(e);
  ASSERT_TRUE(hasPair(kept, 0, 1)) << "the frusta must cross for this test";
  const EpisodeMining carved = VoxelMiner(options(true)).mine(e, {.with_map = true});
  EXPECT_FALSE(hasPair(carved.pairs, 0, 1));
  ASSERT_NE(carved.map, nullptr);
  EXPECT_GT(carved.map->carved_voxels, 0u);
  EXPECT_GT(carved.map->misses, 0u);
  EXPECT_EQ(carved.statistics.carved_voxels, carved.map->carved_voxels);
  EXPECT_EQ(carved.statistics.incidences, carved.map->incidences);
  // Without a request there is no map, and the same pairs and statistics.
  const EpisodeMining plain = VoxelMiner(options(true)).mine(e, {});
  EXPECT_EQ(plain.map, nullptr);
  EXPECT_EQ(plain.tree, nullptr);
  EXPECT_EQ(plain.pairs, carved.pairs);
  EXPECT_EQ(plain.statistics.voxels, carved.statistics.voxels);
  // Without views of the crossing there is nothing to carve it with.
  EXPECT_TRUE(hasPair(VoxelMiner(options(true)).mineEpisode(crossing(false)), 0, 1));
}

TEST(VoxelMiner, TheFloorContactBoundRemovesACrossingInFrontOfBothObjects) {
  // The crossing lies in front of both objects, nearer than where either box's bottom edge
  // meets the floor: the bound excludes it even without carving.
  const Episode e = crossing(false);
  ASSERT_TRUE(hasPair(VoxelMiner(options(false)).mineEpisode(e), 0, 1));
  const EpisodeMining bounded = VoxelMiner(options(false, true)).mine(e, {.with_map = true});
  EXPECT_FALSE(hasPair(bounded.pairs, 0, 1));
  const CarvedMap& map = *bounded.map;
  // What is left of each frustum lies around its object: within 5 cm before its front face
  // and 25 cm beyond the contact line.
  for (std::size_t v = 0; v < map.occupied.size(); ++v) {
    const Eigen::Vector3d c = voxelCenter(map.occupied[v], 0.02);
    for (const std::uint32_t d : map.occupied_detections[v]) {
      const Eigen::Vector2d object = d == 0 ? Eigen::Vector2d(1, 0.5) : Eigen::Vector2d(1, -0.5);
      EXPECT_LT((c.head<2>() - object).norm(), 0.05 * std::sqrt(2.0) + 0.25 + 0.05)
          << "detection " << d << " voxel " << c.transpose();
    }
  }
}

class OneObjectSeenFromManyAngles : public ::testing::TestWithParam<bool> {};

TEST_P(OneObjectSeenFromManyAngles, IsOneGroup) {
  std::vector<View> views;
  for (int k = 0; k < 12; ++k) {
    const double angle = 2 * M_PI * k / 12;
    const double x = 1.0 + 0.6 * std::cos(angle), y = 0.6 * std::sin(angle);
    views.push_back({bodyAt(x, y, angle + M_PI), {{{1.0, 0.0}, 7}}});
  }
  const Episode e = episodeOf(views);
  const auto pairs = VoxelMiner(options(true, GetParam())).mineEpisode(e);
  const auto groups = groupDetections(e, pairs);
  EXPECT_EQ(std::set<std::size_t>(groups.begin(), groups.end()).size(), 1u);
  for (const Pair& p : pairs) {
    EXPECT_GT(p.extra, 0.0);
    EXPECT_GT(p.score, 0.0);
    EXPECT_LE(p.score, 1.0);
  }
  EXPECT_GE(pairs.size(), 30u);  // most of the 66 view pairs share voxels at the object
}

INSTANTIATE_TEST_SUITE_P(FloorContact, OneObjectSeenFromManyAngles, ::testing::Bool());

TEST(VoxelMiner, FusedOctoMapWritesAndReadsBackTheSameOccupiedVoxels) {
  TempDir dir;
  const Episode e = crossing(true);
  const EpisodeMining mined = VoxelMiner(options(true)).mine(e, {.with_map = true});
  const CarvedMap& map = *mined.map;
  octomap::OcTree& tree = *mined.tree;
  ASSERT_FALSE(map.occupied.empty());
  ASSERT_TRUE(tree.writeBinary((dir / "map.bt").string()));
  octomap::OcTree back(0.02);
  ASSERT_TRUE(back.readBinary((dir / "map.bt").string()));
  std::size_t occupied = 0;
  for (auto it = back.begin_leafs(); it != back.end_leafs(); ++it) {
    if (back.isNodeOccupied(*it))
      occupied += static_cast<std::size_t>(std::pow(8, back.getTreeDepth() - it.getDepth()));
  }
  EXPECT_EQ(occupied, map.occupied.size());
  for (const VoxelIndex& v : map.occupied) {
    const Eigen::Vector3d c = voxelCenter(v, 0.02);
    const auto* node = back.search(c.x(), c.y(), c.z());
    ASSERT_NE(node, nullptr);
    EXPECT_TRUE(back.isNodeOccupied(node));
  }
}

TEST(VoxelMiner, OccupancyWithoutTheTreeIsTheOctoMapsOccupancy) {
  // On a simulated home, carved and not, with the default sensor model and with one whose
  // clamping and threshold bind: occupiedVoxels answers as fuseIntoOctree does, voxel for
  // voxel, and mining without a map gives the pairs mining with one does.
  const Episode e = sim::simulateHome(sim::SimulatorOptions::preset(sim::Preset::kTiny), 0).episode;
  for (const bool carve : {false, true}) {
    for (const bool tight : {false, true}) {
      VoxelMinerOptions o;
      o.carve = carve;
      if (tight) {
        o.prob_hit = 0.9;
        o.prob_miss = 0.2;
        o.clamping_min = 0.3;
        o.clamping_max = 0.8;
        o.occupancy_threshold = 0.75;
      }
      const VoxelIncidences table = enumerateIncidences(e, o);
      const std::vector<std::uint32_t> misses = carveMisses(e, table, o);
      octomap::OcTree tree(o.voxel_size_m);
      const std::vector<bool> from_tree = fuseIntoOctree(table, misses, o, tree);
      ASSERT_GT(from_tree.size(), 100u);
      EXPECT_EQ(occupiedVoxels(table, misses, o), from_tree) << carve << tight;
      const std::size_t occupied = std::count(from_tree.begin(), from_tree.end(), true);
      if (carve) {
        EXPECT_LT(occupied, from_tree.size()) << "carving must empty some voxels";
      }
      const VoxelMiner miner(o);
      EXPECT_EQ(miner.mine(e, {}).pairs, miner.mine(e, {.with_map = true}).pairs);
    }
  }
}

TEST(VoxelMiner, SlabLimitsTheVoxelsEnumerated) {
  const Episode e = crossing(false);
  VoxelMinerOptions o = options(false);
  const MiningStatistics with = VoxelMiner(o).mine(e, {}).statistics;
  o.floor_slab = false;
  const MiningStatistics without = VoxelMiner(o).mine(e, {}).statistics;
  EXPECT_GT(without.incidences, with.incidences);
}

// The same episode with every body pose raised by dz (a road climbing out of the world
// frame's level).
Episode lifted(const Episode& e, double dz) {
  std::vector<Frame> frames = e.frames();
  for (Frame& f : frames) f.world_from_body.translation().z() += dz;
  return Episode(e.id(), e.camera(), frames, e.detections());
}

TEST(VoxelMiner, FloorBelowBodyFollowsTheVehicle) {
  const Episode e = crossing(true);
  VoxelMinerOptions o = options(false);
  const auto level = VoxelMiner(o).mineEpisode(e);
  ASSERT_FALSE(level.empty());
  const Episode raised = lifted(e, 1.3);
  // The world floor at z = 0 lies 1.3 m below the slab the cameras now look at: nothing.
  EXPECT_TRUE(VoxelMiner(o).mineEpisode(raised).empty());
  // Measured from the body, the floor rises with the vehicle: the very same pairs.
  o.floor_below_body = true;
  const auto followed = VoxelMiner(o).mineEpisode(raised);
  ASSERT_EQ(followed.size(), level.size());
  for (std::size_t i = 0; i < level.size(); ++i) {
    EXPECT_EQ(followed[i].anchor, level[i].anchor);
    EXPECT_EQ(followed[i].positive, level[i].positive);
    EXPECT_DOUBLE_EQ(followed[i].score, level[i].score);
  }
}

TEST(VoxelMiner, ACameraBeyondOctoMapsKeyRangeIsADataErrorNamingTheFrame) {
  // 1 mm voxels reach only 32.8 m from the origin; a camera 40 m out is beyond it.
  std::vector<View> views = {{bodyAt(1, 0, 0), {{{2, 0}, 0}}}, {bodyAt(40, 0, 0), {{{41, 0}, 0}}}};
  VoxelMinerOptions o = options(false);
  o.voxel_size_m = 0.001;
  o.max_depth_m = 1.5;
  EXPECT_DATA_ERROR((void)VoxelMiner(o).mineEpisode(episodeOf(views)), "e",
                    "the camera of frame 1 is at (40.00, 0.00, 0.10) m, beyond the 31.27 m");
  EXPECT_DATA_ERROR((void)estimateIncidences(episodeOf(views), o), "e", "frame 1");
  o.voxel_size_m = 0.002;  // reaches 65.5 m
  EXPECT_NO_THROW((void)VoxelMiner(o).mineEpisode(episodeOf(views)));
}

// Views from (x, y) for y in `ys`, each turned to face `target` and seeing the objects listed.
std::vector<View> facing(double x, const std::vector<double>& ys, Eigen::Vector2d target,
                         const std::vector<std::pair<Eigen::Vector2d, std::int64_t>>& seen) {
  std::vector<View> views;
  for (const double y : ys) {
    views.push_back({bodyAt(x, y, std::atan2(target.y() - y, target.x() - x)), seen});
  }
  return views;
}

VoxelMinerOptions tracking() {
  VoxelMinerOptions o = options(false);
  o.track = true;
  o.min_score = 0.3;
  return o;
}

const std::vector<double> kSweep = {-0.3, -0.2, -0.1, 0.0, 0.1, 0.2, 0.3};

// Sweeps past three objects, for the work estimate.
Episode threeSweeps() {
  std::vector<View> views = facing(0.0, kSweep, {1, 0}, {{{1, 0}, 0}});
  for (const View& v : facing(0.5, kSweep, {1.5, 0.4}, {{{1.5, 0.4}, 1}})) views.push_back(v);
  for (const View& v : facing(-0.4, kSweep, {0.6, -0.5}, {{{0.6, -0.5}, 2}})) views.push_back(v);
  return episodeOf(views);
}

TEST(VoxelMiner, TheWorkEstimateIsNearTheIncidencesEnumerated) {
  const Episode e = threeSweeps();
  for (const bool contact : {false, true}) {
    for (const double voxel : {0.01, 0.02, 0.04}) {
      for (const double depth : {1.5, 3.0}) {
        VoxelMinerOptions o = options(false, contact);
        o.voxel_size_m = voxel;
        o.max_depth_m = depth;
        const double counted = static_cast<double>(enumerateIncidences(e, o).detection.size());
        const double estimated = estimateIncidences(e, o);
        ASSERT_GT(counted, 0.0);
        EXPECT_NEAR(estimated / counted, 1.0, 0.3)
            << "contact " << contact << ", voxel " << voxel << ", depth " << depth << ": "
            << estimated << " estimated, " << counted << " counted";
      }
    }
  }
}

TEST(VoxelMiner, StopsBeforeStoringMoreIncidencesThanItsBudget) {
  const Episode e = threeSweeps();
  const VoxelMinerOptions o = options(false);
  const std::size_t all = enumerateIncidences(e, o).detection.size();
  EXPECT_EQ(enumerateIncidences(e, o, all).detection.size(), all);
  try {
    (void)enumerateIncidences(e, o, all - 1);
    ADD_FAILURE() << "no error";
  } catch (const OptionError& error) {
    EXPECT_EQ(error.option(), "max_memory");
    EXPECT_THAT(error.what(), ::testing::HasSubstr("voxel incidences"));
  }
  // Through mine(): the request's bytes bound the incidences.
  MineRequest request;
  request.max_bytes = VoxelMiner::kBytesPerIncidence * static_cast<double>(all) / 2;
  EXPECT_THROW((void)VoxelMiner(o).mine(e, request), OptionError);
  request.max_bytes = VoxelMiner::kBytesPerIncidence * static_cast<double>(all);
  EXPECT_NO_THROW((void)VoxelMiner(o).mine(e, request));
}

// A at (1, 0) and B at (1.8, 0), one behind the other on the line y = 0. One pass from x = 0
// sees only A (B hidden behind it), frames 0-6; after five empty frames a pass from x = 2.8,
// looking back, sees only B, frames 12-18. The views at y = 0 of both passes look along the
// line through both objects, so their frusta share the voxels of both.
Episode oneBehindTheOther() {
  std::vector<View> views = facing(0.0, kSweep, {1, 0}, {{{1, 0}, 0}});
  for (int k = 0; k < 5; ++k) views.push_back({bodyAt(5, 5, 0), {}});
  for (const View& v : facing(2.8, kSweep, {1.8, 0}, {{{1.8, 0}, 1}})) views.push_back(v);
  return episodeOf(views);
}

TEST(VoxelMiner, TrackingSeparatesTwoObjectsOneBehindTheOther) {
  const Episode e = oneBehindTheOther();
  const auto wrong = [&](const std::vector<Pair>& pairs) {
    return std::count_if(pairs.begin(), pairs.end(), [](const Pair& p) {
      return (p.anchor.value() < 7) != (p.positive.value() < 7);
    });
  };
  VoxelMinerOptions untracked = tracking();
  untracked.track = false;
  const auto plain = VoxelMiner(untracked).mineEpisode(e);
  ASSERT_TRUE(hasPair(plain, 3, 10)) << "the two views along the line must share voxels";
  ASSERT_GT(wrong(plain), 0);
  const auto tracked = VoxelMiner(tracking()).mineEpisode(e);
  EXPECT_EQ(wrong(tracked), 0);
  // Within each pass, every two views are a pair of score 1: 21 + 21.
  ASSERT_EQ(tracked.size(), 42u);
  for (const Pair& p : tracked) EXPECT_DOUBLE_EQ(p.score, 1.0);
  const auto tracks = trackDetections(e, tracking().tracker);
  EXPECT_EQ(std::set<std::uint32_t>(tracks.begin(), tracks.begin() + 7).size(), 1u);
  EXPECT_EQ(std::set<std::uint32_t>(tracks.begin() + 7, tracks.end()).size(), 1u);
  EXPECT_NE(tracks.front(), tracks.back());
}

TEST(VoxelMiner, TrackingJoinsTwoPassesOverOneObjectIn3D) {
  // One object at (1, 0) seen on two passes (frames 0-6, then 12-18 from the other side, at
  // x = 2): the tracker cannot link them, the supported voxels do.
  std::vector<View> views = facing(0.0, kSweep, {1, 0}, {{{1, 0}, 0}});
  for (int k = 0; k < 5; ++k) views.push_back({bodyAt(5, 5, 0), {}});
  for (const View& v : facing(2.0, kSweep, {1, 0}, {{{1, 0}, 0}})) views.push_back(v);
  const Episode e = episodeOf(views);
  const auto tracks = trackDetections(e, tracking().tracker);
  ASSERT_NE(tracks.front(), tracks.back()) << "the passes must be two tracks";
  const auto pairs = VoxelMiner(tracking()).mineEpisode(e);
  std::size_t across = 0;
  for (const Pair& p : pairs) {
    if ((p.anchor.value() < 7) == (p.positive.value() < 7)) continue;
    ++across;
    EXPECT_GE(p.score, 0.3);
    EXPECT_GT(p.extra, 0);
  }
  EXPECT_GT(across, 0u);
  // Deterministic: the same pairs again.
  const auto again = VoxelMiner(tracking()).mineEpisode(e);
  ASSERT_EQ(again.size(), pairs.size());
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    EXPECT_EQ(again[k].anchor, pairs[k].anchor);
    EXPECT_EQ(again[k].positive, pairs[k].positive);
    EXPECT_EQ(again[k].score, pairs[k].score);
  }
}

// The score of the pair (a, b) in `pairs`; NaN when absent.
double scoreOf(const std::vector<Pair>& pairs, std::int64_t a, std::int64_t b) {
  for (const Pair& p : pairs) {
    if (p.anchor == DetectionId(std::min(a, b)) && p.positive == DetectionId(std::max(a, b))) {
      return p.score;
    }
  }
  return std::nan("");
}

// One 10 cm cube at (1, 0) seen from (0.3, -0.1) and, nearer, from (0.6, 0.2).
Episode oneCubeTwoViews() {
  return episodeOf({{bodyAt(0.3, -0.1, std::atan2(0.1, 0.7)), {{{1, 0}, 0}}},
                    {bodyAt(0.6, 0.2, std::atan2(-0.2, 0.4)), {{{1, 0}, 0}}}});
}

TEST(VoxelMiner, HeightAgreementScalesAPairByItsHeightRatioToThePower) {
  // The second box's top edge 8 px low (a detector's jitter): a lower height from that view.
  const Episode exact = oneCubeTwoViews();
  std::vector<Detection> dets = exact.detections();
  dets[1].box_px.y_min += 8;
  const Episode e("e", exact.camera(), exact.frames(), dets);
  VoxelMinerOptions o = options(false, true);
  const double plain = scoreOf(VoxelMiner(o).mineEpisode(e), 0, 1);
  ASSERT_GT(plain, 0.0) << "the two views must share voxels";
  std::vector<double> height;
  for (const Detection& d : e.detections()) {
    const Frustum f =
        makeFrustum(e.camera(), e.worldFromCamera(e.frames()[d.frame_id.value()]), d.box_px);
    height.push_back(*heightAtFloorContact(f, 0.0));
  }
  // The cube's top is at the camera's 10 cm, so its top edge lies on the horizon: exactly the
  // cube's height from any distance. The lowered edge gives less.
  EXPECT_NEAR(height[0], 0.1, 1e-9);
  EXPECT_LT(height[1], 0.1 - 1e-3);
  EXPECT_GT(height[1], 0.05);
  const double ratio = std::min(height[0], height[1]) / std::max(height[0], height[1]);
  o.height_agreement_power = 3;
  EXPECT_NEAR(scoreOf(VoxelMiner(o).mineEpisode(e), 0, 1), plain * std::pow(ratio, 3), 1e-12);
  // Without the floor-contact bound there is no contact, so no height and no factor.
  VoxelMinerOptions unbounded = options(false, false);
  const double free_plain = scoreOf(VoxelMiner(unbounded).mineEpisode(e), 0, 1);
  unbounded.height_agreement_power = 3;
  EXPECT_EQ(scoreOf(VoxelMiner(unbounded).mineEpisode(e), 0, 1), free_plain);
}

TEST(VoxelMiner, PositionAgreementScalesAPairByTheGaussianOfTheDistanceBetweenItsPlaces) {
  // The second box shifted 6 px right: that view places the cube a little to one side.
  const Episode exact = oneCubeTwoViews();
  std::vector<Detection> dets = exact.detections();
  dets[1].box_px.x_min += 6;
  dets[1].box_px.x_max += 6;
  const Episode e("e", exact.camera(), exact.frames(), dets);
  VoxelMinerOptions o = options(false, true);
  const double plain = scoreOf(VoxelMiner(o).mineEpisode(e), 0, 1);
  ASSERT_GT(plain, 0.0) << "the two views must share voxels";
  std::vector<Eigen::Vector2d> place;
  for (const Detection& d : e.detections()) {
    const Frustum f =
        makeFrustum(e.camera(), e.worldFromCamera(e.frames()[d.frame_id.value()]), d.box_px);
    place.push_back(*footprintCentreAtFloorContact(f, 0.0));
  }
  // The cube's near face lies 5 cm before its centre from either view, and the box is about as
  // wide as the cube: each place is within a few centimetres of (1, 0).
  EXPECT_LT((place[0] - Eigen::Vector2d(1, 0)).norm(), 0.03);
  const double d = (place[0] - place[1]).norm();
  ASSERT_GT(d, 0.005);
  o.position_agreement_sigma_m = 0.05;
  EXPECT_NEAR(scoreOf(VoxelMiner(o).mineEpisode(e), 0, 1),
              plain * std::exp(-d * d / (2 * 0.05 * 0.05)), 1e-12);
  // Without the floor-contact bound there is no contact, so no place and no factor.
  VoxelMinerOptions unbounded = options(false, false);
  const double free_plain = scoreOf(VoxelMiner(unbounded).mineEpisode(e), 0, 1);
  unbounded.position_agreement_sigma_m = 0.05;
  EXPECT_EQ(scoreOf(VoxelMiner(unbounded).mineEpisode(e), 0, 1), free_plain);
}

TEST(VoxelMiner, PositionAgreementSeparatesANeighbourWhoseBandOverlaps) {
  // Cube A at (1, 0) seen along +x from the origin; cube B 15 cm behind it, at (1.15, 0), seen
  // from either side along y. The band of view 0 reaches 25 cm past A's near face, into B, so
  // the wrong pair 0-1 shares voxels as the right pair 1-2 does; the places tell them apart.
  const Episode e = episodeOf({{bodyAt(0, 0, 0), {{{1, 0}, 0}}},
                               {bodyAt(1.15, -0.8, M_PI / 2), {{{1.15, 0}, 1}}},
                               {bodyAt(1.15, 0.8, -M_PI / 2), {{{1.15, 0}, 1}}}});
  VoxelMinerOptions o = options(false, true);
  const auto plain = VoxelMiner(o).mineEpisode(e);
  const double wrong = scoreOf(plain, 0, 1);
  const double right = scoreOf(plain, 1, 2);
  ASSERT_GT(wrong, 0.0) << "view 0's band must reach cube B";
  ASSERT_GT(right, 0.0);
  o.position_agreement_sigma_m = 0.1;
  const auto placed = VoxelMiner(o).mineEpisode(e);
  // A's place is about 15 cm from B's: a factor near exp(-1.125) = 0.32. B's two places are
  // mirror images across y = 0, a few centimetres apart.
  EXPECT_LT(scoreOf(placed, 0, 1) / wrong, 0.5);
  EXPECT_GT(scoreOf(placed, 1, 2) / right, 0.8);
  EXPECT_GT(scoreOf(placed, 1, 2), scoreOf(placed, 0, 1));
}

TEST(VoxelMiner, LabelMismatchScalesAPairByItsFactor) {
  const Episode same = oneCubeTwoViews();
  std::vector<Detection> dets = same.detections();
  dets[1].label = "sock";
  const Episode differ("e", same.camera(), same.frames(), dets);
  VoxelMinerOptions o = options(false, true);
  const double plain = scoreOf(VoxelMiner(o).mineEpisode(same), 0, 1);
  EXPECT_EQ(scoreOf(VoxelMiner(o).mineEpisode(differ), 0, 1), plain);  // factor 1: ignored
  o.label_mismatch_factor = 0.25;
  EXPECT_NEAR(scoreOf(VoxelMiner(o).mineEpisode(differ), 0, 1), 0.25 * plain, 1e-15);
  EXPECT_EQ(scoreOf(VoxelMiner(o).mineEpisode(same), 0, 1), plain);
  o.label_mismatch_factor = 0.0;
  o.min_score = 1e-9;
  EXPECT_TRUE(std::isnan(scoreOf(VoxelMiner(o).mineEpisode(differ), 0, 1)));
}

// View 0 looks along +x at cube A (1, 0), with cube B (1.3, 0) behind it in its frustum; view 1
// sees both side by side from (1.15, -1): detection 0 has two candidates in frame 1.
Episode oneViewOfTwoCubesInARow() {
  return episodeOf({{bodyAt(0, 0, 0), {{{1, 0}, 0}}},
                    {bodyAt(1.15, -1, M_PI / 2), {{{1, 0}, 0}, {{1.3, 0}, 1}}}});
}

TEST(VoxelMiner, FrameExclusivityKeepsTheBestCandidateOfAFrameAndScalesTheOthers) {
  const Episode e = oneViewOfTwoCubesInARow();
  VoxelMinerOptions o = options(false, false);
  const auto plain = VoxelMiner(o).mineEpisode(e);
  const double s1 = scoreOf(plain, 0, 1);
  const double s2 = scoreOf(plain, 0, 2);
  ASSERT_GT(s1, 0.0);
  ASSERT_GT(s2, 0.0);
  ASSERT_NE(s1, s2);
  o.frame_exclusivity_power = 2;
  const auto exclusive = VoxelMiner(o).mineEpisode(e);
  const double best = std::max(s1, s2);
  // Detection 0 sees both in frame 1; detections 1 and 2 each see only detection 0 in frame 0.
  EXPECT_NEAR(scoreOf(exclusive, 0, 1), s1 * std::pow(s1 / best, 2), 1e-15);
  EXPECT_NEAR(scoreOf(exclusive, 0, 2), s2 * std::pow(s2 / best, 2), 1e-15);
  EXPECT_EQ(std::max(scoreOf(exclusive, 0, 1), scoreOf(exclusive, 0, 2)), best);
}

TEST(VoxelMiner, NeighbourhoodAgreementIsTheWeightedDiceOfThePairsNeighbourhoods) {
  // Candidates 0-1 (s) and 0-2 (t); 1 and 2 share a frame, so they are no pair. Neighbourhood
  // sums: S0 = s + t, S1 = s, S2 = t, no common neighbour: D(0, 1) = 2s / (S0 + S1 + 2s).
  const Episode e = oneViewOfTwoCubesInARow();
  VoxelMinerOptions o = options(false, false);
  const auto plain = VoxelMiner(o).mineEpisode(e);
  ASSERT_EQ(plain.size(), 2u);
  const double s = scoreOf(plain, 0, 1);
  const double t = scoreOf(plain, 0, 2);
  o.neighbourhood_agreement_power = 1.5;
  const auto agreed = VoxelMiner(o).mineEpisode(e);
  EXPECT_NEAR(scoreOf(agreed, 0, 1), s * std::pow(2 * s / (4 * s + t), 1.5), 1e-15);
  EXPECT_NEAR(scoreOf(agreed, 0, 2), t * std::pow(2 * t / (4 * t + s), 1.5), 1e-15);
  // A pair whose detections have no other match: S_a = S_b = s, D = 2s / 4s = 1/2.
  const Episode lone = oneCubeTwoViews();
  VoxelMinerOptions bounded = options(false, true);
  const double alone = scoreOf(VoxelMiner(bounded).mineEpisode(lone), 0, 1);
  bounded.neighbourhood_agreement_power = 3;
  EXPECT_DOUBLE_EQ(scoreOf(VoxelMiner(bounded).mineEpisode(lone), 0, 1), alone / 8);
}

// The graph of `pairs`: each detection's neighbours with the pairs' scores.
std::map<std::int64_t, std::map<std::int64_t, double>> pairGraph(const std::vector<Pair>& pairs) {
  std::map<std::int64_t, std::map<std::int64_t, double>> graph;
  for (const Pair& p : pairs) {
    graph[p.anchor.value()][p.positive.value()] = p.score;
    graph[p.positive.value()][p.anchor.value()] = p.score;
  }
  return graph;
}

double weightOf(const std::map<std::int64_t, double>& neighbours) {
  double total = 0.0;
  for (const auto& [other, w] : neighbours) total += w;
  return total;
}

TEST(VoxelMiner, NeighbourhoodAgreementOnAHomeEqualsItsDefinition) {
  // On a simulated home, every pair's score is its plain score times D^2, with D computed from
  // the plain pairs by the definition (VoxelMinerOptions::neighbourhood_agreement_power).
  const Episode e = sim::simulateHome(sim::SimulatorOptions::preset(sim::Preset::kTiny), 0).episode;
  VoxelMinerOptions o;
  o.neighbourhood_agreement_power = 0.0;
  o.completion_weight = 0.0;
  o.min_score = 0.0;
  const auto plain = VoxelMiner(o).mineEpisode(e);
  ASSERT_GT(plain.size(), 20u);
  auto graph = pairGraph(plain);
  const auto sum = [&](std::int64_t d) { return weightOf(graph[d]); };
  o.neighbourhood_agreement_power = 2.0;
  const auto agreed = VoxelMiner(o).mineEpisode(e);
  ASSERT_EQ(agreed.size(), plain.size());
  for (std::size_t k = 0; k < plain.size(); ++k) {
    const std::int64_t a = plain[k].anchor.value();
    const std::int64_t b = plain[k].positive.value();
    double common = 0.0;
    for (const auto& [c, w] : graph[a]) {
      const auto it = graph[b].find(c);
      if (it != graph[b].end()) common += std::min(w, it->second);
    }
    const double s = plain[k].score;
    const double dice = 2 * (common + s) / (sum(a) + sum(b) + 2 * s);
    EXPECT_NEAR(agreed[k].score, s * dice * dice, 1e-12) << a << " " << b;
  }
}

// One 10 cm cube at (1, 0) seen from the front (frame 0), the side (frame 1) and the back
// (frame 2), each 0.5 m away. With the contact band 4 cm deep (no margin), the front and back
// bands hold opposite faces of the cube and share no voxel; the side band meets both.
Episode oneCubeFrontSideBack() {
  return episodeOf({{bodyAt(0.5, 0, 0), {{{1, 0}, 0}}},
                    {bodyAt(1, -0.5, M_PI / 2), {{{1, 0}, 0}}},
                    {bodyAt(1.5, 0, M_PI), {{{1, 0}, 0}}}});
}

VoxelMinerOptions thinBands() {
  VoxelMinerOptions o = options(false, true);
  o.max_object_depth_m = 0.04;
  o.contact_margin_m = 0.0;
  return o;
}

TEST(VoxelMiner, CompletionPairsOppositeViewsThroughTheirCommonNeighbour) {
  const Episode e = oneCubeFrontSideBack();
  const VoxelMinerOptions plain_options = thinBands();
  const auto plain = VoxelMiner(plain_options).mineEpisode(e);
  ASSERT_EQ(plain.size(), 2u);  // 0-1 and 1-2; 0 and 2 share no voxel
  const double s01 = scoreOf(plain, 0, 1);
  const double s12 = scoreOf(plain, 1, 2);
  ASSERT_GT(s01, 0.0);
  ASSERT_GT(s12, 0.0);
  VoxelMinerOptions o = plain_options;
  o.completion_weight = 0.3;
  const auto completed = VoxelMiner(o).mineEpisode(e);
  ASSERT_EQ(completed.size(), 3u);
  // S_0 = s01, S_2 = s12, one common neighbour: D = 2 min(s01, s12) / (s01 + s12).
  const double dice = 2 * std::min(s01, s12) / (s01 + s12);
  EXPECT_NEAR(scoreOf(completed, 0, 2), 0.3 * dice * dice, 1e-15);
  EXPECT_EQ(scoreOf(completed, 0, 1), s01);  // candidates keep their scores
  EXPECT_EQ(scoreOf(completed, 1, 2), s12);
  const auto it = std::find_if(completed.begin(), completed.end(), [](const Pair& p) {
    return p.positive == DetectionId(2) && p.anchor == DetectionId(0);
  });
  ASSERT_NE(it, completed.end());
  EXPECT_EQ(it->extra, 0u);  // shared voxels, for the record
  // Below min_score it is dropped; pairs too close in time are never completed.
  o.min_score = 0.3 * dice * dice * 1.01;
  EXPECT_TRUE(std::isnan(scoreOf(VoxelMiner(o).mineEpisode(e), 0, 2)));
  o.min_score = 0.0;
  o.min_frame_gap = 2;
  EXPECT_TRUE(std::isnan(scoreOf(VoxelMiner(o).mineEpisode(e), 0, 2)));
}

TEST(VoxelMiner, CompletionOnAHomeEqualsItsDefinition) {
  // On a simulated home, the pairs with completion are the pairs without it plus, for every
  // two detections of different frames that are no pair but share pairs, w · D² with D from
  // the pairs without it (VoxelMinerOptions::completion_weight); the candidates keep their
  // scores.
  const Episode e = sim::simulateHome(sim::SimulatorOptions::preset(sim::Preset::kTiny), 0).episode;
  VoxelMinerOptions o;
  o.completion_weight = 0.0;
  o.min_score = 0.0;
  const auto plain = VoxelMiner(o).mineEpisode(e);
  ASSERT_GT(plain.size(), 20u);
  auto graph = pairGraph(plain);
  std::map<std::int64_t, std::int64_t> frame_of;
  for (const Detection& d : e.detections()) frame_of[d.id.value()] = d.frame_id.value();
  const auto sum = [&](std::int64_t d) { return weightOf(graph[d]); };
  std::map<std::pair<std::int64_t, std::int64_t>, double> expected;
  for (const Pair& p : plain) expected[{p.anchor.value(), p.positive.value()}] = p.score;
  std::size_t completions = 0;
  for (const auto& [a, na] : graph) {
    for (const auto& [c, nc] : graph) {
      if (c <= a || frame_of[a] == frame_of[c] || na.count(c)) continue;
      double common = 0.0;
      for (const auto& [b, w] : na) {
        const auto it = nc.find(b);
        if (it != nc.end()) common += std::min(w, it->second);
      }
      if (common == 0.0) continue;
      const double dice = 2 * common / (sum(a) + sum(c));
      expected[{a, c}] = 0.1 * dice * dice;
      ++completions;
    }
  }
  ASSERT_GT(completions, 10u);
  o.completion_weight = 0.1;
  const auto completed = VoxelMiner(o).mineEpisode(e);
  ASSERT_EQ(completed.size(), expected.size());
  auto want = expected.begin();
  for (const Pair& p : completed) {
    EXPECT_EQ(p.anchor.value(), want->first.first);
    EXPECT_EQ(p.positive.value(), want->first.second);
    EXPECT_NEAR(p.score, want->second, 1e-12) << p.anchor.value() << " " << p.positive.value();
    ++want;
  }
}

TEST(VoxelMinerOptions, ValidateRejectsBadValues) {
  EXPECT_NO_THROW(VoxelMinerOptions().validate());
  const auto rejects = [](auto change, const std::string& field) {
    VoxelMinerOptions o;
    change(o);
    try {
      o.validate();
      ADD_FAILURE() << "accepted bad " << field;
    } catch (const OptionError& e) {
      EXPECT_EQ(e.option(), field);
    }
  };
  rejects([](VoxelMinerOptions& o) { o.voxel_size_m = 0; }, "voxel_size_m");
  rejects([](VoxelMinerOptions& o) { o.voxel_size_m = -0.02; }, "voxel_size_m");
  rejects([](VoxelMinerOptions& o) { o.near_m = 0.8; }, "near_m");  // above max depth 0.7
  rejects([](VoxelMinerOptions& o) { o.prob_hit = 1.0; }, "prob_hit");
  rejects([](VoxelMinerOptions& o) { o.prob_hit = 0.4; }, "prob_hit");
  rejects([](VoxelMinerOptions& o) { o.prob_miss = 0.0; }, "prob_miss");
  rejects([](VoxelMinerOptions& o) { o.prob_miss = 0.6; }, "prob_miss");
  rejects([](VoxelMinerOptions& o) { o.clamping_max = 0.4; }, "clamping");
  rejects([](VoxelMinerOptions& o) { o.min_shared = 0; }, "min_shared");
  rejects([](VoxelMinerOptions& o) { o.max_object_height_m = 0; }, "max_object_height_m");
  rejects([](VoxelMinerOptions& o) { o.max_object_depth_m = 0; }, "max_object_depth_m");
  rejects([](VoxelMinerOptions& o) { o.contact_margin_m = -0.01; }, "contact_margin_m");
  rejects([](VoxelMinerOptions& o) { o.height_agreement_power = -1; }, "height_agreement_power");
  rejects([](VoxelMinerOptions& o) { o.height_agreement_power = 17; }, "height_agreement_power");
  rejects([](VoxelMinerOptions& o) { o.position_agreement_sigma_m = -0.01; },
          "position_agreement_sigma_m");
  rejects([](VoxelMinerOptions& o) { o.position_agreement_sigma_m = 11; },
          "position_agreement_sigma_m");
  rejects([](VoxelMinerOptions& o) { o.position_agreement_sigma_m = std::nan(""); },
          "position_agreement_sigma_m");
  rejects([](VoxelMinerOptions& o) { o.label_mismatch_factor = 1.5; }, "label_mismatch_factor");
  rejects([](VoxelMinerOptions& o) { o.label_mismatch_factor = std::nan(""); },
          "label_mismatch_factor");
  rejects([](VoxelMinerOptions& o) { o.frame_exclusivity_power = -0.5; },
          "frame_exclusivity_power");
  rejects([](VoxelMinerOptions& o) { o.neighbourhood_agreement_power = 16.5; },
          "neighbourhood_agreement_power");
  rejects([](VoxelMinerOptions& o) { o.completion_weight = -0.1; }, "completion_weight");
  rejects([](VoxelMinerOptions& o) { o.completion_weight = 1.5; }, "completion_weight");
  rejects([](VoxelMinerOptions& o) { o.completion_weight = std::nan(""); }, "completion_weight");
  rejects([](VoxelMinerOptions& o) { o.track_support = 0; }, "track_support");
  rejects([](VoxelMinerOptions& o) { o.track_support = 1.01; }, "track_support");
  rejects([](VoxelMinerOptions& o) { o.tracker.min_iou = -1; }, "track_min_iou");
}

// carveMisses counts, for each pairable voxel, the frames that see it (depth bounds, the
// generous normalised-coordinate test, projection inside the image) with none of their boxes
// over it. Its buckets and whole-bucket culling must give exactly the counts of the plain loop
// over every frame and voxel.
std::vector<std::uint32_t> referenceMisses(const Episode& episode, const VoxelIncidences& table,
                                           const VoxelMinerOptions& o) {
  const Camera& camera = episode.camera();
  const double max_x =
      2.0 * std::max(camera.K(0, 2), camera.width_px - camera.K(0, 2)) / camera.K(0, 0);
  const double max_y =
      2.0 * std::max(camera.K(1, 2), camera.height_px - camera.K(1, 2)) / camera.K(1, 1);
  std::vector<std::uint32_t> misses(table.voxels.size(), 0);
  for (std::size_t f = 0; f < episode.frames().size(); ++f) {
    const Eigen::Isometry3d world_from_camera = episode.worldFromCamera(episode.frames()[f]);
    const Eigen::Isometry3d camera_from_world = world_from_camera.inverse();
    const Eigen::Vector3d eye = world_from_camera.translation();
    for (std::size_t v = 0; v < table.voxels.size(); ++v) {
      if (!table.pairable[v]) continue;
      const Eigen::Vector3d c = voxelCenter(table.voxel(v), o.voxel_size_m);
      const double d2 = (c - eye).head<2>().squaredNorm();
      if (d2 < o.near_m * o.near_m || d2 > o.max_depth_m * o.max_depth_m) continue;
      const Eigen::Vector3d p = camera_from_world * c;
      if (!(p.z() > 0.0) || std::abs(p.x()) > max_x * p.z() || std::abs(p.y()) > max_y * p.z()) {
        continue;
      }
      const auto pixel = camera.project(p);
      if (!pixel || !camera.contains(*pixel)) continue;
      bool seen = false;
      for (std::uint32_t r = table.start[v]; r < table.start[v + 1]; ++r) {
        seen = seen || table.frame_of[table.detection[r]] == f;
      }
      if (!seen) ++misses[v];
    }
  }
  return misses;
}

TEST(VoxelMiner, CarvingCountsEqualThePlainLoopOverFramesAndVoxels) {
  sim::SimulatorOptions sim_options = sim::SimulatorOptions::preset(sim::Preset::kTiny);
  for (const int home : {0, 1}) {
    const Episode episode = sim::simulateHome(sim_options, home).episode;
    for (const double voxel_size : {0.02, 0.05}) {
      VoxelMinerOptions o;
      o.voxel_size_m = voxel_size;
      o.carve = true;
      const VoxelIncidences table = enumerateIncidences(episode, o);
      const std::vector<std::uint32_t> misses = carveMisses(episode, table, o);
      EXPECT_EQ(misses, referenceMisses(episode, table, o)) << home << " " << voxel_size;
      EXPECT_GT(std::count_if(misses.begin(), misses.end(), [](std::uint32_t n) { return n > 0; }),
                0);
    }
  }
}

}  // namespace
}  // namespace voxmatch::mining
