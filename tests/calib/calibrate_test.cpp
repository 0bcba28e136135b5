#include "voxmatch/calib/calibrate.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <mutex>
#include <nlohmann/json.hpp>

#include "test_util.hpp"
#include "voxmatch/core/error.hpp"
#include "voxmatch/sim/simulator.hpp"

namespace voxmatch::calib {
namespace {

// Pairs every two detections of one object (the ground truth), whatever the mounting, and
// records the mounting of every call.
class TruthMiner : public mining::Miner {
 public:
  [[nodiscard]] std::string name() const override { return "truth"; }
  [[nodiscard]] std::string extraColumn() const override { return "none"; }
  [[nodiscard]] mining::EpisodeMining mine(const Episode& episode,
                                           const mining::MineRequest& /*request*/) const override {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      mountings_.push_back(episode.camera().body_from_camera);
    }
    mining::EpisodeMining result;
    std::vector<mining::Pair>& pairs = result.pairs;
    const auto& dets = episode.detections();
    for (std::size_t a = 0; a < dets.size(); ++a) {
      for (std::size_t b = a + 1; b < dets.size(); ++b) {
        if (!dets[a].object_id || dets[a].object_id != dets[b].object_id ||
            dets[a].frame_id == dets[b].frame_id) {
          continue;
        }
        mining::Pair p;
        p.anchor = dets[a].id;
        p.positive = dets[b].id;
        p.anchor_frame = dets[a].frame_id;
        p.positive_frame = dets[b].frame_id;
        p.score = 1.0;
        pairs.push_back(p);
      }
    }
    return result;
  }
  [[nodiscard]] std::vector<Eigen::Isometry3d> mountings() const { return mountings_; }

