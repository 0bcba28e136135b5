// End-to-end tests of the voxmatch binary: exit codes, one-line errors, no partial output.

#include <sys/stat.h>
#include <sys/wait.h>

#include <octomap/OcTree.h>
#include <cstdlib>
#include <nlohmann/json.hpp>

#include <cmath>
#include <map>
#include <sstream>

#include "test_util.hpp"
#include "voxmatch/io/camera_yaml.hpp"
#include "voxmatch/sim/simulator.hpp"

namespace voxmatch {
namespace {

using test::TempDir;

using Result = test::CliResult;

Result run(const std::string& arguments, const TempDir& scratch) {
  return test::runVoxmatch(arguments, scratch);
}

std::size_t lines(const std::string& text) {
  return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
}

TEST(Cli, ImportsKittiThenDescribesIt) {
  TempDir dir;
  const auto data = dir / "data";
  Result r = run("import-kitti " + test::kittiExample().string() + " --out " + data.string(), dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(data / "kitti_0000" / "detections.csv"));
  EXPECT_THAT(test::readText(data / "kitti_0000" / "ATTRIBUTION.md"),
              ::testing::HasSubstr("CC BY-NC-SA 3.0"));

  r = run("info " + data.string(), dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, ::testing::HasSubstr("1 episode, valid"));
  EXPECT_THAT(r.out, ::testing::ContainsRegex("kitti_0000 +154 +711 +15.3"));

  r = run("info --json " + (data / "kitti_0000").string(), dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["total"]["frames"], 154);
  EXPECT_EQ(j["total"]["detections"], 711);
  EXPECT_EQ(j["episodes"][0]["ground_truth"]["objects"], 15);
  EXPECT_EQ(j["episodes"][0]["ground_truth"]["false_positive_detections"], 0);
}

TEST(Cli, SimulatesAHomeAndSaysWhereThePlotIs) {
  TempDir dir;
  const auto data = dir / "sim";
  Result r = run("simulate --preset tiny --out " + data.string(), dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, ::testing::HasSubstr("simulated 1 home (tiny, seed 1)"));
  EXPECT_THAT(r.out, ::testing::HasSubstr((data / "home_0001" / "home.png").string()));
  EXPECT_TRUE(std::filesystem::exists(data / "home_0001" / "home.png"));
  r = run("info --json " + data.string(), dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_GT(j["total"]["detections"].get<int>(), 0);
  EXPECT_FALSE(j["total"]["ground_truth"].is_null());
  // Again without --force: refused, and the first output is untouched.
  r = run("simulate --preset tiny --seed 2 --out " + data.string(), dir);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, ::testing::HasSubstr("already exists"));
}

TEST(Cli, SimulateRejectsBadOptionsWithoutWritingAnything) {
  TempDir dir;
  const std::string out = " --out " + (dir / "o").string();
  const auto expect = [&](const std::string& args, const std::string& message) {
    const Result r = run("simulate" + out + " " + args, dir);
    EXPECT_EQ(r.exit_code, 1) << args;
    EXPECT_EQ(lines(r.err), 1u) << r.err;
    EXPECT_THAT(r.err, ::testing::HasSubstr(message)) << args;
  };
  expect("--preset huge", "option --preset: must be tiny, demo or paper (huge)");
  expect("--rooms 9", "option rooms");
  expect("--rooms two", "option --rooms: expected N or MIN-MAX");
  expect("--clutter messy", "option --clutter");
  expect("--perturb-rotation 1,2", "option --perturb-rotation: expects three");
  expect("--perturb-rotation 0,60,0", "within ±45°");
  expect("--drift -1", "option drift_fraction");
  expect("--homes 0", "option homes");
  expect("--frame-rate 0", "option frame_rate_hz");
  expect("--threads -3", "option --threads");
  EXPECT_EQ(run("simulate" + out + " --camera " + (dir / "none.yaml").string(), dir).exit_code, 2);
  EXPECT_FALSE(std::filesystem::exists(dir / "o"));
}

// The shipped rig at a quarter of its resolution, so that whole frames render quickly.
std::filesystem::path smallCamera(const TempDir& dir) {
  Camera c = sim::vacuumCamera();
  c.width_px = 160;
  c.height_px = 120;
  c.K << 80, 0, 80, 0, 80, 60, 0, 0, 1;
  io::writeCamera(dir / "small.yaml", c);
  return dir / "small.yaml";
}

TEST(Cli, SimulatesAppearanceCutsCropsAndLinksThemInPositives) {
  TempDir dir;
  test::writeAppearanceFixture(dir / "eth", 3);
  const auto data = dir / "sim";
  Result r =
      run("simulate --preset tiny --homes 2 --clutter cluttered --appearance eth80 "
          "--appearance-root " +
              (dir / "eth").string() +
              " --instance-split 2:1 --frames "
              "--crop-size 32 --camera " +
              smallCamera(dir).string() + " --out " + data.string(),
          dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, ::testing::HasSubstr("crops of every detection (32x32 px"));
  EXPECT_TRUE(std::filesystem::exists(data / "home_0001" / "images"));
  // Mining links every detection's crop, and the paths resolve against the dataset.
  r = run("mine " + data.string() + " --method polygon --out " + (dir / "m").string(), dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::istringstream in(test::readText(dir / "m" / "positives.jsonl"));
  std::size_t rows = 0, positives = 0;
  for (std::string line; std::getline(in, line); ++rows) {
    const auto j = nlohmann::json::parse(line);
    ASSERT_TRUE(j["crop"].is_string()) << line;
    EXPECT_TRUE(std::filesystem::is_regular_file(data / j["crop"].get<std::string>()));
    for (const auto& p : j["positives"]) {
      EXPECT_TRUE(std::filesystem::is_regular_file(data / p["crop"].get<std::string>()));
      ++positives;
    }
  }
  EXPECT_GT(rows, 10u);
  EXPECT_GT(positives, 0u);
  // The real-data path: crops cut from the rendered frames, then linked with --crops.
  r = run("crops " + data.string() + " --size 32 --contact-sheet home_0001:0 --out " +
              (dir / "c").string(),
          dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, ::testing::HasSubstr("crops (32x32 px, margin 0.1)"));
  EXPECT_TRUE(std::filesystem::exists(dir / "c" / "contact_sheet.png"));
  std::size_t cut = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir / "c")) {
    cut += e.path().extension() == ".png" && e.path().parent_path().filename() == "crops";
  }
  EXPECT_EQ(cut, rows);
  r = run("mine " + data.string() + " --method polygon --crops " + (dir / "c").string() +
              " --out " + (dir / "m2").string(),
          dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::istringstream in2(test::readText(dir / "m2" / "positives.jsonl"));
  for (std::string line; std::getline(in2, line);) {
    const auto j = nlohmann::json::parse(line);
    EXPECT_TRUE(std::filesystem::is_regular_file(dir / "c" / j["crop"].get<std::string>()));
  }
}

TEST(Cli, AppearanceAndCropsRejectBadInputWithOneLine) {
  TempDir dir;
  const auto expect = [&](const std::string& args, int code, const std::string& message) {
    const Result r = run(args, dir);
    EXPECT_EQ(r.exit_code, code) << args;
    EXPECT_EQ(lines(r.err), 1u) << r.err;
    EXPECT_THAT(r.err, ::testing::HasSubstr(message)) << args;
  };
  const std::string out = " --out " + (dir / "o").string();
  expect("simulate --preset tiny --appearance coil100" + out, 1, "must be eth80");
  expect("simulate --preset tiny --frames" + out, 1, "needs --appearance eth80");
  expect("simulate --preset tiny --appearance eth80 --appearance-root " + (dir / "none").string() +
             out,
         1, "not a folder");
  test::writeAppearanceFixture(dir / "eth", 2);
  const std::string eth = " --appearance eth80 --appearance-root " + (dir / "eth").string();
  expect("simulate --preset tiny --homes 2" + eth + " --instance-split 7" + out, 1,
         "expected INSTANCES:HOMES");
  expect("simulate --preset tiny --homes 2" + eth + " --instance-split 2:1" + out, 1,
         "the training instances must be 1 to 1");
  expect("simulate --preset tiny" + eth + " --crop-size 3" + out, 1, "option crop_size");
  test::writeText(dir / "eth" / "views.csv",
                  test::replaced(test::readText(dir / "eth" / "views.csv"), "apple,apple1,0,0,",
                                 "apple,apple1,0,zero,"));
  expect("simulate --preset tiny" + eth + out, 1, "views.csv:2: azimuth_deg");
  EXPECT_FALSE(std::filesystem::exists(dir / "o"));
  // crops: a dataset without images, a missing image, an --out inside the dataset.
  ASSERT_EQ(run("simulate --preset tiny --out " + (dir / "plain").string(), dir).exit_code, 0);
  expect("crops " + (dir / "plain").string() + out, 1, "names no image");
  EXPECT_FALSE(std::filesystem::exists(dir / "o"));
  test::writeSessionFiles(dir / "s", test::validSessionFiles());
  expect("crops " + (dir / "s").string() + out, 1, "frames.csv:2: image: no such file");
  expect("crops " + (dir / "s").string() + " --out " + (dir / "s" / "c").string(), 1,
         "must not be, contain or lie inside the dataset");
  expect("crops " + (dir / "s").string() + " --size 2" + out, 1, "option crop_size");
  EXPECT_FALSE(std::filesystem::exists(dir / "o"));
  EXPECT_FALSE(std::filesystem::exists(dir / "s" / "c"));
}

TEST(Cli, TrainsAndEvaluatesARepresentationOnCrops) {
  TempDir dir;
  test::writeAppearanceFixture(dir / "eth", 2);
  const auto data = dir / "sim";
  ASSERT_EQ(run("simulate --preset tiny --homes 3 --clutter cluttered --appearance eth80 "
                "--appearance-root " +
                    (dir / "eth").string() + " --crop-size 16 --out " + data.string(),
                dir)
                .exit_code,
            0);
  ASSERT_EQ(run("mine " + data.string() + " --method polygon --out " + (dir / "m").string(), dir)
                .exit_code,
            0);
  const std::string tiny = " --width 0.0625 --image-size 12 --epochs 1 --batch-size 16 --threads 1";
  Result r =
      run("train " + data.string() + " --positives " + (dir / "m" / "positives.jsonl").string() +
              tiny + " --out " + (dir / "model").string(),
          dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, ::testing::HasSubstr("trained simsiam (ResNet-18 x0.062, 12 px)"));
  EXPECT_THAT(r.err, ::testing::MatchesRegex("training: [0-9]+ steps? in [0-9.]+ s.*\n"));
  for (const char* f : {"model.pt", "model.json", "loss.csv", "loss.png"}) {
    EXPECT_TRUE(std::filesystem::exists(dir / "model" / f)) << f;
  }
  r = run("linear-eval " + (dir / "model").string() + " " + data.string() +
              " --labels 50,100 --json --threads 1 --embeddings " + (dir / "e.npy").string(),
          dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["results"].size(), 2u);
  EXPECT_EQ(j["results"][1]["labels_percent"], 100.0);
  EXPECT_GE(j["results"][1]["top1"].get<double>(), 0.0);
  EXPECT_LE(j["results"][1]["top1"].get<double>(), 1.0);
  EXPECT_EQ(test::readText(dir / "e.npy").substr(1, 5), "NUMPY");
  EXPECT_THAT(test::readText(dir / "e.csv"),
              ::testing::HasSubstr("row,episode,detection,label,split"));
  // Same seed, same threads: the same loss curve.
  ASSERT_EQ(run("train " + data.string() + tiny + " --positives " +
                    (dir / "m" / "positives.jsonl").string() + " --out " + (dir / "again").string(),
                dir)
                .exit_code,
            0);
  EXPECT_EQ(test::readText(dir / "model" / "loss.csv"), test::readText(dir / "again" / "loss.csv"));
}

TEST(Cli, TrainAndLinearEvalRejectBadInputWithOneLine) {
  TempDir dir;
  test::writeAppearanceFixture(dir / "eth", 2);
  const auto data = dir / "sim";
  ASSERT_EQ(run("simulate --preset tiny --homes 2 --appearance eth80 --appearance-root " +
                    (dir / "eth").string() + " --crop-size 16 --out " + data.string(),
                dir)
                .exit_code,
            0);
  const auto expect = [&](const std::string& args, const std::string& message) {
    const Result r = run(args, dir);
    EXPECT_EQ(r.exit_code, 1) << args;
    EXPECT_EQ(lines(r.err), 1u) << r.err;
    EXPECT_THAT(r.err, ::testing::HasSubstr(message)) << args;
  };
  const std::string out = " --out " + (dir / "model").string();
  const std::string tiny = " --width 0.0625 --image-size 12 --epochs 1 --threads 1";
  expect("train " + data.string() + " --loss byol" + out, "must be simclr, simsiam or triplet");
  expect("train " + data.string() + " --epochs 0" + out, "option epochs");
  expect("train " + data.string() + " --predictor-lr step" + out, "must be fixed or cosine");
  expect("train " + data.string() + " --loss simclr --predictor-lr fixed" + out,
         "only simsiam has a predictor");
  test::writeText(dir / "p.jsonl",
                  "{\"episode\":\"home_0001\",\"detection\":123456,\"positives\":[]}\n");
  expect("train " + data.string() + tiny + " --positives " + (dir / "p.jsonl").string() + out,
         "p.jsonl:1: unknown detection of home_0001");
  std::filesystem::create_directory(dir / "no_crops");
  expect("train " + data.string() + tiny + " --crops " + (dir / "no_crops").string() + out,
         "no crops found");
  expect("train " + data.string() + tiny + " --crops " + dir.path().string() + out,
         "must not be, contain or lie inside the crop root");
  EXPECT_FALSE(std::filesystem::exists(dir / "model"));
  ASSERT_EQ(run("train " + data.string() + tiny + out, dir).exit_code, 0);
  expect("linear-eval " + (dir / "model").string() + " " + data.string() + " --labels 0",
         "option --labels");
  expect("linear-eval " + data.string() + " " + data.string(), "not a model folder");
  const auto json = dir / "model" / "model.json";
  test::writeText(json,
                  test::replaced(test::readText(json), "\"width\": 0.0625", "\"width\": 0.25"));
  expect("linear-eval " + (dir / "model").string() + " " + data.string(),
         "not the network model.json describes");
}

TEST(Cli, MinesAndEvaluatesASimulatedHome) {
  TempDir dir;
  const auto data = dir / "sim";
  ASSERT_EQ(run("simulate --preset tiny --out " + data.string(), dir).exit_code, 0);
  Result r =
      run("mine " + data.string() + " --method polygon --out " + (dir / "mined").string(), dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out,
              ::testing::HasSubstr("mined 1 episode with polygon matching (max depth 0.7 m)"));
  for (const char* f : {"pairs.csv", "positives.jsonl", "groups.csv"}) {
    EXPECT_TRUE(std::filesystem::exists(dir / "mined" / f)) << f;
  }
  const auto pairs = (dir / "mined" / "pairs.csv").string();
  r = run("evaluate " + data.string() + " --pairs " + pairs, dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, ::testing::HasSubstr("pair precision"));
  EXPECT_THAT(r.out, ::testing::HasSubstr("B-cubed"));
  r = run("evaluate --json " + data.string() + " --pairs " + pairs, dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["method"], "polygon");
  EXPECT_GE(j["precision"].get<double>(), 0.0);
  EXPECT_LE(j["precision"].get<double>(), 1.0);
  EXPECT_TRUE(j.contains("reachable_recall"));
  EXPECT_FALSE(j["pr_curve"].empty());
  r = run("evaluate --csv " + data.string() + " --pairs " + pairs, dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out.rfind("metric,value\nepisodes,1\n", 0), 0u);
  // The voxel miner writes the same three files, with shared_voxels.
  r = run("mine " + data.string() + " --method voxel --out " + (dir / "voxel").string(), dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, ::testing::HasSubstr("with voxel matching"));
  EXPECT_THAT(
      test::readText(dir / "voxel" / "pairs.csv"),
      ::testing::StartsWith(
          "episode,anchor,positive,anchor_frame,positive_frame,score,method,shared_voxels\n"));
  EXPECT_EQ(
      run("evaluate " + data.string() + " --pairs " + (dir / "voxel" / "pairs.csv").string(), dir)
          .exit_code,
      0);
  for (const char* f : {"map.bt", "voxels.ply", "voxels.png"}) {
    EXPECT_TRUE(std::filesystem::exists(dir / "voxel" / "maps" / "home_0001" / f)) << f;
  }
  // Both side by side, with their precision-recall curves on one chart; each column holds the
  // figures evaluate gives for that file alone.
  const auto voxel_pairs = (dir / "voxel" / "pairs.csv").string();
  const auto png = dir / "pr.png";
  r = run("evaluate " + data.string() + " --pairs " + pairs + " --pairs " + voxel_pairs +
              " --pr-png " + png.string(),
          dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, ::testing::ContainsRegex("polygon +voxel\n"));
  const auto single = [&](const std::string& file) {
    return nlohmann::json::parse(
        run("evaluate --json " + data.string() + " --pairs " + file, dir).out);
  };
  char expected[128];
  std::snprintf(expected, sizeof(expected), "precision +%.3f +%.3f\n",
                single(pairs)["precision"].get<double>(),
                single(voxel_pairs)["precision"].get<double>());
  EXPECT_THAT(r.out, ::testing::ContainsRegex(expected));
  EXPECT_THAT(r.out, ::testing::HasSubstr("wrote " + png.string()));
  EXPECT_EQ(test::readText(png).substr(0, 8), "\x89PNG\r\n\x1a\n");
  r = run("evaluate --json " + data.string() + " --pairs " + pairs + " --pairs " + voxel_pairs,
          dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto both = nlohmann::json::parse(r.out);
  ASSERT_EQ(both["evaluations"].size(), 2u);
  EXPECT_EQ(both["evaluations"][1]["method"], "voxel");
  EXPECT_EQ(both["evaluations"][1]["precision"], single(voxel_pairs)["precision"]);
  r = run("evaluate --csv " + data.string() + " --pairs " + pairs + " --pairs " + voxel_pairs, dir);
  EXPECT_EQ(r.out.rfind("metric,polygon,voxel\nepisodes,1,1\n", 0), 0u) << r.out;
  // The same settings from a YAML config give the same pairs.
  test::writeText(dir / "mine.yaml",
                  "method: polygon\npolygon:\n  max_depth_m: 0.7\n  min_iou: 0\n");
  ASSERT_EQ(run("mine " + data.string() + " --config " + (dir / "mine.yaml").string() + " --out " +
                    (dir / "mined2").string(),
                dir)
                .exit_code,
            0);
  EXPECT_EQ(test::readText(dir / "mined2" / "pairs.csv"),
            test::readText(dir / "mined" / "pairs.csv"));
}

TEST(Cli, MineWritesARunManifestThatEvaluateAndMineReadBack) {
  TempDir dir;
  const auto data = dir / "sim";
  ASSERT_EQ(run("simulate --preset tiny --out " + data.string(), dir).exit_code, 0);
  Result r = run("mine " + data.string() + " --method voxel --max-depth 0.9 --no-carve --track" +
                     " --no-maps --out " + (dir / "a").string(),
                 dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string manifest = test::readText(dir / "a" / "run.yaml");
  EXPECT_THAT(manifest, ::testing::HasSubstr("method: voxel\nvoxel:\n  max_depth_m: 0.9\n"));
  EXPECT_THAT(manifest, ::testing::HasSubstr("\n  carve: false\n"));
  EXPECT_THAT(manifest, ::testing::HasSubstr("\n  track: true\n"));
  // evaluate takes the miner's max depth from it unless told otherwise.
  const auto depth = [&](const std::string& extra) {
    const Result e = run("evaluate --json " + data.string() + " --pairs " +
                             (dir / "a" / "pairs.csv").string() + extra,
                         dir);
    EXPECT_EQ(e.exit_code, 0) << e.err;
    return nlohmann::json::parse(e.out)["max_depth_m"].get<double>();
  };
  EXPECT_EQ(depth(""), 0.9);
  EXPECT_EQ(depth(" --max-depth 0.5"), 0.5);
  // As a config it reproduces the run, byte for byte.
  r = run("mine " + data.string() + " --config " + (dir / "a" / "run.yaml").string() +
              " --no-maps --out " + (dir / "b").string(),
          dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"pairs.csv", "positives.jsonl", "groups.csv", "run.yaml"}) {
    EXPECT_EQ(test::readText(dir / "b" / f), test::readText(dir / "a" / f)) << f;
  }
  // Pairs files of different max depths need --max-depth.
  ASSERT_EQ(run("mine " + data.string() + " --out " + (dir / "c").string(), dir).exit_code, 0);
  r = run("evaluate " + data.string() + " --pairs " + (dir / "a" / "pairs.csv").string() +
              " --pairs " + (dir / "c" / "pairs.csv").string(),
          dir);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, ::testing::HasSubstr("option --max-depth: the pairs files were mined with "
                                          "different max depths: give one (0.9, 0.7)"));
}

TEST(Cli, MinesWithTheAgreementFactorsAndRejectsBadOnes) {
  TempDir dir;
  const auto data = dir / "sim";
  ASSERT_EQ(run("simulate --preset tiny --clutter cluttered --out " + data.string(), dir).exit_code,
            0);
  const auto mine = [&](const std::string& options, const std::string& out) {
    return run("mine " + data.string() + " --method voxel --no-maps" + options + " --out " +
                   (dir / out).string(),
               dir);
  };
  Result r = mine("", "defaults");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string manifest = test::readText(dir / "defaults" / "run.yaml");
  for (const char* line :
       {"\n  height_agreement_power: 4\n", "\n  label_mismatch_factor: 0.1\n",
        "\n  frame_exclusivity_power: 4\n", "\n  neighbourhood_agreement_power: 2\n",
        "\n  position_agreement_sigma_m: 0.1\n", "\n  completion_weight: 0.3\n",
        "\n  min_score: 0.00033\n", "\n  carve: false\n"}) {
    EXPECT_THAT(manifest, ::testing::HasSubstr(line));
  }
  // Without the factors, at min_score 0, the candidates are the same pairs with other scores;
  // completion adds pairs that share no voxel.
  const std::string off =
      " --height-agreement-power 0 --position-agreement-sigma 0 --label-mismatch-factor 1"
      " --frame-exclusivity-power 0 --neighbourhood-agreement-power 0 --completion-weight 0"
      " --min-score 0";
  ASSERT_EQ(mine(off, "plain").exit_code, 0);
  ASSERT_EQ(mine(" --completion-weight 0 --min-score 0", "agreed").exit_code, 0);
  ASSERT_EQ(mine(" --min-score 0", "completed").exit_code, 0);
  const std::string plain = test::readText(dir / "plain" / "pairs.csv");
  const std::string agreed = test::readText(dir / "agreed" / "pairs.csv");
  const std::string completed = test::readText(dir / "completed" / "pairs.csv");
  EXPECT_EQ(lines(plain), lines(agreed));
  EXPECT_NE(plain, agreed);
  EXPECT_GT(lines(completed), lines(agreed));
  EXPECT_THAT(completed, ::testing::HasSubstr(",voxel,0\n"));
  // Bad values: one line naming the option, nothing written.
  for (const auto& [options, message] : std::vector<std::pair<std::string, std::string>>{
           {" --height-agreement-power 17", "option --height-agreement-power: must be in [0, 16]"},
           {" --label-mismatch-factor -0.1", "option --label-mismatch-factor: must be in [0, 1]"},
           {" --frame-exclusivity-power nan", "--frame-exclusivity-power"},
           {" --neighbourhood-agreement-power -1",
            "option --neighbourhood-agreement-power: must be in [0, 16]"},
           {" --completion-weight 2", "option --completion-weight: must be in [0, 1]"},
           {" --position-agreement-sigma -0.1",
            "option --position-agreement-sigma: must be in [0, 10]"}}) {
    r = mine(options, "bad");
    EXPECT_EQ(r.exit_code, 1) << options;
    EXPECT_THAT(r.err, ::testing::HasSubstr(message)) << options;
    EXPECT_EQ(lines(r.err), 1u) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "bad"));
  }
  test::writeText(dir / "bad.yaml", "voxel:\n  label_mismatch_factor: 2\n");
  r = run("mine " + data.string() + " --method voxel --config " + (dir / "bad.yaml").string() +
              " --out " + (dir / "bad").string(),
          dir);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, ::testing::HasSubstr("bad.yaml:2"));
}

