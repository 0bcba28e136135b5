// voxmatch under an MPI launcher: `mpirun -np N voxmatch mine|evaluate|compare|calibrate` writes
// and prints what one process does, fails as one process fails, and commands that do not scale out
// refuse to start.

#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "test_util.hpp"
#include "voxmatch/dist/assignment.hpp"
#include "voxmatch/io/session.hpp"

namespace voxmatch {
namespace {

namespace fs = std::filesystem;
using test::TempDir;

using Result = test::CliResult;

// Runs `prefix voxmatch arguments`.
Result run(const std::string& prefix, const std::string& arguments, const TempDir& scratch) {
  return test::runVoxmatch(arguments, scratch, prefix);
}

// mpirun for a test: as root too, more ranks than cores allowed. Under the sanitizer run
// (scripts/sanitize.sh) Open MPI's own allocations, which it keeps past MPI_Finalize, are
// suppressed by library name (tests/sanitizers/lsan.supp); that needs whole stacks, so the
// launched processes unwind with the slow, exact unwinder.
std::string mpirun(int ranks) {
  std::string environment;
  if (const char* asan = std::getenv("ASAN_OPTIONS")) {
    environment = "ASAN_OPTIONS=" + std::string(asan) + ":fast_unwind_on_malloc=0 ";
  }
  return environment + "mpirun --allow-run-as-root --oversubscribe --bind-to none -np " +
         std::to_string(ranks) + " ";
}

bool haveMpirun() { return std::system("command -v mpirun >/dev/null 2>&1") == 0; }

// Every file under `a` and `b`, compared byte for byte.
void expectSameTree(const fs::path& a, const fs::path& b) {
  std::vector<fs::path> files_a, files_b;
  for (const auto& e : fs::recursive_directory_iterator(a)) {
    if (e.is_regular_file()) files_a.push_back(e.path().lexically_relative(a));
  }
  for (const auto& e : fs::recursive_directory_iterator(b)) {
    if (e.is_regular_file()) files_b.push_back(e.path().lexically_relative(b));
  }
  std::sort(files_a.begin(), files_a.end());
  std::sort(files_b.begin(), files_b.end());
  ASSERT_EQ(files_a, files_b);
  for (const fs::path& f : files_a) {
    EXPECT_EQ(test::readText(a / f), test::readText(b / f)) << f;
  }
}

class MpiCli : public ::testing::Test {
 protected:
  void SetUp() override {
#ifndef VOXMATCH_HAVE_MPI
    GTEST_SKIP() << "voxmatch built without MPI (-DVOXMATCH_MPI=OFF or no libopenmpi-dev)";
#endif
    if (!haveMpirun()) GTEST_SKIP() << "mpirun not found (Debian: openmpi-bin)";
    // Homes of different sizes, so that the assignment has something to balance.
    ASSERT_EQ(run("", "simulate --preset tiny --homes 5 --seed 3 --out " + data().string(), dir_)
                  .exit_code,
              0);
  }
  fs::path data() const { return dir_ / "data"; }
  TempDir dir_;
};

TEST_F(MpiCli, MineOnTwoRanksWritesTheBytesOfOneProcess) {
  for (const std::string method : {"polygon", "voxel"}) {
    const std::string common = "mine " + data().string() + " --method " + method + " --threads 1";
    const Result plain = run("", common + " --out " + (dir_ / ("plain_" + method)).string(), dir_);
    ASSERT_EQ(plain.exit_code, 0) << plain.err;
    // Polygon matching on 1, 2 and 3 ranks; the voxel miner, whose ranks write maps, on 2.
    const std::vector<int> rank_counts =
        method == "polygon" ? std::vector<int>{1, 2, 3} : std::vector<int>{2};
    for (const int ranks : rank_counts) {
      const fs::path out = dir_ / (method + "_np" + std::to_string(ranks));
      const Result r = run(mpirun(ranks), common + " --out " + out.string(), dir_);
      ASSERT_EQ(r.exit_code, 0) << r.err;
      // Rank 0 alone prints the summary.
      EXPECT_THAT(r.out, ::testing::HasSubstr("mined 5 episodes with " + method));
      EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'),
                std::count(plain.out.begin(), plain.out.end(), '\n'));
      expectSameTree(dir_ / ("plain_" + method), out);
    }
  }
  // The voxel runs wrote maps, from whichever rank mined each home.
  EXPECT_TRUE(fs::exists(dir_ / "voxel_np2" / "maps" / "home_0005" / "map.bt"));
}

TEST_F(MpiCli, AManifestOnTwoRanksIsTheSameDatasetAsOneProcess) {
  test::writeText(dir_ / "day.txt", "# two homes of the day\n" + (data() / "home_0004").string() +
                                        "\ndata/home_0002\n");
  const Result plain =
      run("", "mine " + (dir_ / "day.txt").string() + " --out " + (dir_ / "p").string(), dir_);
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  EXPECT_THAT(plain.out, ::testing::HasSubstr("mined 2 episodes"));
  // In the manifest's order, not the names'.
  EXPECT_EQ(
      test::readText(dir_ / "p" / "groups.csv").rfind("episode,detection,group\nhome_0004,", 0),
      0u);
  const Result r = run(
      mpirun(2), "mine " + (dir_ / "day.txt").string() + " --out " + (dir_ / "m").string(), dir_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  expectSameTree(dir_ / "p", dir_ / "m");
}

TEST_F(MpiCli, ABadSessionOnAnotherRankFailsTheRunWithItsErrorAndNoOutput) {
  // Break a session that the assignment gives to rank 1, and a later one of rank 0: the error
  // is the one a single process meets first.
  const std::vector<fs::path> sessions = io::listSessions(data());
  std::vector<double> costs;
  for (const auto& s : sessions) costs.push_back(dist::sessionCost(s));
  const std::vector<int> owner = dist::balancedAssignment(costs, 2);
  std::size_t on_rank1 = sessions.size();
  for (std::size_t i = 0; i < sessions.size() && on_rank1 == sessions.size(); ++i) {
    if (owner[i] == 1) on_rank1 = i;
  }
  ASSERT_LT(on_rank1, sessions.size());
  std::string text = test::readText(sessions[on_rank1] / "detections.csv");
  const auto second_line = text.find('\n', text.find('\n') + 1);
  text.insert(second_line + 1, "1,2,broken\n");
  test::writeText(sessions[on_rank1] / "detections.csv", text);
  for (std::size_t i = on_rank1 + 1; i < sessions.size(); ++i) {
    if (owner[i] == 0) test::writeText(sessions[i] / "trajectory.txt", "not a trajectory\n");
  }
  const Result plain = run("", "mine " + data().string() + " --out " + (dir_ / "p").string(), dir_);
  ASSERT_EQ(plain.exit_code, 1);
  const Result r =
      run(mpirun(2), "mine " + data().string() + " --out " + (dir_ / "m").string(), dir_);
  EXPECT_NE(r.exit_code, 0);
  const std::string first_line = plain.err.substr(0, plain.err.find('\n') + 1);
  EXPECT_THAT(first_line, ::testing::HasSubstr("detections.csv:3"));
  EXPECT_THAT(r.err, ::testing::HasSubstr(first_line));
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_FALSE(fs::exists(dir_ / "m"));
  for (const auto& e : fs::directory_iterator(dir_.path())) {
    EXPECT_EQ(e.path().filename().string().find("m.tmp"), std::string::npos) << e.path();
  }
  // compare reads the same sessions first, with the same error.
  const Result c =
      run(mpirun(2), "compare " + data().string() + " --out " + (dir_ / "c").string(), dir_);
  EXPECT_NE(c.exit_code, 0);
  EXPECT_THAT(c.err, ::testing::HasSubstr(first_line));
  EXPECT_TRUE(c.out.empty()) << c.out;
  EXPECT_FALSE(fs::exists(dir_ / "c"));
}

TEST_F(MpiCli, EvaluateOnSeveralRanksPrintsWhatOneProcessPrints) {
  for (const std::string method : {"polygon", "voxel"}) {
    ASSERT_EQ(run("",
                  "mine " + data().string() + " --no-maps --method " + method + " --out " +
                      (dir_ / method).string(),
                  dir_)
                  .exit_code,
              0);
  }
  const std::string pairs = " --pairs " + (dir_ / "voxel" / "pairs.csv").string() + " --pairs " +
                            (dir_ / "polygon" / "pairs.csv").string();
  for (const std::string format : {"", " --json --explain", " --csv", " --explain"}) {
    const Result plain = run("", "evaluate " + data().string() + pairs + format, dir_);
    ASSERT_EQ(plain.exit_code, 0) << plain.err;
    const std::vector<int> rank_counts =
        format == " --json --explain" ? std::vector<int>{2, 3} : std::vector<int>{2};
    for (const int ranks : rank_counts) {
      const Result r = run(mpirun(ranks), "evaluate " + data().string() + pairs + format, dir_);
      ASSERT_EQ(r.exit_code, 0) << r.err;
      EXPECT_EQ(r.out, plain.out) << format << " on " << ranks << " ranks";
    }
  }
  // One file, the text table.
  const std::string one =
      "evaluate " + data().string() + " --pairs " + (dir_ / "voxel" / "pairs.csv").string();
  EXPECT_EQ(run(mpirun(2), one, dir_).out, run("", one, dir_).out);
}

TEST_F(MpiCli, EvaluateFailsAtTheLineOneProcessFailsAt) {
  ASSERT_EQ(run("",
                "mine " + data().string() + " --method voxel --no-maps --out " +
                    (dir_ / "mined").string(),
                dir_)
                .exit_code,
            0);
  // A pair of the last home names a detection it does not have; a later row of another home
  // is malformed. One process reports the first; so must two ranks, whichever reads which.
  std::string text = test::readText(dir_ / "mined" / "pairs.csv");
  text += "home_0005,999999,999998,0,1,0.5,voxel,1\nhome_0001,x,1,0,1,0.5,voxel,1\n";
  test::writeText(dir_ / "bad.csv", text);
  const std::string command =
      "evaluate " + data().string() + " --pairs " + (dir_ / "bad.csv").string();
  const Result plain = run("", command, dir_);
  ASSERT_EQ(plain.exit_code, 1);
  EXPECT_THAT(plain.err, ::testing::HasSubstr("anchor: unknown detection in episode home_0005"));
  for (const int ranks : {2, 3}) {
    const Result r = run(mpirun(ranks), command, dir_);
    EXPECT_NE(r.exit_code, 0);
    EXPECT_THAT(r.err, ::testing::HasSubstr(plain.err)) << ranks << " ranks";
    EXPECT_TRUE(r.out.empty());
  }
  // A session without ground truth, on whichever rank.
  const std::string detections = test::readText(data() / "home_0002" / "detections.csv");
  const std::size_t row_start = detections.find('\n') + 1;
  const std::string row =
      detections.substr(row_start, detections.find('\n', row_start) - row_start);
  test::writeText(data() / "home_0002" / "detections.csv",
                  "detection_id,frame_id,x_min,y_min,x_max,y_max,score,label\n" +
                      row.substr(0, row.rfind(',')) + "\n");
  const std::string truthless =
      "evaluate " + data().string() + " --pairs " + (dir_ / "mined" / "pairs.csv").string();
  const Result plain_truth = run("", truthless, dir_);
  ASSERT_EQ(plain_truth.exit_code, 1);
  const Result r = run(mpirun(2), truthless, dir_);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.err, ::testing::HasSubstr(plain_truth.err));
}

// comparison.csv without the columns that measure the run (time, memory, rate).
std::string withoutMeasurements(const std::string& csv) {
  std::istringstream in(csv);
  std::string out;
  std::vector<bool> keep;
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> fields;
    std::stringstream row(line);
    for (std::string field; std::getline(row, field, ',');) fields.push_back(field);
    if (keep.empty()) {
      for (const auto& name : fields) {
        keep.push_back(name != "seconds" && name != "peak_rss_mib" && name != "detections_per_s");
      }
    }
    for (std::size_t k = 0; k < fields.size(); ++k) {
      if (k >= keep.size() || keep[k]) out += fields[k] + ",";
    }
    out += "\n";
  }
  return out;
}