 private:
  mutable std::mutex mutex_;
  mutable std::vector<Eigen::Isometry3d> mountings_;
};

// A tiny simulated home whose camera is really mounted 2° off in yaw, on poses that do not
// drift.
sim::SimulatedHome bumpedHome() {
  sim::SimulatorOptions o = sim::SimulatorOptions::preset(sim::Preset::kTiny);
  o.perturbation.rotation_deg = {0.0, 0.0, 2.0};
  o.pose_noise.drift_fraction = 0.0;
  return sim::simulateHome(o, 0);
}

TEST(Calibrate, WithMountingChangesOnlyTheExtrinsic) {
  const sim::SimulatedHome home = bumpedHome();
  const Eigen::Isometry3d other = home.true_camera.body_from_camera;
  const std::vector<Episode> moved = withMounting({&home.episode, 1}, other);
  ASSERT_EQ(moved.size(), 1u);
  EXPECT_TRUE(moved[0].camera().body_from_camera.isApprox(other));
  EXPECT_EQ(moved[0].camera().K, home.episode.camera().K);
  EXPECT_EQ(moved[0].id(), home.episode.id());
  EXPECT_EQ(moved[0].detections().size(), home.episode.detections().size());
  EXPECT_EQ(moved[0].frames().size(), home.episode.frames().size());
  const std::vector<Episode> both = {home.episode, moved[0]};
  EXPECT_EQ(firstCameraMismatch({&home.episode, 1}), std::nullopt);
  EXPECT_EQ(firstCameraMismatch(both), std::optional<std::size_t>(1));
  const TruthMiner miner;
  EXPECT_DATA_ERROR((void)calibrate(both, miner, {}), home.episode.id(),
                    "every episode must share one camera");
}

TEST(Calibrate, OptionsAreValidated) {
  const auto rejects = [](const CalibrationOptions& o, const std::string& option) {
    try {
      o.validate();
      ADD_FAILURE() << "accepted";
    } catch (const OptionError& e) {
      EXPECT_EQ(e.option(), option);
    }
  };
  CalibrationOptions o;
  EXPECT_NO_THROW(o.validate());
  o.rounds = 0;
  rejects(o, "rounds");
  o = {};
  o.converged_deg = std::nan("");
  rejects(o, "converged_deg");
  o = {};
  o.threads = -1;
  rejects(o, "threads");
  o = {};
  o.check.tolerance_deg = 0.0;
  rejects(o, "tolerance_deg");
}

TEST(Calibrate, AlternatesMiningWithTheCurrentEstimateUntilItSettlesAndFindsTheBump) {
  const sim::SimulatedHome home = bumpedHome();
  const TruthMiner miner;
  CalibrationOptions o;
  o.refiner.model_drift = false;
  o.rounds = 4;
  std::vector<std::pair<int, std::string>> said;
  const CalibrationReport report =
      calibrate({&home.episode, 1}, miner, o,
                [&](int round, const std::string& what) { said.emplace_back(round, what); });
  ASSERT_TRUE(report.refinement.ok()) << report.refinement.failure;
  // One mining per round: the first with the logged mounting, each later one with the
  // estimate of the round before, the last of which moved less than the convergence bound.
  const auto mountings = miner.mountings();
  ASSERT_EQ(mountings.size(), static_cast<std::size_t>(report.rounds));
  ASSERT_GE(report.rounds, 2);
  EXPECT_TRUE(mountings.front().isApprox(home.episode.camera().body_from_camera));
  EXPECT_FALSE(mountings[1].isApprox(mountings[0], 1e-6));
  if (report.rounds < o.rounds) {
    EXPECT_LT(rotationDeltaBody(mountings.back(), report.refinement.refined).norm() * 180 / M_PI,
              o.converged_deg);
  }
  EXPECT_EQ(said.front(), std::make_pair(1, std::string("mining")));
  EXPECT_EQ(said[1], std::make_pair(1, std::string("refining")));
  EXPECT_EQ(said.back().first, report.rounds);
  // The 2° of yaw come back, and the check fails on yaw.
  ASSERT_TRUE(report.refinement.delta[2].has_value());
  EXPECT_NEAR(*report.refinement.delta[2], 2.0, 0.3);
  EXPECT_EQ(report.check.verdict, Verdict::kFail);
  EXPECT_EQ(report.check.axes[2], AxisStatus::kFail);
  // Reports: the JSON carries the same figures, the text the verdict line when asked.
  const ReportContext context{"home", "truth", true, std::nullopt};
  const auto j = nlohmann::json::parse(reportJson(report, o, context));
  EXPECT_EQ(j["rounds"], report.rounds);
  EXPECT_EQ(j["verdict"], "FAIL");
  EXPECT_EQ(j["axes"][2]["delta"].get<double>(), *report.refinement.delta[2]);
  const std::string text = reportText(report, o, context);
  EXPECT_EQ(text.rfind("calibration of home from truth associations: ", 0), 0u);
  EXPECT_NE(text.find("FAIL"), std::string::npos);
}

TEST(Calibrate, NoEstimateIsReportedNotThrown) {
  const sim::SimulatedHome home = bumpedHome();
  const std::vector<Detection> none;
  const Episode empty(home.episode.id(), home.episode.camera(), home.episode.frames(), none);
  const TruthMiner miner;
  const CalibrationReport report = calibrate({&empty, 1}, miner, {});
  EXPECT_FALSE(report.refinement.ok());
  EXPECT_EQ(report.rounds, 1);
  EXPECT_EQ(report.check.verdict, Verdict::kInconclusive);
  const ReportContext context{"home", "truth", false, std::nullopt};
  EXPECT_NE(reportText(report, {}, context).find("no estimate: "), std::string::npos);
  const auto j = nlohmann::json::parse(reportJson(report, {}, context));
  EXPECT_EQ(j["estimate"], false);
  EXPECT_TRUE(j.contains("failure"));
  EXPECT_FALSE(j.contains("verdict"));
}

}  // namespace
}  // namespace voxmatch::calib
