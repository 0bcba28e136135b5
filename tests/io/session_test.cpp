#include "voxmatch/io/session.hpp"

#include "test_util.hpp"
#include "voxmatch/core/error.hpp"

namespace voxmatch::io {
namespace {

using test::replaced;

using test::SessionFiles;
using test::TempDir;

class Session : public ::testing::Test {
 protected:
  std::filesystem::path write(const SessionFiles& files, const std::string& name = "ep") {
    writeSessionFiles(dir_ / name, files);
    return dir_ / name;
  }
  /// Breaks one file of a valid session and expects the reader's error.
  void expectError(const SessionFiles& files, const std::string& where, const std::string& what,
                   const ReadOptions& options = {}) {
    const auto folder = write(files);
    EXPECT_DATA_ERROR((void)readSession(folder, options), where, what);
  }
  SessionFiles good_ = test::validSessionFiles();
  TempDir dir_;
};

TEST_F(Session, ReadsAValidSessionWithInterpolatedPoses) {
  const Episode e = readSession(write(good_));
  EXPECT_EQ(e.id(), "ep");
  ASSERT_EQ(e.frames().size(), 5u);
  EXPECT_EQ(e.detections().size(), 6u);
  EXPECT_TRUE(e.hasGroundTruth());
  EXPECT_EQ(e.frames()[1].image, std::filesystem::path("images/000001.png"));
  // t = 0.25 lies halfway between the poses at 0 and 0.5 s.
  EXPECT_NEAR((e.frames()[1].world_from_body.translation() - Eigen::Vector3d(0.25, 0, 0)).norm(),
              0.0, 1e-12);
  const Detection& d = e.detections()[4];
  EXPECT_EQ(d.frame_id, FrameId(3));
  EXPECT_EQ(d.box_px, (Box{10, 10, 30, 40}));
  EXPECT_EQ(d.label, "cable");
  EXPECT_EQ(d.object_id, kFalsePositiveObject);
}

TEST_F(Session, WriteThenReadIsTheSameEpisode) {
  const auto folder = write(good_);
  const Episode e = readSession(folder);
  writeSession(dir_ / "copy", e,
               Trajectory({0.0, 1.0},
                          {e.frames().front().world_from_body, e.frames().back().world_from_body}));
  const Episode back = readSession(dir_ / "copy");
  EXPECT_EQ(formatDetectionsCsv(back), formatDetectionsCsv(e));
  EXPECT_EQ(formatFramesCsv(back), formatFramesCsv(e));
  EXPECT_DATA_ERROR(writeSession(dir_ / "copy", e, Trajectory()), "copy", "already exists");
}

TEST_F(Session, DetectionsWithoutGroundTruthColumn) {
  SessionFiles f = good_;
  f.detections_csv =
      "detection_id,frame_id,x_min,y_min,x_max,y_max,score,label\n"
      "0,0,100,200,150,260,0.9,sock\n";
  const Episode e = readSession(write(f));
  EXPECT_FALSE(e.hasGroundTruth());
  EXPECT_EQ(formatDetectionsCsv(e).find("object_id"), std::string::npos);
}

TEST_F(Session, MissingFile) {
  const auto folder = write(good_);
  std::filesystem::remove(folder / "detections.csv");
  EXPECT_DATA_ERROR((void)readSession(folder), "detections.csv", "file not found");
  std::filesystem::remove(folder / "frames.csv");
  EXPECT_DATA_ERROR((void)readSession(folder), "frames.csv", "file not found");
  EXPECT_DATA_ERROR((void)readSession(dir_ / "absent"), "absent", "session folder not found");
}

TEST_F(Session, MissingColumn) {
  SessionFiles f = good_;
  f.detections_csv = replaced(f.detections_csv, ",score,", ",confidence,");
  expectError(f, "detections.csv:1", "missing column (score)");
  f = good_;
  f.frames_csv = replaced(f.frames_csv, "timestamp", "time");
  expectError(f, "frames.csv:1", "missing column (timestamp)");
}

TEST_F(Session, MalformedNumber) {
  SessionFiles f = good_;
  f.detections_csv = replaced(f.detections_csv, "1,1,110,", "1,1,11O,");
  expectError(f, "detections.csv:3", "x_min: malformed number (11O)");
  f = good_;
  f.frames_csv = replaced(f.frames_csv, "2,0.5,", "2,0.5s,");
  expectError(f, "frames.csv:4", "timestamp: malformed number (0.5s)");
}

TEST_F(Session, NanAndInfinity) {
  SessionFiles f = good_;
  f.detections_csv = replaced(f.detections_csv, "0.7,shoe", "nan,shoe");
  expectError(f, "detections.csv:4", "score: not finite (nan)");
  f = good_;
  f.detections_csv = replaced(f.detections_csv, "460,380", "inf,380");
  expectError(f, "detections.csv:4", "x_max: not finite (inf)");
  f = good_;
  f.trajectory_txt = replaced(f.trajectory_txt, "0.5 0.5 0 0", "0.5 NaN 0 0");
  expectError(f, "trajectory.txt:3", "tx: not finite (NaN)");
}

TEST_F(Session, QuaternionFarFromUnitLength) {
  SessionFiles f = good_;
  f.trajectory_txt = replaced(f.trajectory_txt, "0.5 0.5 0 0 0 0 0 1", "0.5 0.5 0 0 0 0 0 2");
  expectError(f, "trajectory.txt:3", "quaternion far from unit length (norm 2)");
}

TEST_F(Session, UnknownFrameId) {
  SessionFiles f = good_;
  f.detections_csv = replaced(f.detections_csv, "3,2,420", "3,9,420");
  expectError(f, "detections.csv:5", "unknown frame_id (not in frames.csv) (9)");
}

TEST_F(Session, DuplicateIds) {
  SessionFiles f = good_;
  f.detections_csv = replaced(f.detections_csv, "5,4,200", "2,4,200");
  expectError(f, "detections.csv:7", "duplicate detection_id (2)");
  f = good_;
  f.frames_csv = replaced(f.frames_csv, "3,0.75", "1,0.75");
  expectError(f, "frames.csv:5", "duplicate frame_id (1)");
}

TEST_F(Session, ImpossibleBoxes) {
  SessionFiles f = good_;
  f.detections_csv = replaced(f.detections_csv, "0,0,100,200,150,260", "0,0,150,200,100,260");
  expectError(f, "detections.csv:2", "box has x_max <= x_min (150 200 100 260)");
  f = good_;
  f.detections_csv = replaced(f.detections_csv, "0,0,100,200,150,260", "0,0,100,200,100,260");
  expectError(f, "detections.csv:2", "box has x_max <= x_min");
  f = good_;
  f.detections_csv = replaced(f.detections_csv, "0,0,100,200,150,260", "0,0,100,260,150,260");
  expectError(f, "detections.csv:2", "box has y_max <= y_min");
}

TEST_F(Session, BoxFarOutsideTheImage) {
  SessionFiles f = good_;
  f.detections_csv = replaced(f.detections_csv, "0,0,100,200,150,260", "0,0,700,200,750,260");
  expectError(f, "detections.csv:2", "box far outside the 640x480 image (700 200 750 260)");
  f = good_;
  f.detections_csv = replaced(f.detections_csv, "0,0,100,200,150,260", "0,0,-900,200,50,260");
  expectError(f, "detections.csv:2", "box far outside");
  // Slightly past the border (a detector that does not clip) is accepted.
  f = good_;
  f.detections_csv = replaced(f.detections_csv, "0,0,100,200,150,260", "0,0,-20,200,50,490");
  EXPECT_NO_THROW((void)readSession(write(f)));
}

TEST_F(Session, ScoreAndObjectIdRanges) {
  SessionFiles f = good_;
  f.detections_csv = replaced(f.detections_csv, "0.9,sock", "1.5,sock");
  expectError(f, "detections.csv:2", "score outside [0, 1] (1.5)");
  f = good_;
  f.detections_csv = replaced(f.detections_csv, "0.9,sock,3", "0.9,sock,-7");
  expectError(f, "detections.csv:2", "object_id must be >= 0, or -1 for a false positive (-7)");
  f = good_;
  f.detections_csv = replaced(f.detections_csv, "0.9,sock,3", "0.9,sock,");
  expectError(f, "detections.csv:2", "object_id: malformed integer");
  f = good_;
  f.detections_csv = replaced(f.detections_csv, "0.9,sock,3", "0.9,,3");
  expectError(f, "detections.csv:2", "empty label");
}

TEST_F(Session, TimestampsOutOfOrder) {
  SessionFiles f = good_;
  f.frames_csv = replaced(f.frames_csv, "3,0.75", "3,0.4");
  expectError(f, "frames.csv:5", "timestamp out of order (not after the previous frame's) (0.4)");
  f = good_;
  f.trajectory_txt = replaced(f.trajectory_txt, "1.0 1.0 0 0", "0.25 1.0 0 0");
  expectError(f, "trajectory.txt:4", "timestamp not after the previous one (0.25)");
}

TEST_F(Session, FrameOutsideTheTrajectorySpan) {
  SessionFiles f = good_;
  f.frames_csv += "5,1.5,images/000005.png\n";
  f.detections_csv += "6,5,50,50,90,90,0.5,toy,8\n";
  expectError(f, "frames.csv:7", "frame outside the trajectory's time span [0, 1] (1.5)");

  ReadOptions drop;
  drop.drop_frames_outside_trajectory = true;
  SessionReport report;
  const Episode e = readSession(write(f), drop, &report);
  EXPECT_EQ(e.frames().size(), 5u);
  EXPECT_EQ(e.detections().size(), 6u);
  EXPECT_EQ(report.dropped_frames, 1u);
  EXPECT_EQ(report.dropped_detections, 1u);
  EXPECT_EQ(report.episode, "ep");
}

TEST_F(Session, InvalidCameraMatrix) {
  SessionFiles f = good_;
  f.camera_yaml = replaced(f.camera_yaml, "[320, 0, 320, 0, 320, 240, 0, 0, 1]",
                           "[320, 0, 320, 0, 320, 240, 0, 0, 0]");
  expectError(f, "camera.yaml:", "invalid camera (camera_matrix is not of the form");
}

TEST_F(Session, NoFrames) {
  SessionFiles f = good_;
  f.frames_csv = "frame_id,timestamp\n";
  expectError(f, "frames.csv", "no frames");
}

TEST_F(Session, BothDetectionFormatsIsAnError) {
  const auto folder = write(good_);
  test::writeText(folder / "detections.json", "{}");
  EXPECT_DATA_ERROR((void)readSession(folder), "ep", "both detections.csv and detections.json");
}

TEST_F(Session, BadOptionsAreRejected) {
  ReadOptions options;
  options.max_box_outside_fraction = -1;
  EXPECT_THROW(options.validate(), OptionError);
  EXPECT_THROW((void)readSession(write(good_), options), OptionError);
}

TEST_F(Session, DatasetIsASessionOrAFolderOfSessions) {
  write(good_, "b_second");
  write(good_, "a_first");
  std::filesystem::create_directories(dir_ / "not_a_session");
  test::writeText(dir_ / "README.txt", "notes");
  std::vector<SessionReport> reports;
  const auto episodes = readDataset(dir_.path(), {}, &reports);
  ASSERT_EQ(episodes.size(), 2u);
  EXPECT_EQ(episodes[0].id(), "a_first");
  EXPECT_EQ(episodes[1].id(), "b_second");
  EXPECT_EQ(reports.size(), 2u);
  EXPECT_EQ(readDataset(dir_ / "a_first").size(), 1u);
  EXPECT_EQ(readDataset((dir_ / "a_first").string() + "/").front().id(), "a_first");
}

TEST_F(Session, EmptyDatasetIsAnError) {
  EXPECT_DATA_ERROR((void)readDataset(dir_.path()), dir_.path().string(), "empty dataset");
  EXPECT_DATA_ERROR((void)readDataset(dir_ / "none"), "none", "dataset not found");
  // A file is a manifest: its lines must name session folders.
  test::writeText(dir_ / "file.txt", "x");
  EXPECT_DATA_ERROR((void)readDataset(dir_ / "file.txt"), "file.txt:1", "session folder not found");
  test::writeText(dir_ / "comments.txt", "# nothing listed\n\n");
  EXPECT_DATA_ERROR((void)readDataset(dir_ / "comments.txt"), "comments.txt",
                    "empty dataset manifest");
}

TEST_F(Session, AManifestListsSessionFoldersInItsOrder) {
  write(good_, "b_second");
  write(good_, "a_first");
  std::filesystem::create_directories(dir_ / "other");
  writeSessionFiles(dir_ / "other" / "c_third", good_);
  // Relative to the manifest's folder, absolute, with blanks, comments and a trailing slash.
  test::writeText(dir_ / "day.txt", "# robot 7, 2026-12-18\nb_second\n\n  " +
                                        (dir_ / "other" / "c_third").string() + "/ \na_first\n");
  const std::vector<std::filesystem::path> sessions = listSessions(dir_ / "day.txt");
  ASSERT_EQ(sessions.size(), 3u);
  EXPECT_EQ(sessions[0], (dir_ / "b_second").lexically_normal());
  EXPECT_EQ(sessions[1].filename(), "c_third");
  const auto episodes = readDataset(dir_ / "day.txt");
  ASSERT_EQ(episodes.size(), 3u);
  EXPECT_EQ(episodes[0].id(), "b_second");
  EXPECT_EQ(episodes[1].id(), "c_third");
  EXPECT_EQ(episodes[2].id(), "a_first");
  // Each line is checked: a folder that is not a session, and a second episode of one name.
  test::writeText(dir_ / "not.txt", "a_first\nother\n");
  EXPECT_DATA_ERROR((void)listSessions(dir_ / "not.txt"), "not.txt:2", "not a session folder");
  writeSessionFiles(dir_ / "other" / "a_first", good_);
  test::writeText(dir_ / "twice.txt", "a_first\n\nother/a_first\n");
  EXPECT_DATA_ERROR((void)listSessions(dir_ / "twice.txt"), "twice.txt:3",
                    "a second session named a_first");
}

TEST_F(Session, SessionsAreGroupedByTheFolderThatHoldsThem) {
  for (const char* robot : {"robot_a", "robot_b"}) {
    for (const char* session : {"s1", "s2"}) {
      writeSessionFiles(dir_ / robot / (std::string(robot) + "_" + session), good_);
    }
  }
  const auto a = dir_ / "robot_a";
  const auto b = dir_ / "robot_b";
  // In the order given: robot_b's first session comes first, so robot_b is the first robot.
  const std::vector<std::filesystem::path> sessions = {b / "robot_b_s2", a / "robot_a_s1",
                                                       b / "robot_b_s1", a / "robot_a_s2"};
  const std::vector<RobotSessions> robots = groupByRobot(sessions, dir_ / "day.txt");
  ASSERT_EQ(robots.size(), 2u);
  EXPECT_EQ(robots[0].name, "robot_b");
  EXPECT_EQ(robots[0].sessions,
            (std::vector<std::filesystem::path>{b / "robot_b_s2", b / "robot_b_s1"}));
  EXPECT_EQ(robots[1].name, "robot_a");
  EXPECT_EQ(robots[1].sessions.size(), 2u);
  // A path spelt differently is the same robot; one session folder is a robot of one session.
  EXPECT_EQ(groupByRobot(std::vector<std::filesystem::path>{a / "robot_a_s1",
                                                            a / ".." / "robot_a" / "robot_a_s2"},
                         dir_.path())
                .size(),
            1u);
  // Two folders of one name cannot both be robots: their outputs would collide.
  writeSessionFiles(dir_ / "other" / "robot_a" / "x", good_);
  EXPECT_DATA_ERROR(
      (void)groupByRobot(
          std::vector<std::filesystem::path>{a / "robot_a_s1", dir_ / "other" / "robot_a" / "x"},
          dir_ / "day.txt"),
      "day.txt", "two robots named robot_a");
  // readSessions reads the list in its order, as readDataset reads a manifest.
  const std::vector<Episode> episodes = readSessions(robots[0].sessions);
  ASSERT_EQ(episodes.size(), 2u);
  EXPECT_EQ(episodes[0].id(), "robot_b_s2");
  EXPECT_EQ(episodes[1].id(), "robot_b_s1");
}

TEST_F(Session, ADatasetFailsOnItsFirstBadSession) {
  write(good_, "a_good");
  SessionFiles bad = good_;
  bad.detections_csv = replaced(bad.detections_csv, "3,2,420", "3,9,420");
  write(bad, "b_bad");
  EXPECT_DATA_ERROR((void)readDataset(dir_.path()), "b_bad/detections.csv:5", "unknown frame_id");
}

TEST_F(Session, ParallelReadingGivesTheSameEpisodesAndTheFirstErrorInOrder) {
  // (Names spelt out: "s" + std::to_string(i) trips GCC 12's false -Wrestrict.)
  for (const char* name : {"s0", "s1", "s2", "s3", "s4", "s5", "s6", "s7", "s8"}) {
    write(good_, name);
  }
  const auto serial = [&] {
    ReadOptions one;
    one.threads = 1;
    return readDataset(dir_.path(), one);
  }();
  ReadOptions many;
  many.threads = 4;
  const auto parallel = readDataset(dir_.path(), many);
  ASSERT_EQ(parallel.size(), serial.size());
  for (std::size_t i = 0; i < serial.size(); ++i) {
    EXPECT_EQ(parallel[i].id(), serial[i].id());
    EXPECT_EQ(parallel[i].detections().size(), serial[i].detections().size());
  }
  // Two bad sessions: whichever a worker meets first, the one reported is first by name.
  SessionFiles bad = good_;
  bad.detections_csv = replaced(bad.detections_csv, "3,2,420", "3,9,420");
  write(bad, "s3");
  SessionFiles worse = good_;
  worse.frames_csv = "frame_id,timestamp\n";
  write(worse, "s7");
  for (int run = 0; run < 5; ++run) {
    EXPECT_DATA_ERROR((void)readDataset(dir_.path(), many), "s3/detections.csv:5",
                      "unknown frame_id");
  }
}

}  // namespace
}  // namespace voxmatch::io