TEST(Cli, MineAndEvaluateRejectBadInput) {
  TempDir dir;
  const auto data = dir / "sim";
  ASSERT_EQ(run("simulate --preset tiny --out " + data.string(), dir).exit_code, 0);
  const auto expect = [&](const std::string& args, const std::string& message) {
    const Result r = run(args, dir);
    EXPECT_EQ(r.exit_code, 1) << args;
    EXPECT_EQ(lines(r.err), 1u) << r.err;
    EXPECT_THAT(r.err, ::testing::HasSubstr(message)) << args;
    EXPECT_EQ(r.out, "");
  };
  const std::string out = " --out " + (dir / "m").string();
  expect("mine " + data.string() + out + " --method octree",
         "option --method: must be polygon or voxel (octree)");
  expect("mine " + data.string() + out + " --method voxel --voxel-size 0",
         "option --voxel-size: must be in (0, 1] (0)");
  expect("mine " + data.string() + out + " --method voxel --near 0.9", "option near_m");
  expect("mine " + data.string() + out + " --method voxel --prob-hit 1.2",
         "option --prob-hit: must be in (0.5, 1) (1.2)");
  expect("mine " + data.string() + out + " --max-depth -1",
         "option --max-depth: must be in (0, 100]");
  expect("mine " + data.string() + out + " --min-iou 2", "option --min-iou: must be in [0, 1] (2)");
  test::writeText(dir / "bad.yaml", "polygon:\n  max_depth: 0.7\n");
  expect("mine " + data.string() + out + " --config " + (dir / "bad.yaml").string(),
         "bad.yaml:2: unknown option (");
  // A value the config gives that the checks across options refuse names the config's line.
  test::writeText(dir / "cross.yaml", "method: voxel\nvoxel:\n  near_m: 3\n  max_depth_m: 2\n");
  expect("mine " + data.string() + out + " --config " + (dir / "cross.yaml").string(),
         "cross.yaml:3: option near_m: must be in [0, max_depth_m) (3)");
  // Legal but extreme settings are refused at once with the estimate, not mined for hours.
  test::writeText(dir / "fine.yaml", "method: voxel\nvoxel:\n  voxel_size_m: 0.001\n");
  expect("mine " + data.string() + out + " --config " + (dir / "fine.yaml").string() +
             " --max-memory 2G",
         "option max_memory: mining 1 episode at a time would take about");
  test::writeText(dir / "deep.yaml",
                  "method: voxel\nmax_depth_m: 100\nvoxel:\n  floor_contact: false\n  floor_slab: "
                  "false\n");
  expect("mine " + data.string() + out + " --config " + (dir / "deep.yaml").string(), "TiB");
  expect("mine " + data.string() + out + " --max-memory 12x",
         "option --max-memory: expected a size such as 512M");
  test::writeText(dir / "twice.yaml", "method: voxel\nmethod: polygon\n");
  expect("mine " + data.string() + out + " --config " + (dir / "twice.yaml").string(),
         "twice.yaml:2: option given twice (method)");
  EXPECT_FALSE(std::filesystem::exists(dir / "m"));
  test::writeText(dir / "pairs.csv",
                  "episode,anchor,positive,anchor_frame,positive_frame,score,method\n"
                  "home_0001,0,99999,22,1,0.5,polygon\n");
  expect("evaluate " + data.string() + " --pairs " + (dir / "pairs.csv").string(),
         "pairs.csv:2: positive: unknown detection in episode home_0001 (99999)");
  expect("evaluate " + data.string() + " --pairs " + (dir / "pairs.csv").string() + " --json --csv",
         "choose one output format");
  expect("evaluate " + data.string() + " --pairs " + (dir / "none.csv").string(),
         "none.csv: file not found");
  expect("evaluate " + data.string() + " --pairs " + (dir / "pairs.csv").string() + " --pr-png " +
             (dir / "pr.txt").string(),
         "option --pr-png: must name a .png file");
  EXPECT_FALSE(std::filesystem::exists(dir / "pr.txt"));
  // KITTI has ground truth but no objects.csv: evaluation works, without reachability.
  ASSERT_EQ(
      run("import-kitti " + test::kittiExample().string() + " --out " + (dir / "k").string(), dir)
          .exit_code,
      0);
  ASSERT_EQ(run("mine " + (dir / "k").string() + " --max-depth 30 --floor-z -0.93 --out " +
                    (dir / "km").string(),
                dir)
                .exit_code,
            0);
  const Result k = run(
      "evaluate --json " + (dir / "k").string() + " --pairs " + (dir / "km" / "pairs.csv").string(),
      dir);
  ASSERT_EQ(k.exit_code, 0) << k.err;
  const auto j = nlohmann::json::parse(k.out);
  EXPECT_FALSE(j.contains("reachable_recall"));
  EXPECT_GT(j["pairs"].get<double>(), 0.0);
}

