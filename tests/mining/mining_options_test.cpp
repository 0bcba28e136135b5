#include "voxmatch/mining/mining_options.hpp"

#include "test_util.hpp"
#include "voxmatch/core/error.hpp"

namespace voxmatch::mining {
namespace {

using test::TempDir;

TEST(MiningOptions, ChoosesTheMinerAndValidatesOnlyItsOptions) {
  MiningOptions options;
  EXPECT_EQ(options.makeMiner()->name(), "polygon");
  options.voxel.voxel_size_m = -1.0;  // not the chosen miner's: ignored
  EXPECT_NO_THROW(options.validate());
  options.method = "voxel";
  EXPECT_THROW(options.validate(), OptionError);
  options.voxel.voxel_size_m = 0.05;
  EXPECT_EQ(options.makeMiner()->name(), "voxel");
  options.method = "lidar";
  EXPECT_THROW(options.validate(), OptionError);
}

TEST(MiningOptions, SharedKeysSetBothMinersAndSectionsOnlyTheirOwn) {
  TempDir dir;
  MiningOptions options;
  io::OptionTable table = miningOptionTable(options);
  test::writeText(dir / "c.yaml",
                  "method: voxel\nmax_depth_m: 1.5\npolygon:\n  min_iou: 0.2\n"
                  "voxel:\n  max_depth_m: 2\n  clamping_min: 0.2\n  track: true\n"
                  "  track_max_frame_gap: 5\n");
  table.readYaml(dir / "c.yaml");
  EXPECT_EQ(options.method, "voxel");
  EXPECT_EQ(options.polygon.max_depth_m, 1.5);
  EXPECT_EQ(options.voxel.max_depth_m, 2.0);
  EXPECT_EQ(options.polygon.min_iou, 0.2);
  EXPECT_EQ(options.voxel.clamping_min, 0.2);
  EXPECT_TRUE(options.voxel.track);
  EXPECT_EQ(options.voxel.tracker.max_frame_gap, 5);
  EXPECT_EQ(options.maxDepth(), 2.0);
  test::writeText(dir / "bad.yaml", "polygon:\n  voxel_size_m: 0.1\n");
  EXPECT_DATA_ERROR(table.readYaml(dir / "bad.yaml"), "bad.yaml:2",
                    "voxel_size_m: not an option of polygon (0.1)");
  test::writeText(dir / "bad.yaml", "method: octree\n");
  EXPECT_DATA_ERROR(table.readYaml(dir / "bad.yaml"), "bad.yaml:1",
                    "method: must be polygon or voxel (octree)");
}

TEST(MiningOptions, EveryOptionOfBothMinersIsInTheTable) {
  MiningOptions options;
  const io::OptionTable table = miningOptionTable(options);
  for (const char* key : {"method",
                          "max_depth_m",
                          "min_frame_gap",
                          "floor_z_m",
                          "floor_below_body",
                          "min_iou",
                          "circle_segments",
                          "voxel_size_m",
                          "near_m",
                          "floor_slab",
                          "max_object_height_m",
                          "floor_contact",
                          "max_object_depth_m",
                          "contact_margin_m",
                          "carve",
                          "prob_hit",
                          "prob_miss",
                          "occupancy_threshold",
                          "clamping_min",
                          "clamping_max",
                          "min_shared",
                          "height_agreement_power",
                          "position_agreement_sigma_m",
                          "label_mismatch_factor",
                          "frame_exclusivity_power",
                          "neighbourhood_agreement_power",
                          "completion_weight",
                          "min_score",
                          "track",
                          "track_min_iou",
                          "track_max_frame_gap",
                          "track_support"}) {
    EXPECT_NE(table.find(key), nullptr) << key;
  }
  EXPECT_EQ(table.entries().size(), 32u);
}

TEST(MiningOptions, TheManifestIsAConfigThatReproducesTheOptions) {
  TempDir dir;
  MiningOptions options;
  options.method = "voxel";
  options.voxel.max_depth_m = 30.0;
  options.voxel.voxel_size_m = 0.25;
  options.voxel.floor_contact = false;
  options.voxel.track = true;
  options.voxel.track_support = 0.8;
  options.voxel.tracker.min_iou = 1.0 / 3.0;
  const std::string text = miningManifest(options);
  EXPECT_THAT(text, ::testing::HasSubstr("method: voxel\nvoxel:\n  max_depth_m: 30\n"));
  EXPECT_THAT(text, ::testing::Not(::testing::HasSubstr("\n  min_iou:")));  // polygon's own
  test::writeText(dir / "run.yaml", text);
  const MiningOptions back = readMiningManifest(dir / "run.yaml");
  EXPECT_EQ(back.method, "voxel");
  EXPECT_EQ(back.maxDepth(), 30.0);
  EXPECT_EQ(back.voxel.voxel_size_m, 0.25);
  EXPECT_FALSE(back.voxel.floor_contact);
  EXPECT_TRUE(back.voxel.track);
  EXPECT_EQ(back.voxel.tracker.min_iou, 1.0 / 3.0);
  EXPECT_EQ(miningManifest(back), text);
}

TEST(MinerOptionSchemas, ValidateNamesTheFieldAndItsRange) {
  const auto message = [](const auto& options) {
    try {
      options.validate();
    } catch (const OptionError& e) {
      return std::string(e.what());
    }
    return std::string("valid");
  };
  VoxelMinerOptions voxel;
  EXPECT_EQ(message(voxel), "valid");
  voxel.prob_hit = 0.5;
  EXPECT_EQ(message(voxel), "option prob_hit: must be in (0.5, 1) (0.5)");
  voxel = {};
  voxel.near_m = voxel.max_depth_m;
  EXPECT_EQ(message(voxel), "option near_m: must be in [0, max_depth_m) (0.7)");
  voxel = {};
  voxel.clamping_max = 0.4;
  EXPECT_THAT(message(voxel), ::testing::HasSubstr("option clamping: needs clamping_min <"));
  voxel = {};
  voxel.tracker.max_frame_gap = 0;
  EXPECT_EQ(message(voxel), "option track_max_frame_gap: must be in [1, 1000] (0)");
  PolygonMinerOptions polygon;
  polygon.circle_segments = 4;
  EXPECT_EQ(message(polygon), "option circle_segments: must be in [8, 1024] (4)");
}

}  // namespace
}  // namespace voxmatch::mining
