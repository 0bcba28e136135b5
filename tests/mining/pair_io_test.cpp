#include "voxmatch/mining/pair_io.hpp"

#include <nlohmann/json.hpp>
#include <sstream>

#include "test_util.hpp"
#include "voxmatch/io/csv.hpp"

namespace voxmatch::mining {
namespace {

using test::TempDir;

// Episode "ep": frames 0, 1, 2; detections 10 (frame 0), 11 (1), 12 (2), 13 (2).
Episode episode() {
  Camera c;
  c.width_px = 100;
  c.height_px = 100;
  c.K << 50, 0, 50, 0, 50, 50, 0, 0, 1;
  std::vector<Frame> frames(3);
  for (int i = 0; i < 3; ++i) {
    frames[static_cast<std::size_t>(i)].id = FrameId(i);
    frames[static_cast<std::size_t>(i)].timestamp_s = i;
    frames[static_cast<std::size_t>(i)].image = "images/" + std::to_string(i) + ".png";
  }
  std::vector<Detection> dets;
  const std::int64_t frame_of[4] = {0, 1, 2, 2};
  for (int i = 0; i < 4; ++i) {
    Detection d;
    d.id = DetectionId(10 + i);
    d.frame_id = FrameId(frame_of[i]);
    d.box_px = {1.0 + i, 2, 3.5 + i, 4};
    d.label = i == 3 ? "shoe" : "sock";
    d.object_id = ObjectId(i == 3 ? 2 : 1);
    dets.push_back(d);
  }
  return Episode("ep", c, frames, dets);
}

PairSet pairs() {
  PairSet s;
  s.method = "polygon";
  s.extra_column = "overlap_area";
  s.episodes = {"ep"};
  Pair a;
  a.anchor = DetectionId(10);
  a.positive = DetectionId(11);
  a.anchor_frame = FrameId(0);
  a.positive_frame = FrameId(1);
  a.score = 0.25;
  a.extra = 0.0125;
  Pair b = a;
  b.anchor = DetectionId(11);
  b.positive = DetectionId(12);
  b.anchor_frame = FrameId(1);
  b.positive_frame = FrameId(2);
  b.score = 0.5;
  s.pairs = {a, b};
  s.normalize();
  return s;
}

TEST(PairsCsv, WriteThenReadIsTheSamePairSet) {
  TempDir dir;
  const std::vector<Episode> episodes = {episode()};
  test::writeText(dir / "pairs.csv", formatPairsCsv(pairs()));
  EXPECT_EQ(test::readText(dir / "pairs.csv"),
            "episode,anchor,positive,anchor_frame,positive_frame,score,method,overlap_area\n"
            "ep,10,11,0,1,0.25,polygon,0.0125\n"
            "ep,11,12,1,2,0.5,polygon,0.0125\n");
  const PairSet back = readPairsCsv(dir / "pairs.csv", episodes);
  EXPECT_EQ(back.pairs, pairs().pairs);
  EXPECT_EQ(back.method, "polygon");
  EXPECT_EQ(back.extra_column, "overlap_area");
}

TEST(PairsCsv, RejectsBadFiles) {
  TempDir dir;
  const std::vector<Episode> episodes = {episode()};
  const std::string header = "episode,anchor,positive,anchor_frame,positive_frame,score,method\n";
  const auto expect = [&](const std::string& rows, const std::string& where,
                          const std::string& what) {
    test::writeText(dir / "pairs.csv", header + rows);
    EXPECT_DATA_ERROR((void)readPairsCsv(dir / "pairs.csv", episodes), "pairs.csv" + where, what);
  };
  expect("other,10,11,0,1,0.5,polygon\n", ":2", "unknown episode (not in the dataset) (other)");
  expect("ep,10,99,0,1,0.5,polygon\n", ":2", "positive: unknown detection in episode ep (99)");
  expect("ep,10,11,0,2,0.5,polygon\n", ":2", "positive_frame: not the detection's frame (1) (2)");
  expect("ep,12,13,2,2,0.5,polygon\n", ":2", "pair within one frame (2)");
  expect("ep,10,11,0,1,1.5,polygon\n", ":2", "score outside [0, 1] (1.5)");
  expect("ep,10,11,0,1,x,polygon\n", ":2", "score: malformed number (x)");
  expect("ep,10,11,0,1,0.5,polygon\nep,11,10,1,0,0.5,polygon\n", ":3",
         "duplicate pair (first on line 2)");
  expect("ep,10,11,0,1,0.5,polygon\nep,11,12,1,2,0.5,voxel\n", ":3", "mixed methods");
  test::writeText(dir / "pairs.csv", "episode,anchor,positive\n");
  EXPECT_DATA_ERROR((void)readPairsCsv(dir / "pairs.csv", episodes), "pairs.csv:1",
                    "missing column (anchor_frame)");
}

TEST(PairsCsv, AShareOfTheDatasetSkipsTheRowsOfOtherEpisodes) {
  TempDir dir;
  const std::vector<Episode> episodes = {episode()};
  const std::string header = "episode,anchor,positive,anchor_frame,positive_frame,score,method\n";
  // Rows of "far" (read elsewhere) are left out; the file's method still comes from its first
  // row, whichever episode holds it.
  test::writeText(dir / "pairs.csv", header +
                                         "far,1,2,0,1,0.9,polygon\n"
                                         "ep,10,11,0,1,0.5,polygon\n"
                                         "far,99,98,5,5,0.1,polygon\n");
  const PairSet set = readPairsCsv(dir / "pairs.csv", episodes, {"far"});
  EXPECT_EQ(set.method, "polygon");
  EXPECT_EQ(set.episodes, (std::vector<std::string>{"ep"}));
  ASSERT_EQ(set.pairs.size(), 1u);
  EXPECT_EQ(set.pairs[0].anchor, DetectionId(10));
  // What does not need the other episode's detections is still checked, at its line.
  const auto expect = [&](const std::string& rows, const std::string& where,
                          const std::string& what) {
    test::writeText(dir / "pairs.csv", header + rows);
    EXPECT_DATA_ERROR((void)readPairsCsv(dir / "pairs.csv", episodes, {"far"}), "pairs.csv" + where,
                      what);
  };
  expect("far,1,2,0,1,1.5,polygon\n", ":2", "score outside [0, 1] (1.5)");
  expect("ep,10,11,0,1,0.5,polygon\nfar,1,2,0,1,0.5,voxel\n", ":3", "mixed methods");
  expect("other,1,2,0,1,0.5,polygon\n", ":2", "unknown episode (not in the dataset) (other)");
  expect("far,x,2,0,1,0.5,polygon\n", ":2", "anchor: malformed integer (x)");
}

TEST(GroupsCsv, EveryDetectionWithItsGroup) {
  const std::vector<Episode> episodes = {episode()};
  EXPECT_EQ(formatGroupsCsv(episodes, pairs()),
            "episode,detection,group\nep,10,0\nep,11,0\nep,12,0\nep,13,1\n");
}

TEST(PositivesJsonl, OneLinePerDetectionWithBothDirections) {
  const std::vector<Episode> episodes = {episode()};
  std::istringstream in(formatPositivesJsonl(episodes, pairs()));
  std::vector<nlohmann::json> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(nlohmann::json::parse(line));
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_EQ(lines[0]["detection"], 10);
  EXPECT_EQ(lines[0]["image"], "images/0.png");
  EXPECT_EQ(lines[0]["box"], nlohmann::json::array({1.0, 2.0, 3.5, 4.0}));
  ASSERT_EQ(lines[1]["positives"].size(), 2u);  // 11 pairs with 12 (0.5) and 10 (0.25)
  EXPECT_EQ(lines[1]["positives"][0]["detection"], 12);
  EXPECT_EQ(lines[1]["positives"][0]["image"], "images/2.png");
  EXPECT_EQ(lines[1]["positives"][1]["detection"], 10);
  EXPECT_EQ(lines[1]["positives"][1]["score"], 0.25);
  EXPECT_TRUE(lines[3]["positives"].empty());
  EXPECT_EQ(lines[3]["label"], "shoe");
}

TEST(PositivesJsonl, CropPathsWhereTheIndexHasThem) {
  TempDir dir;
  const std::vector<Episode> episodes = {episode()};
  const std::string id = episodes[0].id();
  std::filesystem::create_directories(dir / id / "crops");
  for (const char* name : {"10.png", "12.png", "99.png", "x.png"}) {
    test::writeText(dir / id / "crops" / name, "png");
  }
  const std::vector<std::filesystem::path> folders = {dir / id};
  const io::CropIndex crops = io::CropIndex::scan(episodes, folders);
  EXPECT_EQ(crops.size(), 2u);  // 99 is no detection of the episode, x no id
  std::istringstream in(formatPositivesJsonl(episodes, pairs(), &crops));
  std::vector<nlohmann::json> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(nlohmann::json::parse(line));
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_EQ(lines[0]["crop"], id + "/crops/10.png");
  EXPECT_TRUE(lines[1]["crop"].is_null());
  EXPECT_EQ(lines[1]["positives"][0]["crop"], id + "/crops/12.png");
  EXPECT_TRUE(lines[1]["positives"][1].contains("crop"));
  // Without an index every crop is null.
  std::istringstream plain(formatPositivesJsonl(episodes, pairs()));
  std::string first;
  std::getline(plain, first);
  EXPECT_TRUE(nlohmann::json::parse(first)["crop"].is_null());
}

// The lines are the bytes nlohmann::json's dump() gives for the objects pair_io.hpp describes,
// for awkward numbers and strings too.
TEST(PositivesJsonl, TheBytesOfTheJsonObjectsDumped) {
  using nlohmann::json;
  const Episode base = episode();
  std::vector<Frame> frames = base.frames();
  frames[1].image = "images/\"quoted\"\\back slash\u00e9.png";
  frames[2].image.reset();
  std::vector<Detection> dets = base.detections();
  dets[0].box_px = {1e-5, 0.1, 123456789.125, 1e21};
  dets[1].label = "sock \u00e9\t\"tab\"";
  dets[2].box_px = {-0.0, 2.5e-300, 3.0, 4.0};
  const std::vector<Episode> episodes = {Episode("e\"p", base.camera(), frames, dets)};
  PairSet set = pairs();
  set.episodes = {"e\"p"};
  set.pairs[0].score = 1.0 / 3.0;
  set.pairs[1].score = 1e-7;
  const auto box = [](const Box& b) { return json::array({b.x_min, b.y_min, b.x_max, b.y_max}); };
  const auto image = [&](FrameId f) {
    const Frame& frame = episodes[0].frame(f);
    return frame.image ? json(frame.image->generic_string()) : json(nullptr);
  };
  std::string expected;
  for (const Detection& d : dets) {
    json line = {
        {"episode", "e\"p"},          {"detection", d.id.value()}, {"frame", d.frame_id.value()},
        {"image", image(d.frame_id)}, {"crop", nullptr},           {"box", box(d.box_px)},
        {"label", d.label},           {"positives", json::array()}};
    std::vector<std::pair<double, const Detection*>> positives;
    for (const Pair& p : set.pairs) {
      if (p.anchor == d.id || p.positive == d.id) {
        const DetectionId other = p.anchor == d.id ? p.positive : p.anchor;
        for (const Detection& o : dets) {
          if (o.id == other) positives.emplace_back(p.score, &o);
        }
      }
    }
    std::sort(positives.begin(), positives.end(),
              [](const auto& a, const auto& b) { return a.first > b.first; });
    for (const auto& [score, o] : positives) {
      line["positives"].push_back({{"detection", o->id.value()},
                                   {"frame", o->frame_id.value()},
                                   {"image", image(o->frame_id)},
                                   {"crop", nullptr},
                                   {"box", box(o->box_px)},
                                   {"score", score}});
    }
    expected += line.dump() + "\n";
  }
  EXPECT_EQ(formatPositivesJsonl(episodes, set), expected);
}

TEST(MiningOutputs, WrittenTogetherOrNotAtAll) {
  TempDir dir;
  const std::vector<Episode> episodes = {episode()};
  writeMiningOutputs(dir / "out", episodes, pairs(), false);
  for (const char* f : {"pairs.csv", "positives.jsonl", "groups.csv"}) {
    EXPECT_TRUE(std::filesystem::exists(dir / "out" / f)) << f;
  }
  EXPECT_DATA_ERROR(writeMiningOutputs(dir / "out", episodes, pairs(), false), "out",
                    "already exists");
  EXPECT_NO_THROW(writeMiningOutputs(dir / "out", episodes, pairs(), true));
}

// Episode by episode, the streaming writer gives the bytes writeMiningFiles writes at once.
TEST(MiningFilesWriter, EpisodeByEpisodeGivesTheWholeDatasetsFiles) {
  TempDir dir;
  const Episode first = episode();
  const Episode second("ep2", first.camera(), first.frames(), first.detections());
  const std::vector<Episode> episodes = {first, second};
  PairSet whole = pairs();
  whole.episodes = {"ep", "ep2"};
  for (Pair p : pairs().pairs) {
    p.episode = 1;
    p.score = 0.75;
    whole.pairs.push_back(p);
  }
  whole.normalize();
  std::filesystem::create_directories(dir / "whole");
  writeMiningFiles(dir / "whole", episodes, whole);
  std::filesystem::create_directories(dir / "streamed");
  MiningFilesWriter writer(dir / "streamed", whole.extra_column);
  for (std::size_t e = 0; e < episodes.size(); ++e) {
    PairSet one;
    one.method = whole.method;
    one.extra_column = whole.extra_column;
    one.episodes = {episodes[e].id()};
    for (Pair p : pairsOfEpisode(whole, e)) {
      p.episode = 0;
      one.pairs.push_back(p);
    }
    writer.append(formatEpisodeFiles(episodes[e], one));
  }
  writer.close();
  for (const char* file : {"pairs.csv", "positives.jsonl", "groups.csv"}) {
    EXPECT_EQ(test::readText(dir / "streamed" / file), test::readText(dir / "whole" / file))
        << file;
  }
  EXPECT_THROW((void)formatEpisodeFiles(second, pairs()), std::invalid_argument);
}

TEST(MiningFilesWriter, FilesNotClosedAreRemoved) {
  TempDir dir;
  {
    MiningFilesWriter writer(dir.path(), "overlap_area");
    writer.append({"ep,1,2,0,1,0.5,polygon,0.1\n", "{}\n", "ep,1,0\n"});
  }  // destroyed unclosed, as when a later episode fails
  EXPECT_FALSE(std::filesystem::exists(dir / "pairs.csv"));
  EXPECT_FALSE(std::filesystem::exists(dir / "positives.jsonl"));
  EXPECT_FALSE(std::filesystem::exists(dir / "groups.csv"));
  EXPECT_DATA_ERROR(MiningFilesWriter(dir / "missing", ""), "missing/pairs.csv",
                    "cannot create file");
}

}  // namespace
}  // namespace voxmatch::mining