// An output that is, contains or lies inside an input is refused, --force included, and the
// input is left as it was.
TEST(Cli, OutputsNeverReplaceOrEnterTheirInputs) {
  TempDir dir;
  const auto data = dir / "sim";
  ASSERT_EQ(run("simulate --preset tiny --out " + data.string(), dir).exit_code, 0);
  const auto session = data / "home_0001";
  const std::string detections = test::readText(session / "detections.csv");
  const auto refused = [&](const std::string& args, const std::string& message) {
    const Result r = run(args, dir);
    EXPECT_EQ(r.exit_code, 1) << args;
    EXPECT_EQ(lines(r.err), 1u) << r.err;
    EXPECT_THAT(r.err, ::testing::HasSubstr(message)) << args;
  };
  const std::string inside = "must not be, contain or lie inside the dataset";
  refused("mine " + data.string() + " --out " + data.string() + " --force", inside);
  refused("mine " + data.string() + " --out " + session.string() + " --force", inside);
  refused("mine " + session.string() + " --out " + data.string() + " --force", inside);
  refused("mine " + data.string() + "/ --out " + (data / "." / "home_0001" / "..").string() +
              " --force",
          inside);
  refused("compare " + data.string() + " --out " + session.string() + " --force", inside);
  refused("crops " + data.string() + " --out " + (session / "crops").string() + " --force", inside);
  refused(
      "calibrate " + session.string() + " --out " + (session / "camera.yaml").string() + " --force",
      inside);
  refused("evaluate " + data.string() + " --pairs " + (session / "frames.csv").string() +
              " --pr-png " + (session / "pr.png").string(),
          inside);
  refused("import-kitti " + test::kittiExample().string() + " --out " +
              test::kittiExample().string() + " --force",
          "must not be, contain or lie inside the KITTI root");
  test::writeText(dir / "mine.yaml", "method: polygon\n");
  refused("mine " + data.string() + " --config " + (dir / "mine.yaml").string() + " --out " +
              dir.path().string() + " --force",
          "must not be, contain or lie inside the --config file");
  // A symbolic link to the dataset is the dataset.
  std::filesystem::create_directory_symlink(data, dir / "link");
  refused("mine " + data.string() + " --out " + (dir / "link").string() + " --force", inside);
  EXPECT_EQ(test::readText(session / "detections.csv"), detections);
  EXPECT_TRUE(std::filesystem::exists(session / "camera.yaml"));
  EXPECT_FALSE(std::filesystem::exists(session / "pr.png"));
  // Beside the dataset is fine.
  EXPECT_EQ(run("mine " + data.string() + " --out " + (dir / "m").string(), dir).exit_code, 0);
}