// Every run's mined files (not its log, which gives its time) and the study without its
// measurements.
void expectSameStudy(const fs::path& a, const fs::path& b) {
  for (const auto& run : fs::directory_iterator(a / "runs")) {
    if (!run.is_directory()) continue;
    expectSameTree(run.path(), b / "runs" / run.path().filename());
  }
  EXPECT_EQ(withoutMeasurements(test::readText(a / "comparison.csv")),
            withoutMeasurements(test::readText(b / "comparison.csv")));
}

TEST_F(MpiCli, CompareOnTwoRanksWritesTheStudyOfOneProcess) {
  const std::string common =
      "compare " + data().string() + " --methods polygon,voxel --max-depths 0.5,0.7 --threads 1";
  const Result plain = run("", common + " --out " + (dir_ / "plain").string(), dir_);
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  const Result r = run(mpirun(2), common + " --out " + (dir_ / "np2").string(), dir_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'),
            std::count(plain.out.begin(), plain.out.end(), '\n'));
  expectSameStudy(dir_ / "plain", dir_ / "np2");
  // A preset, simulated by rank 0 into the output that both ranks see.
  const std::string preset = "compare tiny --homes 2 --seed 5 --methods voxel --threads 1";
  const Result plain_preset = run("", preset + " --out " + (dir_ / "plain_tiny").string(), dir_);
  ASSERT_EQ(plain_preset.exit_code, 0) << plain_preset.err;
  const Result r_preset = run(mpirun(2), preset + " --out " + (dir_ / "np2_tiny").string(), dir_);
  ASSERT_EQ(r_preset.exit_code, 0) << r_preset.err;
  expectSameStudy(dir_ / "plain_tiny", dir_ / "np2_tiny");
  expectSameTree(dir_ / "plain_tiny" / "data" / "tiny", dir_ / "np2_tiny" / "data" / "tiny");
}

