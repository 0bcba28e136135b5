#include "voxmatch/io/atomic_file.hpp"

#include "test_util.hpp"

namespace voxmatch::io {
namespace {

using test::TempDir;

std::size_t entries(const std::filesystem::path& folder) {
  return static_cast<std::size_t>(std::distance(std::filesystem::directory_iterator(folder),
                                                std::filesystem::directory_iterator()));
}

TEST(AtomicFile, WritesAndReplacesWithoutLeavingTemporaries) {
  TempDir dir;
  writeFileAtomically(dir / "out.txt", "first");
  writeFileAtomically(dir / "out.txt", "second");
  EXPECT_EQ(test::readText(dir / "out.txt"), "second");
  EXPECT_EQ(entries(dir.path()), 1u);
}

TEST(AtomicFile, MissingFolderIsAnError) {
  TempDir dir;
  EXPECT_DATA_ERROR(writeFileAtomically(dir / "no/such/out.txt", "x"), "out.txt",
                    "output folder does not exist");
}

TEST(AtomicFile, PathsOverlapWhenOneIsOrHoldsTheOther) {
  TempDir dir;
  std::filesystem::create_directories(dir / "data" / "home_0001");
  EXPECT_TRUE(pathsOverlap(dir / "data", dir / "data"));
  EXPECT_TRUE(pathsOverlap(dir / "data", dir / "data" / "home_0001"));
  EXPECT_TRUE(pathsOverlap(dir / "data" / "home_0001" / "new", dir / "data"));
  EXPECT_TRUE(pathsOverlap(dir / "data" / "home_0001" / "..", dir / "data/"));
  EXPECT_FALSE(pathsOverlap(dir / "data", dir / "data2"));  // a prefix of the name is not inside
  EXPECT_FALSE(pathsOverlap(dir / "data" / "home_0001", dir / "data" / "home_0002"));
  std::filesystem::create_directory_symlink(dir / "data" / "home_0001", dir / "alias");
  EXPECT_TRUE(pathsOverlap(dir / "alias" / "out", dir / "data"));
}

TEST(AtomicFile, AnOutputInsideAnInputIsRefused) {
  TempDir dir;
  std::filesystem::create_directories(dir / "data");
  try {
    requireOutputApart("--out", dir / "data" / "m", {{"the dataset", dir / "data"}});
    FAIL() << "accepted";
  } catch (const OptionError& e) {
    EXPECT_THAT(e.what(), ::testing::StartsWith("option --out: must not be, contain or lie inside "
                                                "the dataset"));
  }
  // Inputs that do not exist (a preset's name) or are not given are no obstacle.
  EXPECT_NO_THROW(requireOutputApart("--out", dir / "demo", {{"the dataset", "demo"}, {"x", ""}}));
  EXPECT_NO_THROW(requireOutputApart("--out", dir / "m", {{"the dataset", dir / "data"}}));
}

TEST(StagedFolder, CommitMovesIntoPlace) {
  TempDir dir;
  {
    StagedFolder staged(dir / "session", false);
    writeFileAtomically(staged.path() / "a.txt", "a");
    EXPECT_FALSE(std::filesystem::exists(dir / "session"));
    staged.commit();
  }
  EXPECT_EQ(test::readText(dir / "session" / "a.txt"), "a");
  EXPECT_EQ(entries(dir.path()), 1u);
}

TEST(StagedFolder, UncommittedFolderLeavesNothing) {
  TempDir dir;
  try {
    StagedFolder staged(dir / "session", false);
    writeFileAtomically(staged.path() / "a.txt", "a");
    throw std::runtime_error("failure half-way");
  } catch (const std::runtime_error&) {
  }
  EXPECT_EQ(entries(dir.path()), 0u);
}

TEST(StagedFolder, ExistingTargetNeedsReplace) {
  TempDir dir;
  std::filesystem::create_directories(dir / "session");
  test::writeText(dir / "session" / "old.txt", "old");
  EXPECT_DATA_ERROR(StagedFolder(dir / "session", false), "session", "already exists");
  {
    StagedFolder staged(dir / "session", true);
    writeFileAtomically(staged.path() / "new.txt", "new");
    staged.commit();
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "session" / "old.txt"));
  EXPECT_TRUE(std::filesystem::exists(dir / "session" / "new.txt"));
}

}  // namespace
}  // namespace voxmatch::io