// Mining streams episodes into the staged output: a bad later episode fails the run with its
// file:line, leaves no partial folder, and an earlier output stays as it was.
TEST(Cli, MineFailingOnALaterEpisodeLeavesTheEarlierOutputUntouched) {
  TempDir dir;
  const auto data = dir / "sim";
  ASSERT_EQ(run("simulate --preset tiny --homes 3 --no-plot --out " + data.string(), dir).exit_code,
            0);
  const auto out = dir / "mined";
  ASSERT_EQ(run("mine " + data.string() + " --no-maps --out " + out.string(), dir).exit_code, 0);
  const std::string pairs = test::readText(out / "pairs.csv");
  const std::string positives = test::readText(out / "positives.jsonl");
  const auto detections = data / "home_0003" / "detections.csv";
  const std::string text = test::readText(detections);
  const auto lines_before = static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
  test::writeText(detections, text + "999999,0,1,1,0,5,0.5,toy,1\n");
  for (const std::string threads : {"1", "2"}) {
    const Result r = run("mine " + data.string() + " --threads " + threads +
                             " --method voxel --no-maps --force --out " + out.string(),
                         dir);
    EXPECT_EQ(r.exit_code, 1) << threads;
    EXPECT_EQ(lines(r.err), 1u) << r.err;
    EXPECT_THAT(
        r.err, ::testing::HasSubstr("home_0003/detections.csv:" + std::to_string(lines_before + 1) +
                                    ": box has x_max <= x_min"));
    EXPECT_EQ(test::readText(out / "pairs.csv"), pairs);
    EXPECT_EQ(test::readText(out / "positives.jsonl"), positives);
    for (const auto& entry : std::filesystem::directory_iterator(dir.path())) {
      EXPECT_EQ(entry.path().filename().string().find(".tmp-"), std::string::npos) << entry.path();
    }
  }
}

// More threads than cores change nothing, and print nothing beyond the usual lines.
TEST(Cli, MoreThreadsThanCoresAddNoWarning) {
  TempDir dir;
  const auto data = dir / "sim";
  ASSERT_EQ(run("simulate --preset tiny --threads 64 --out " + data.string(), dir).exit_code, 0);
  for (const std::string method : {"polygon", "voxel"}) {
    const Result r = run("mine " + data.string() + " --threads 64 --no-maps --method " + method +
                             " --out " + (dir / method).string(),
                         dir);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    // Off a terminal, stderr holds the progress summary alone.
    EXPECT_THAT(r.err, ::testing::MatchesRegex("mining: 1 episode in [0-9.]+ s \\([0-9.]+/s\\)\n"))
        << method;
    ASSERT_EQ(run("mine " + data.string() + " --threads 1 --no-maps --method " + method +
                      " --out " + (dir / (method + "1")).string(),
                  dir)
                  .exit_code,
              0);
    EXPECT_EQ(test::readText(dir / method / "pairs.csv"),
              test::readText(dir / (method + "1") / "pairs.csv"));
  }
}