TEST_F(MpiCli, CalibrateOnTwoRanksReportsWhatOneProcessReports) {
  const std::string command = "calibrate " + data().string() + " --check --rounds 2 --json";
  const Result plain = run("", command + " --out " + (dir_ / "plain.yaml").string(), dir_);
  ASSERT_TRUE(plain.exit_code == 0 || plain.exit_code == 3 || plain.exit_code == 4) << plain.err;
  const Result r = run(mpirun(2), command + " --out " + (dir_ / "mpi.yaml").string(), dir_);
  EXPECT_EQ(r.exit_code, plain.exit_code) << r.err;
  // The report names its --out file: the same apart from that name.
  std::string out = r.out;
  for (auto at = out.find("mpi.yaml"); at != std::string::npos; at = out.find("mpi.yaml", at)) {
    out.replace(at, 8, "plain.yaml");
  }
  EXPECT_EQ(out, plain.out);
  if (fs::exists(dir_ / "plain.yaml")) {
    EXPECT_EQ(test::readText(dir_ / "mpi.yaml"), test::readText(dir_ / "plain.yaml"));
  }
}

TEST_F(MpiCli, CalibratePerRobotOnTwoRanksReportsWhatOneProcessReports) {
  // Three robots of one or two homes, shared between the ranks whole.
  const std::vector<fs::path> homes = io::listSessions(data());
  std::string manifest;
  for (std::size_t i = 0; i < homes.size(); ++i) {
    const fs::path robot = dir_ / "fleet" / ("robot_" + std::to_string(i / 2));
    fs::create_directories(robot);
    fs::copy(homes[i], robot / homes[i].filename(), fs::copy_options::recursive);
    manifest += (robot / homes[i].filename()).string() + "\n";
  }
  test::writeText(dir_ / "day.txt", manifest);
  const std::string command =
      "calibrate " + (dir_ / "day.txt").string() + " --per-robot --check --rounds 1";
  for (const std::string format : {"", " --json"}) {
    const Result plain = run("", command + format + " --out " + (dir_ / "plain").string(), dir_);
    ASSERT_TRUE(plain.exit_code == 0 || plain.exit_code == 3 || plain.exit_code == 4) << plain.err;
    EXPECT_THAT(plain.out, ::testing::HasSubstr("robot_2"));
    const Result r = run(mpirun(2), command + format + " --out " + (dir_ / "mpi").string(), dir_);
    EXPECT_EQ(r.exit_code, plain.exit_code) << r.err;
    // The reports name their --out files: the same apart from that folder's name.
    std::string out = r.out;
    for (auto at = out.find("/mpi/"); at != std::string::npos; at = out.find("/mpi/", at)) {
      out.replace(at, 5, "/plain/");
    }
    EXPECT_EQ(out, plain.out) << format;
    expectSameTree(dir_ / "plain", dir_ / "mpi");
    fs::remove_all(dir_ / "plain");
    fs::remove_all(dir_ / "mpi");
  }
}

