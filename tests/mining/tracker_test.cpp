#include "voxmatch/mining/tracker.hpp"

#include <gtest/gtest.h>

#include "test_util.hpp"

#include "voxmatch/core/error.hpp"

namespace voxmatch::mining {
namespace {

Camera camera() { return test::pinholeCamera(320); }

struct Boxed {
  std::int64_t frame;
  Box box;
  std::string label = "toy";
};

// An episode of `frames` frames 0.1 s apart (identity poses) with the given boxes.
Episode episodeOf(std::size_t frames, const std::vector<Boxed>& boxes) {
  std::vector<Frame> fs;
  for (std::size_t f = 0; f < frames; ++f) {
    fs.push_back({FrameId(static_cast<std::int64_t>(f)),
                  0.1 * static_cast<double>(f),
                  Eigen::Isometry3d::Identity(),
                  {}});
  }
  std::vector<Detection> dets;
  for (const Boxed& b : boxes) {
    Detection d;
    d.id = DetectionId(static_cast<std::int64_t>(dets.size()));
    d.frame_id = FrameId(b.frame);
    d.box_px = b.box;
    d.label = b.label;
    dets.push_back(d);
  }
  return Episode("e", camera(), fs, dets);
}

Box moved(double dx) { return {100 + dx, 100, 140 + dx, 140}; }

TEST(BoxIou, HandComputed) {
  EXPECT_DOUBLE_EQ(boxIou({0, 0, 2, 2}, {1, 1, 3, 3}), 1.0 / 7.0);
  EXPECT_DOUBLE_EQ(boxIou({0, 0, 2, 2}, {0, 0, 2, 2}), 1.0);
  EXPECT_DOUBLE_EQ(boxIou({0, 0, 2, 2}, {2, 0, 4, 2}), 0.0);  // touching edges
  EXPECT_DOUBLE_EQ(boxIou({0, 0, 0, 2}, {0, 0, 2, 2}), 0.0);  // no area
  EXPECT_DOUBLE_EQ(boxIou({0, 0, 2, 2}, {1, 1, 3, 3}), boxIou({1, 1, 3, 3}, {0, 0, 2, 2}));
}

TEST(Tracker, ThePredictionCarriesAFastBoxAcrossAMissedFrame) {
  // 16 px a frame on a 40 px box: consecutive boxes overlap at IoU 24/56, but two frames
  // apart only at 8/72, below min_iou: only the constant-velocity prediction bridges frame 2.
  const Episode e = episodeOf(5, {{0, moved(0)}, {1, moved(16)}, {3, moved(48)}, {4, moved(64)}});
  ASSERT_LT(boxIou(moved(16), moved(48)), 0.3);
  const auto tracks = trackDetections(e, TrackerOptions{});
  EXPECT_EQ(tracks, (std::vector<std::uint32_t>{0, 0, 0, 0}));
}

TEST(Tracker, ATrackEndsAfterMaxFrameGapFrames) {
  const Episode e = episodeOf(10, {{0, moved(0)}, {4, moved(0)}, {7, moved(0)}});
  TrackerOptions o;
  o.max_frame_gap = 3;
  EXPECT_EQ(trackDetections(e, o), (std::vector<std::uint32_t>{0, 1, 1}));
  o.max_frame_gap = 4;
  EXPECT_EQ(trackDetections(e, o), (std::vector<std::uint32_t>{0, 0, 0}));
}

TEST(Tracker, LabelsAreNeverMixed) {
  const Episode e = episodeOf(2, {{0, moved(0), "cup"}, {1, moved(0), "sock"}});
  EXPECT_EQ(trackDetections(e, TrackerOptions{}), (std::vector<std::uint32_t>{0, 1}));
}

TEST(Tracker, EachTrackTakesItsBestMatchOnce) {
  // Two static objects side by side, 30 px apart; in frame 1 both boxes are listed in the
  // other order. Greedy by IoU keeps each with its own track.
  const Episode e =
      episodeOf(3, {{0, moved(0)}, {0, moved(30)}, {1, moved(31)}, {1, moved(1)}, {2, moved(2)}});
  const auto tracks = trackDetections(e, TrackerOptions{});
  EXPECT_EQ(tracks, (std::vector<std::uint32_t>{0, 1, 1, 0, 0}));
}

TEST(Tracker, TheSameInputGivesTheSameTracks) {
  std::vector<Boxed> boxes;
  for (std::int64_t f = 0; f < 50; ++f) {
    boxes.push_back({f, moved(static_cast<double>(f % 7) * 5)});
    boxes.push_back({f, moved(200 - static_cast<double>(f % 5) * 4)});
  }
  const Episode e = episodeOf(50, boxes);
  EXPECT_EQ(trackDetections(e, TrackerOptions{}), trackDetections(e, TrackerOptions{}));
}

TEST(TrackerOptions, ValidateNamesTheField) {
  TrackerOptions o;
  o.min_iou = 0.0;
  EXPECT_THROW(o.validate(), OptionError);
  o.min_iou = 1.5;
  EXPECT_THROW(o.validate(), OptionError);
  o = {};
  o.max_frame_gap = 0;
  try {
    o.validate();
    ADD_FAILURE() << "expected OptionError";
  } catch (const OptionError& err) {
    EXPECT_NE(std::string(err.what()).find("track_max_frame_gap"), std::string::npos);
  }
  o.max_frame_gap = 1001;
  EXPECT_THROW(o.validate(), OptionError);
}

}  // namespace
}  // namespace voxmatch::mining