// Files that are not regular files, or that loop, are refused with their path, never read.
TEST(Cli, FifosDevicesAndLinkLoopsAreErrorsNotHangs) {
  TempDir dir;
  test::writeSessionFiles(dir / "fifo", test::validSessionFiles());
  std::filesystem::remove(dir / "fifo" / "frames.csv");
  ASSERT_EQ(::mkfifo((dir / "fifo" / "frames.csv").c_str(), 0600), 0);
  Result r = run("info " + (dir / "fifo").string(), dir);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, ::testing::HasSubstr("fifo/frames.csv: not a regular file"));

  test::writeSessionFiles(dir / "zero", test::validSessionFiles());
  std::filesystem::remove(dir / "zero" / "trajectory.txt");
  std::filesystem::create_symlink("/dev/zero", dir / "zero" / "trajectory.txt");
  r = run("info " + (dir / "zero").string(), dir);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, ::testing::HasSubstr("zero/trajectory.txt: not a regular file"));

  test::writeSessionFiles(dir / "loop", test::validSessionFiles());
  std::filesystem::remove(dir / "loop" / "camera.yaml");
  std::filesystem::create_symlink("camera.yaml", dir / "loop" / "camera.yaml");
  r = run("info " + (dir / "loop").string(), dir);
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_EQ(lines(r.err), 1u) << r.err;
  EXPECT_THAT(r.err, ::testing::HasSubstr("loop/camera.yaml"));
  EXPECT_THAT(r.err, ::testing::HasSubstr("symbolic links"));
  EXPECT_THAT(r.err, ::testing::Not(::testing::HasSubstr("internal error")));

  std::filesystem::create_directory(dir / "loops");
  std::filesystem::create_directory_symlink("b", dir / "loops" / "a");
  std::filesystem::create_directory_symlink("a", dir / "loops" / "b");
  r = run("mine " + (dir / "loops").string() + " --out " + (dir / "m").string(), dir);
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_THAT(r.err, ::testing::Not(::testing::HasSubstr("internal error")));
  EXPECT_FALSE(std::filesystem::exists(dir / "m"));
}

// A label that is not UTF-8 is refused by every reader at its line, not at JSON output.
TEST(Cli, InvalidUtf8InALabelIsAnErrorAtItsLine) {
  TempDir dir;
  test::SessionFiles files = test::validSessionFiles();
  files.detections_csv = test::replaced(files.detections_csv, "cable",
                                        "c\xE9"
                                        "ble");
  test::writeSessionFiles(dir / "ep", files);
  for (const std::string& args :
       {"info " + (dir / "ep").string(),
        "mine " + (dir / "ep").string() + " --out " + (dir / "m").string()}) {
    const Result r = run(args, dir);
    EXPECT_EQ(r.exit_code, 1) << args;
    EXPECT_EQ(lines(r.err), 1u) << r.err;
    EXPECT_THAT(r.err, ::testing::HasSubstr("detections.csv:"));
    EXPECT_THAT(r.err, ::testing::HasSubstr("invalid UTF-8"));
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "m"));
}

TEST(Cli, ImportRefusesToOverwriteWithoutForce) {
  TempDir dir;
  const std::string args =
      "import-kitti " + test::kittiExample().string() + " --out " + (dir / "d").string();
  ASSERT_EQ(run(args, dir).exit_code, 0);
  const Result again = run(args, dir);
  EXPECT_EQ(again.exit_code, 1);
  EXPECT_THAT(again.err, ::testing::HasSubstr("already exists (pass --force"));
  EXPECT_EQ(run(args + " --force", dir).exit_code, 0);
}

TEST(Cli, BadDataGivesOneErrorLineAndNoOutput) {
  TempDir dir;
  test::SessionFiles files = test::validSessionFiles();
  files.detections_csv.replace(files.detections_csv.find("3,2,420"), 7, "3,9,420");
  test::writeSessionFiles(dir / "ep", files);
  const Result r = run("info " + (dir / "ep").string(), dir);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(lines(r.err), 1u);
  EXPECT_THAT(r.err, ::testing::HasSubstr("ep/detections.csv:5: unknown frame_id (not in "
                                          "frames.csv) (9)"));
}

TEST(Cli, InfoOnManySessionsReportsTheFirstBadOneInOrder) {
  // info reads sessions on every core while it summarises them; the error is still that of the
  // first bad session in the dataset's order, and nothing is printed before it.
  TempDir dir;
  const test::SessionFiles good = test::validSessionFiles();
  test::SessionFiles bad = good;
  bad.detections_csv.replace(bad.detections_csv.find("3,2,420"), 7, "3,9,420");
  for (int i = 0; i < 6; ++i) {
    test::writeSessionFiles(dir / "data" / ("ep" + std::to_string(i)),
                            i == 3 || i == 5 ? bad : good);
  }
  const Result r = run("info " + (dir / "data").string(), dir);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(lines(r.err), 1u);
  EXPECT_THAT(r.err, ::testing::HasSubstr("ep3/detections.csv:5: unknown frame_id"));

  std::filesystem::remove_all(dir / "data" / "ep3");
  std::filesystem::remove_all(dir / "data" / "ep5");
  const Result ok = run("info --json " + (dir / "data").string(), dir);
  ASSERT_EQ(ok.exit_code, 0) << ok.err;
  const auto j = nlohmann::json::parse(ok.out);
  ASSERT_EQ(j["episodes"].size(), 4u);
  EXPECT_EQ(j["episodes"][3]["episode"], "ep4");
  EXPECT_EQ(j["total"]["episodes"], 4);
  EXPECT_EQ(j["total"]["detections"].get<int>(), 4 * j["episodes"][0]["detections"].get<int>());
}

TEST(Cli, BadImportLeavesNoOutput) {
  TempDir dir;
  const auto root = dir / "kitti";
  std::filesystem::copy(test::kittiExample(), root, std::filesystem::copy_options::recursive);
  std::filesystem::permissions(root / "label_02" / "0000.txt", std::filesystem::perms::owner_write,
                               std::filesystem::perm_options::add);
  std::string labels = test::readText(root / "label_02" / "0000.txt");
  labels += "3 99 Car 0 0 0 100 100 50 150 1 1 1 0 0 5 0\n";
  test::writeText(root / "label_02" / "0000.txt", labels);
  const Result r = run("import-kitti " + root.string() + " --out " + (dir / "out").string(), dir);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(lines(r.err), 1u);
  EXPECT_THAT(r.err, ::testing::HasSubstr("0000.txt:1090: box has x2 <= x1"));
  EXPECT_FALSE(std::filesystem::exists(dir / "out"));
}

TEST(Cli, ImportKittiPerturbsTheLoggedExtrinsicWithinBounds) {
  TempDir dir;
  const std::string base = "import-kitti " + test::kittiExample().string() + " --out ";
  for (const auto& [args, message] : std::vector<std::pair<std::string, std::string>>{
           {" --perturb-rotation 1,2", "option --perturb-rotation: expects three"},
           {" --perturb-rotation 0,60,0", "within ±45°"},
           {" --perturb-translation 0,0,0.7", "within ±0.5 m"}}) {
    const Result r = run(base + (dir / "bad").string() + args, dir);
    EXPECT_EQ(r.exit_code, 1) << args;
    EXPECT_EQ(lines(r.err), 1u) << r.err;
    EXPECT_THAT(r.err, ::testing::HasSubstr(message)) << args;
    EXPECT_FALSE(std::filesystem::exists(dir / "bad"));
  }
  ASSERT_EQ(run(base + (dir / "published").string(), dir).exit_code, 0);
  ASSERT_EQ(run(base + (dir / "yawed").string() + " --perturb-rotation 0,0,1", dir).exit_code, 0);
  const Camera published = io::readCamera(dir / "published" / "kitti_0000" / "camera.yaml");
  const Camera yawed = io::readCamera(dir / "yawed" / "kitti_0000" / "camera.yaml");
  // Logged = the published mounting turned by 1° about the body's z axis.
  const Eigen::AngleAxisd turn(yawed.body_from_camera.linear() *
                               published.body_from_camera.linear().transpose());
  EXPECT_NEAR(turn.angle(), M_PI / 180.0, 1e-9);
  EXPECT_NEAR(std::abs(turn.axis().z()), 1.0, 1e-9);
  EXPECT_TRUE(yawed.body_from_camera.translation().isApprox(
      published.body_from_camera.translation(), 1e-12));
}

TEST(Cli, EmptyDatasetIsAnError) {
  TempDir dir;
  std::filesystem::create_directories(dir / "empty");
  const Result r = run("info " + (dir / "empty").string(), dir);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, ::testing::HasSubstr("empty dataset"));
  EXPECT_EQ(r.out, "");
}

TEST(Cli, DroppedFramesAreCounted) {
  TempDir dir;
  test::SessionFiles files = test::validSessionFiles();
  files.frames_csv += "5,7.5,images/000005.png\n";
  test::writeSessionFiles(dir / "ep", files);
  EXPECT_EQ(run("info " + (dir / "ep").string(), dir).exit_code, 1);
  const Result r =
      run("info --json --drop-frames-outside-trajectory " + (dir / "ep").string(), dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["episodes"][0]["dropped_frames"], 1);
}

