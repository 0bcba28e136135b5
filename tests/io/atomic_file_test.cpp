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