TEST_F(MpiCli, BadOptionsAndCommandsThatDoNotScaleOutGiveOneLine) {
  Result r = run(mpirun(2), "mine " + data().string() + " --out x --max-depth -1", dir_);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, ::testing::HasSubstr("error: option --max-depth"));
  // Only rank 0 speaks.
  const std::string line = "must be in (0, 100]";
  EXPECT_EQ(r.err.find(line), r.err.rfind(line));
  r = run(mpirun(2), "simulate --preset tiny --out " + (dir_ / "s").string(), dir_);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, ::testing::HasSubstr("simulate runs in one process"));
  EXPECT_FALSE(fs::exists(dir_ / "s"));
  r = run(mpirun(2), "mine " + data().string() + " --out " + data().string(), dir_);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, ::testing::HasSubstr("--out"));
  // srun without an MPI plugin starts independent copies: each refuses rather than mine it all.
  r = run("SLURM_STEP_NUM_TASKS=4 SLURM_PROCID=0 ",
          "mine " + data().string() + " --out " + (dir_ / "srun").string(), dir_);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.err, ::testing::HasSubstr("started by srun with 4 tasks but without MPI"));
  EXPECT_FALSE(fs::exists(dir_ / "srun"));
}

}  // namespace
}  // namespace voxmatch