TEST(Cli, CalibratesEachRobotApart) {
  TempDir dir;
  const auto data = dir / "sim";
  ASSERT_EQ(run("simulate --preset tiny --homes 3 --seed 3 --no-plot --out " + data.string(), dir)
                .exit_code,
            0);
  // Two robots: robot_a logged homes 1 and 2, robot_b home 3; the day's manifest lists
  // robot_b's session between robot_a's.
  namespace fs = std::filesystem;
  const auto fleet = dir / "fleet";
  fs::create_directories(fleet / "robot_a");
  fs::create_directories(fleet / "robot_b");
  fs::copy(data / "home_0001", fleet / "robot_a" / "home_0001", fs::copy_options::recursive);
  fs::copy(data / "home_0002", fleet / "robot_a" / "home_0002", fs::copy_options::recursive);
  fs::copy(data / "home_0003", fleet / "robot_b" / "home_0003", fs::copy_options::recursive);
  test::writeText(fleet / "day.txt", "robot_a/home_0001\nrobot_b/home_0003\nrobot_a/home_0002\n");
  const std::string calibrate = "calibrate --rounds 1 --check ";
  Result r = run(calibrate + "--json --per-robot " + (fleet / "day.txt").string() + " --out " +
                     (dir / "cameras").string(),
                 dir);
  ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 3 || r.exit_code == 4) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["robots"].size(), 2u);
  EXPECT_EQ(j["robots"][0]["robot"], "robot_a");
  EXPECT_EQ(j["robots"][0]["sessions"], 2);
  EXPECT_EQ(j["robots"][1]["robot"], "robot_b");
  EXPECT_EQ(j["robots"][1]["sessions"], 1);
  // Each robot's report and camera are those of calibrating its sessions alone.
  int worst = 0;
  for (const auto& [robot, folder] : std::vector<std::pair<std::string, fs::path>>{
           {"robot_a", fleet / "robot_a"}, {"robot_b", fleet / "robot_b"}}) {
    const fs::path alone = dir / (robot + ".yaml");
    const Result single =
        run(calibrate + "--json " + folder.string() + " --out " + alone.string(), dir);
    const auto s = nlohmann::json::parse(single.out);
    const auto& entry = j["robots"][robot == "robot_a" ? 0 : 1];
    EXPECT_EQ(entry["report"]["axes"], s["axes"]) << robot;
    EXPECT_EQ(entry["verdict"], s["verdict"]) << robot;
    EXPECT_EQ(fs::exists(dir / "cameras" / (robot + ".yaml")), fs::exists(alone)) << robot;
    if (fs::exists(alone)) {
      EXPECT_EQ(test::readText(dir / "cameras" / (robot + ".yaml")), test::readText(alone));
    }
    // The run's exit code is the worst robot's: any FAIL, else any INCONCLUSIVE.
    if (single.exit_code == 3 || (single.exit_code == 4 && worst != 3)) worst = single.exit_code;
  }
  EXPECT_EQ(r.exit_code, worst);
  // The text report: each robot's, then a table.
  r = run(calibrate + "--per-robot " + (fleet / "day.txt").string(), dir);
  EXPECT_THAT(r.out, ::testing::HasSubstr("== robot robot_a (2 sessions)"));
  EXPECT_THAT(r.out, ::testing::HasSubstr("| robot_b | 1 | "));
  EXPECT_THAT(r.out, ::testing::HasSubstr("2 robots: "));
  // The output folder is not replaced without --force; two robots of one name are an error.
  r = run(calibrate + "--per-robot " + (fleet / "day.txt").string() + " --out " +
              (dir / "cameras").string(),
          dir);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, ::testing::HasSubstr("already exists"));
  fs::create_directories(fleet / "other" / "robot_a");
  fs::copy(data / "home_0003", fleet / "other" / "robot_a" / "home_0009",
           fs::copy_options::recursive);
  test::writeText(fleet / "twice.txt", "robot_a/home_0001\nother/robot_a/home_0009\n");
  r = run(calibrate + "--per-robot " + (fleet / "twice.txt").string(), dir);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, ::testing::HasSubstr("twice.txt: two robots named robot_a"));
  EXPECT_EQ(lines(r.err), 1u) << r.err;
  EXPECT_EQ(r.out, "");
}

TEST(Cli, CalibratesASimulatedHomeAndChecksIt) {
  TempDir dir;
  const auto data = dir / "sim";
  ASSERT_EQ(
      run("simulate --preset demo --perturb-rotation 0,2,0 --no-plot --out " + data.string(), dir)
          .exit_code,
      0);
  const auto camera = dir / "refined.yaml";
  // One mine-and-refine round: the alternation itself is tested in the library
  // (Calibrate.AlternatesMiningWithTheCurrentEstimateUntilItSettlesAndFindsTheBump).
  // The leave-one-out solves only where their figures are looked at (the JSON check below).
  Result r = run(
      "calibrate --rounds 1 --no-jackknife " + data.string() + " --out " + camera.string(), dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // Off a terminal, stderr holds the progress summary alone.
  EXPECT_THAT(r.err,
              ::testing::MatchesRegex("calibrating: 1 round in [0-9.]+ s \\([0-9.]+/s\\)\n"));
  EXPECT_THAT(r.out, ::testing::HasSubstr("residual RMS"));
  EXPECT_THAT(r.out, ::testing::ContainsRegex("pitch +\\+[0-9.]+ deg"));
  EXPECT_THAT(r.out, ::testing::HasSubstr("wrote " + camera.string()));
  const Camera logged = io::readCamera(data / "home_0001" / "camera.yaml");
  const Camera refined = io::readCamera(camera);
  EXPECT_EQ(refined.K, logged.K);
  EXPECT_FALSE(refined.body_from_camera.isApprox(logged.body_from_camera, 1e-9));
  // Refusing to overwrite, then the JSON report with a verdict: the 2° pitch is found.
  EXPECT_EQ(run("calibrate " + data.string() + " --out " + camera.string(), dir).exit_code, 1);
  r = run("calibrate --json --check --rounds 1 " + data.string(), dir);
  ASSERT_TRUE(r.exit_code == 3 || r.exit_code == 4) << r.out << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["axes"].size(), 6u);
  EXPECT_EQ(j["axes"][1]["axis"], "pitch");
  EXPECT_GT(j["axes"][1]["delta"].get<double>(), 1.0);
  EXPECT_EQ(j["verdict"], r.exit_code == 3 ? "FAIL" : "INCONCLUSIVE");
  EXPECT_GT(j["landmarks"].get<int>(), 3);
  EXPECT_TRUE(j["axes"][1]["sigma_jackknife"].is_number());
  EXPECT_GE(j["axes"][1]["sigma"].get<double>(), j["axes"][1]["sigma_formal"].get<double>());
  EXPECT_EQ(j["landmark_details"].size(), j["landmarks"].get<std::size_t>());
  EXPECT_TRUE(j["landmark_details"][0]["pull"]["pitch"].is_number());
  EXPECT_TRUE(j["disagreeing_views"].is_number());
  // No associations (no pair can share a million voxels): no estimate, exit 4, no file.
  test::writeText(dir / "none.yaml", "voxel:\n  min_shared: 1000000\n");
  r = run("calibrate --check " + data.string() + " --config " + (dir / "none.yaml").string() +
              " --out " + (dir / "none_camera.yaml").string(),
          dir);
  EXPECT_EQ(r.exit_code, 4);
  EXPECT_THAT(r.out, ::testing::HasSubstr("no estimate: too few objects: 0 landmarks"));
  EXPECT_THAT(r.out, ::testing::HasSubstr("INCONCLUSIVE"));
  EXPECT_FALSE(std::filesystem::exists(dir / "none_camera.yaml"));
  // Bad options: one line, exit 1.
  for (const auto& [args, message] : std::vector<std::pair<std::string, std::string>>{
           {" --loss l2", "option --loss: must be cauchy or huber (l2)"},
           {" --box-model sphere", "option --box-model: must be cuboid or cylinder (sphere)"},
           {" --tolerance-deg 0", "option tolerance_deg"},
           {" --rounds 0", "option --rounds"},
           {" --guided-rounds -1", "option --guided-rounds: must be >= 0 (-1)"},
           {" --drift-knot-interval 0", "option --drift-knot-interval: must be positive"},
           {" --drift-position-fraction 0", "option --drift-position-fraction: must be positive"},
           {" --drift-heading-deg-per-m nan", "option --drift-heading-deg-per-m: not finite (nan)"},
           {" --loss-scale -1", "option --loss-scale: must be positive (-1)"},
           {" --verify-gate -1", "option --verify-gate"},
           {" --model-sigma-deg nan", "option --model-sigma-deg: not finite (nan)"},
           {" --whole-box-loss --edge-wise-loss",
            "option --edge-wise-loss/--whole-box-loss: choose one"}}) {
    r = run("calibrate " + data.string() + args, dir);
    EXPECT_EQ(r.exit_code, 1) << args;
    EXPECT_THAT(r.err, ::testing::HasSubstr(message)) << args;
    EXPECT_EQ(lines(r.err), 1u) << r.err;
    EXPECT_EQ(r.out, "");
  }
  // One round with each option below; `defaults` is the one with none.
  const auto report = [&](const std::string& args) {
    const Result d = run("calibrate --json --rounds 1 --no-jackknife " + data.string() + args, dir);
    EXPECT_EQ(d.exit_code, 0) << args << d.err;
    return d.exit_code == 0 ? nlohmann::json::parse(d.out) : nlohmann::json::object();
  };
  const nlohmann::json defaults = report("");
  // The drift prior reaches the refiner: a hundredfold tighter prior lets the trajectory's
  // correction grow less than the default does on this drifting home.
  const nlohmann::json tight =
      report(" --drift-position-fraction 0.0002 --drift-heading-deg-per-m 0.01");
  EXPECT_GT(defaults.value("drift_knots", 0), 2);
  EXPECT_GT(tight.value("drift_knots", 0), 2);
  EXPECT_LT(tight.value("max_drift_m", 1e9), defaults.value("max_drift_m", 0.0));
  // The box model reaches the refiner: one 4-edge residual per observation for the cuboid
  // (the default), two 2-D ones (top edge, floor contact) for the cylinder.
  for (const auto& [model, per_observation] :
       std::vector<std::pair<std::string, int>>{{"cuboid", 1}, {"cylinder", 2}}) {
    const nlohmann::json m = model == "cuboid" ? defaults : report(" --box-model " + model);
    EXPECT_EQ(m.value("box_model", ""), model);
    EXPECT_EQ(m.value("residual_blocks", 0), per_observation * m.value("observations", -1))
        << model;
    EXPECT_EQ(m.value("loss_per", ""), model == "cuboid" ? "edge" : "block") << model;
  }
  // Two more options in one run: the loss per box, and the views predicted at the border kept.
  EXPECT_GT(defaults.value("near_border_views", 0), 0);
  const nlohmann::json whole_kept = report(" --whole-box-loss --keep-predicted-truncated");
  EXPECT_EQ(whole_kept.value("loss_per", ""), "block");
  EXPECT_EQ(whole_kept.value("near_border_views", -1), 0);
}

