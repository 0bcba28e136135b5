#include "option_flags.hpp"

#include "test_util.hpp"
#include "voxmatch/core/error.hpp"
#include "voxmatch/mining/mining_options.hpp"

namespace voxmatch::cli {
namespace {

// Parses `args` with the mining options' flags and applies them to fresh options.
mining::MiningOptions parse(std::vector<std::string> args) {
  CLI::App app("test");
  OptionFlags flags;
  mining::MiningOptions defaults;
  addOptionFlags(app, mining::miningOptionTable(defaults), flags);
  std::reverse(args.begin(), args.end());
  app.parse(args);
  mining::MiningOptions options;
  io::OptionTable table = mining::miningOptionTable(options);
  applyOptionFlags(flags, table);
  return options;
}

TEST(OptionFlags, EveryOptionHasAFlagAndBooleansHaveBothSenses) {
  const mining::MiningOptions o =
      parse({"--method", "voxel", "--max-depth", "1.25", "--no-slab", "--track", "--clamping-max",
             "0.9", "--track-max-frame-gap", "7"});
  EXPECT_EQ(o.method, "voxel");
  EXPECT_EQ(o.polygon.max_depth_m, 1.25);
  EXPECT_EQ(o.voxel.max_depth_m, 1.25);
  EXPECT_FALSE(o.voxel.floor_slab);
  EXPECT_TRUE(o.voxel.track);
  EXPECT_EQ(o.voxel.clamping_max, 0.9);
  EXPECT_EQ(o.voxel.tracker.max_frame_gap, 7);
  EXPECT_TRUE(parse({}).voxel.floor_slab);
}

TEST(OptionFlags, BadValuesNameTheFlag) {
  const auto message = [](std::vector<std::string> args) {
    try {
      (void)parse(std::move(args));
    } catch (const OptionError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(message({"--max-depth", "-1"}), "option --max-depth: must be in (0, 100] (-1)");
  EXPECT_EQ(message({"--method", "octree"}), "option --method: must be polygon or voxel (octree)");
  EXPECT_EQ(message({"--min-shared", "1.5"}), "option --min-shared: malformed integer (1.5)");
  EXPECT_EQ(message({"--track", "--no-track"}), "option --track/--no-track: choose one");
}

TEST(MemorySize, ReadsBinaryUnitsAndRefusesTheRest) {
  EXPECT_EQ(parseMemorySize("512M", "--max-memory"), 512.0 * 1024 * 1024);
  EXPECT_EQ(parseMemorySize("8G", "--max-memory"), 8.0 * 1024 * 1024 * 1024);
  EXPECT_EQ(parseMemorySize("1.5GiB", "--max-memory"), 1.5 * 1024 * 1024 * 1024);
  EXPECT_EQ(parseMemorySize("2TB", "--max-memory"), 2.0 * 1024 * 1024 * 1024 * 1024);
  EXPECT_EQ(parseMemorySize("2097152", "--max-memory"), 2097152.0);
  for (const char* bad : {"", "G", "12x", "-1G", "1e3G", "0.5M", "nanG", "1..2G", "8 G"}) {
    EXPECT_THROW((void)parseMemorySize(bad, "--max-memory"), OptionError) << bad;
  }
  EXPECT_GT(defaultMemoryBudget(), 0.0);
  // Not given, the flag is the default budget; given, its value.
  EXPECT_EQ(memoryBudget(""), defaultMemoryBudget());
  EXPECT_EQ(memoryBudget("8G"), 8.0 * 1024 * 1024 * 1024);
  EXPECT_THROW((void)memoryBudget("12x"), OptionError);
}

TEST(OptionFlags, HelpShowsDocUnitAndDefault) {
  CLI::App app("test");
  OptionFlags flags;
  mining::MiningOptions defaults;
  addOptionFlags(app, mining::miningOptionTable(defaults), flags, {"max_depth_m"});
  const std::string help = app.help();
  EXPECT_THAT(help, ::testing::HasSubstr("--max-depth"));
  EXPECT_THAT(help, ::testing::HasSubstr("m (default 0.7)"));
  EXPECT_THAT(help, ::testing::Not(::testing::HasSubstr("--voxel-size")));
}

}  // namespace
}  // namespace voxmatch::cli