// Rows of a CSV file as header-name → value maps.
std::vector<std::map<std::string, std::string>> csvRows(const std::string& text) {
  std::istringstream in(text);
  std::string line;
  const auto split = [](const std::string& l) {
    std::vector<std::string> cells;
    std::stringstream s(l);
    std::string cell;
    while (std::getline(s, cell, ',')) cells.push_back(cell);
    if (!l.empty() && l.back() == ',') cells.emplace_back();
    return cells;
  };
  std::getline(in, line);
  const auto header = split(line);
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    const auto cells = split(line);
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < header.size() && i < cells.size(); ++i) row[header[i]] = cells[i];
    rows.push_back(row);
  }
  return rows;
}

TEST(Cli, ComparesBothMinersOverTwoMaxDepthsConsistentlyWithEvaluate) {
  TempDir dir;
  const auto out = dir / "study";
  Result r = run("compare tiny --max-depths 0.5,0.7 --out " + out.string(), dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, ::testing::HasSubstr("| polygon | 0.5 |"));
  EXPECT_THAT(r.out, ::testing::HasSubstr("wrote " + (out / "comparison.md").string()));
  for (const char* file : {"comparison.md", "comparison.csv", "comparison.json",
                           "pr_tiny_d0.50.png", "pr_tiny_d0.70.png", "precision_vs_depth_tiny.png",
                           "recall_vs_depth_tiny.png", "balanced_precision_vs_depth_tiny.png"}) {
    ASSERT_TRUE(std::filesystem::exists(out / file)) << file;
  }
  for (const char* png : {"pr_tiny_d0.50.png", "recall_vs_depth_tiny.png"}) {
    EXPECT_EQ(test::readText(out / png).substr(0, 8), "\x89PNG\r\n\x1a\n") << png;
  }
  const auto rows = csvRows(test::readText(out / "comparison.csv"));
  ASSERT_EQ(rows.size(), 4u);  // two rows per method
  std::map<std::string, int> per_method;
  for (const auto& row : rows) ++per_method[row.at("method")];
  EXPECT_EQ(per_method["polygon"], 2);
  EXPECT_EQ(per_method["voxel"], 2);
  const auto j = nlohmann::json::parse(test::readText(out / "comparison.json"));
  ASSERT_EQ(j["runs"].size(), 4u);
  // Every figure equals what `evaluate` says of the same run's pairs at the same max depth.
  for (const auto& row : rows) {
    const auto eval =
        run("evaluate " + (out / "data" / "tiny").string() + " --csv --pairs " +
                (out / row.at("pairs_file")).string() + " --max-depth " + row.at("max_depth_m"),
            dir);
    ASSERT_EQ(eval.exit_code, 0) << eval.err;
    std::size_t checked = 0;
    for (const auto& m : csvRows(eval.out)) {
      const std::string& name = m.at("metric");
      if (name.rfind("class.", 0) == 0) continue;
      EXPECT_EQ(row.at(name), m.at("value")) << name << " of " << row.at("pairs_file");
      ++checked;
    }
    EXPECT_GT(checked, 20u);
    EXPECT_GT(std::stod(row.at("peak_rss_mib")), 1.0);
  }
  // A second run into the same folder needs --force; a study of one depth draws no charts
  // against depth.
  EXPECT_EQ(run("compare tiny --out " + out.string(), dir).exit_code, 1);
  r = run("compare tiny --methods voxel --carve both --out " + out.string() + " --force", dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(csvRows(test::readText(out / "comparison.csv")).size(), 2u);
  EXPECT_FALSE(std::filesystem::exists(out / "recall_vs_depth_tiny.png"));
}

TEST(Cli, CompareRejectsBadStudiesWithOneLineAndNoOutput) {
  TempDir dir;
  const auto out = dir / "study";
  test::writeText(dir / "bad.yaml", "datasets: [{preset: tiny}]\nmax_depths: [0.5]\n");
  test::writeText(dir / "twice.yaml", "datasets: [{preset: tiny}]\nmethods: [voxel, voxel]\n");
  test::writeText(dir / "badmine.yaml", "voxel:\n  voxel_size: 0.02\n");
  // A session without ground truth cannot be compared.
  test::SessionFiles files = test::validSessionFiles();
  files.detections_csv =
      "detection_id,frame_id,x_min,y_min,x_max,y_max,score,label\n"
      "0,0,100,200,150,260,0.9,sock\n"
      "1,1,110,205,165,270,0.8,sock\n";
  test::writeSessionFiles(dir / "no_truth", files);
  for (const auto& [args, message] : std::vector<std::pair<std::string, std::string>>{
           {"tiny --max-depths 0.5,abc", "option --max-depths: malformed number (abc)"},
           {"tiny --max-depths 1:0:0.1", "stop is below its start"},
           {"tiny --methods voxel,lidar", "must be polygon or voxel (lidar)"},
           {"tiny --carve sometimes", "option --carve"},
           {"tiny --clutter messy", "clutter must be"},
           {"nowhere", "nowhere: no such dataset folder, nor a simulator preset"},
           {"--config " + (dir / "bad.yaml").string(), "bad.yaml:2: unknown key"},
           {"--config " + (dir / "twice.yaml").string(), "listed twice"},
           {"tiny --mine-config " + (dir / "badmine.yaml").string(), "badmine.yaml:2: unknown"},
           {(dir / "no_truth").string(), "no ground truth to compare against"},
           {"", "name a dataset"}}) {
    const Result r = run("compare " + args + " --out " + out.string(), dir);
    EXPECT_EQ(r.exit_code, 1) << args << r.err;
    EXPECT_THAT(r.err, ::testing::HasSubstr(message)) << args;
    EXPECT_EQ(lines(r.err), 1u) << r.err;
    EXPECT_FALSE(std::filesystem::exists(out)) << args;
  }
  // A failure in a file compare wrote itself (here the simulated home's trajectory, too far
  // out for 0.1 mm voxels) names it by its place in the output, not by the staging folder
  // that the failure removes.
  const Result r =
      run("compare tiny --methods voxel --voxel-sizes 0.0001 --out " + out.string(), dir);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err,
              ::testing::HasSubstr(
                  "error: " + (out / "data" / "tiny" / "home_0001" / "trajectory.txt").string() +
                  ": the camera of frame"));
  EXPECT_THAT(r.err, ::testing::HasSubstr("(in the output, not written)"));
  EXPECT_THAT(r.err, ::testing::Not(::testing::HasSubstr(".tmp-")));
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(Cli, MineMethodFlagOverridesTheConfig) {
  TempDir dir;
  ASSERT_EQ(run("simulate --preset tiny --no-plot --out " + (dir / "sim").string(), dir).exit_code,
            0);
  test::writeText(dir / "c.yaml", "method: polygon\n");
  const Result r = run("mine " + (dir / "sim").string() + " --config " + (dir / "c.yaml").string() +
                           " --method voxel --no-maps --out " + (dir / "m").string(),
                       dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, ::testing::HasSubstr("with voxel matching"));
}

TEST(Cli, KittiCalibrationDoesNotFailThePublishedOneAndFailsOneDegreeOfPitch) {
  const auto root = test::sharedKitti();
  if (root.empty()) GTEST_SKIP() << "shared KITTI data not present";
  TempDir dir;
  const std::string config =
      (std::filesystem::path(VOXMATCH_SOURCE_DIR) / "configs" / "kitti_calibration.yaml").string();
  const std::string check =
      " --config " + config +
      " --max-depth 30 --no-floor-residual --no-drift-model --guided-rounds 0 --check --axes "
      "rotation --json";
  const auto calibrate = [&](const std::string& name, const std::string& perturbation) {
    const auto data = dir / name;
    EXPECT_EQ(run("import-kitti " + root.string() + " --sequence 0001 --static-only --out " +
                      data.string() + perturbation,
                  dir)
                  .exit_code,
              0);
    return run("calibrate " + (data / "kitti_0001").string() + check, dir);
  };
  const auto delta = [](const nlohmann::json& j, int axis) {
    return j["axes"][axis]["delta"].get<double>();
  };
  // As published: not FAILed (the objects' spread in yaw may leave it INCONCLUSIVE).
  const Result published = calibrate("published", "");
  ASSERT_NE(published.exit_code, 3) << published.out << published.err;
  const auto p = nlohmann::json::parse(published.out);
  EXPECT_NE(p["verdict"], "FAIL");
  EXPECT_EQ(p["axes"][3]["status"], "not checked");
  EXPECT_LT(std::abs(delta(p, 1)), 0.5);
  EXPECT_LT(std::abs(delta(p, 2)), 0.5);
  ASSERT_FALSE(p["landmark_details"].empty());
  EXPECT_TRUE(p["landmark_details"][0]["pull"].contains("yaw"));
  EXPECT_EQ(p["landmark_details"][0]["episode"], "kitti_0001");
  // One degree of pitch added to the logged extrinsic: FAIL on pitch, about 1° back.
  const Result pitched = calibrate("pitched", " --perturb-rotation 0,1,0");
  ASSERT_EQ(pitched.exit_code, 3) << pitched.out << pitched.err;
  const auto q = nlohmann::json::parse(pitched.out);
  EXPECT_EQ(q["axes"][1]["status"], "fail");
  EXPECT_NEAR(delta(q, 1), -1.0, 0.4);
  // One degree of yaw: found about 1° back, and not PASSed.
  const Result yawed = calibrate("yawed", " --perturb-rotation 0,0,1");
  const auto y = nlohmann::json::parse(yawed.out);
  EXPECT_NE(y["verdict"], "PASS");
  EXPECT_NEAR(delta(y, 2), -1.0, 0.4);
}

TEST(Cli, TracksTheKittiSampleAndExplainsItsWrongPairs) {
  TempDir dir;
  const auto data = dir / "k";
  ASSERT_EQ(
      run("import-kitti " + test::kittiExample().string() + " --static-only --out " + data.string(),
          dir)
          .exit_code,
      0);
  const std::string road =
      (std::filesystem::path(VOXMATCH_SOURCE_DIR) / "configs" / "kitti_road.yaml").string();
  const auto mine = [&](const std::string& flags, const std::string& out) {
    return run("mine " + data.string() + " --method voxel --config " + road +
                   " --max-depth 30 --no-maps --out " + (dir / out).string() + flags,
               dir);
  };
  ASSERT_EQ(mine(" --no-track", "plain").exit_code, 0);
  const Result tracked = mine(" --track", "tracked");
  ASSERT_EQ(tracked.exit_code, 0) << tracked.err;
  const auto evaluate = [&](const std::string& out) {
    const Result r =
        run("evaluate " + data.string() + " --pairs " + (dir / out / "pairs.csv").string() +
                " --max-depth 30 --json --explain --same-place 1",
            dir);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return nlohmann::json::parse(r.out);
  };
  const auto plain = evaluate("plain");
  const auto with_tracks = evaluate("tracked");
  // Tracks lift the high-precision operating point on this sequence.
  EXPECT_GT(with_tracks["recall_at_precision"].get<double>(),
            plain["recall_at_precision"].get<double>() + 0.2);
  for (const auto& j : {plain, with_tracks}) {
    const auto& causes = j["wrong_pairs_by_cause"];
    ASSERT_EQ(causes["causes"].size(), 5u);
    std::size_t sum = 0;
    for (const auto& c : causes["causes"]) sum += c["pairs"].get<std::size_t>();
    EXPECT_EQ(sum, causes["wrong_pairs"].get<std::size_t>());
    EXPECT_EQ(causes["wrong_pairs"].get<std::size_t>(),
              j["pairs"].get<std::size_t>() - j["right_pairs"].get<std::size_t>());
  }
  // Bad tracking options: one line naming the option, no output.
  const Result support = mine(" --track --track-support 0", "bad1");
  EXPECT_EQ(support.exit_code, 1);
  EXPECT_THAT(support.err, ::testing::HasSubstr("option --track-support: must be in (0, 1] (0)"));
  EXPECT_EQ(lines(support.err), 1u);
  const Result both = mine(" --track --no-track", "bad2");
  EXPECT_EQ(both.exit_code, 1);
  test::writeText(dir / "bad.yaml", "voxel:\n  track: maybe\n");
  const Result yaml = run("mine " + data.string() + " --method voxel --config " +
                              (dir / "bad.yaml").string() + " --out " + (dir / "bad3").string(),
                          dir);
  EXPECT_EQ(yaml.exit_code, 1);
  EXPECT_THAT(yaml.err, ::testing::HasSubstr("bad.yaml:2"));
  EXPECT_THAT(yaml.err, ::testing::HasSubstr("maybe"));
  const Result explain =
      run("evaluate " + data.string() + " --pairs " + (dir / "plain" / "pairs.csv").string() +
              " --explain --same-place -1",
          dir);
  EXPECT_EQ(explain.exit_code, 1);
  EXPECT_THAT(explain.err, ::testing::HasSubstr("same_place_m"));
  for (const char* out : {"bad1", "bad2", "bad3"}) EXPECT_FALSE(std::filesystem::exists(dir / out));
}

TEST(Cli, PlotDrawsColumnsOfATableAndRejectsBadOnesWithOneLine) {
  TempDir dir;
  test::writeText(dir / "study.csv",
                  "positives,labels,top1\nvoxel,1,0.3\nvoxel,100,0.5\nnone,1,0.2\nnone,100,n/a\n");
  const std::string table = (dir / "study.csv").string();
  const std::string chart = (dir / "chart.png").string();
  Result r = run("plot " + table +
                     " --x labels --y top1 --series positives --where positives=voxel"
                     " --out " +
                     chart,
                 dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, ::testing::HasSubstr("(1 series, 2 points)"));
  const std::string png = test::readText(dir / "chart.png");
  EXPECT_EQ(png.substr(1, 3), "PNG");
  std::filesystem::remove(dir / "chart.png");
  for (const auto& [options, message] : std::vector<std::pair<std::string, std::string>>{
           {" --x labels --y accuracy", "study.csv:1"},
           {" --x labels --y top1", "study.csv:5: top1: malformed number (n/a)"},
           {" --x labels --y top1 --where positives=truth", "no row passes the filters"},
           {" --x labels --y top1 --where =voxel", "--where"},
           {" --x labels --y top1 --y-range 1:0", "y range"}}) {
    r = run("plot " + table + options + " --out " + chart, dir);
    EXPECT_EQ(r.exit_code, 1) << options;
    EXPECT_THAT(r.err, ::testing::HasSubstr(message)) << options;
    EXPECT_EQ(lines(r.err), 1u) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "chart.png")) << options;
  }
  EXPECT_NE(
      run("plot " + (dir / "missing.csv").string() + " --x a --y b --out " + chart, dir).exit_code,
      0);
}

TEST(Cli, BadOptionsAreRejected) {
  TempDir dir;
  EXPECT_EQ(run("info", dir).exit_code, 2);
  EXPECT_EQ(run("no-such-command", dir).exit_code, 2);
  EXPECT_EQ(run("info --frobnicate x", dir).exit_code, 2);
  const Result poses = run("import-kitti " + test::kittiExample().string() + " --out " +
                               (dir / "o").string() + " --poses gps",
                           dir);
  EXPECT_EQ(poses.exit_code, 1);
  EXPECT_THAT(poses.err, ::testing::HasSubstr("option --poses: must be oxts or orbslam3 (gps)"));
  const Result size = run("import-kitti " + test::kittiExample().string() + " --out " +
                              (dir / "o").string() + " --image-size 12x",
                          dir);
  EXPECT_EQ(size.exit_code, 1);
  EXPECT_THAT(size.err, ::testing::HasSubstr("--image-size"));
  const Result small = run("import-kitti " + test::kittiExample().string() + " --out " +
                               (dir / "o").string() + " --image-size 100x100",
                           dir);
  EXPECT_EQ(small.exit_code, 1);
  EXPECT_THAT(small.err, ::testing::HasSubstr("invalid camera for image size 100x100"));
  const Result fraction =
      run("info --max-box-outside-fraction -2 " + test::kittiExample().string(), dir);
  EXPECT_EQ(fraction.exit_code, 1);
  EXPECT_THAT(fraction.err, ::testing::HasSubstr("max_box_outside_fraction"));
  EXPECT_FALSE(std::filesystem::exists(dir / "o"));
  EXPECT_EQ(run("--help", dir).exit_code, 0);
}

}  // namespace
}  // namespace voxmatch
