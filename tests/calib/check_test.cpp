#include "voxmatch/calib/check.hpp"

#include <gtest/gtest.h>

#include "voxmatch/core/error.hpp"

namespace voxmatch::calib {
namespace {

// Every axis estimated: 0.1° / 0.5 cm from nominal, 1σ 0.05° / 0.2 cm.
RefinementResult estimated() {
  RefinementResult r;
  for (int i = 0; i < 6; ++i) {
    r.delta[i] = i < 3 ? 0.1 : 0.005;
    r.sigma[i] = i < 3 ? 0.05 : 0.002;
  }
  r.landmarks = 10;
  return r;
}

TEST(Check, PassesWhenEveryAxisIsWithinTolerance) {
  const CheckResult c = checkCalibration(estimated(), {});
  EXPECT_EQ(c.verdict, Verdict::kPass);
  for (const AxisStatus s : c.axes) EXPECT_EQ(s, AxisStatus::kPass);
  EXPECT_STREQ(toString(c.verdict), "PASS");
}

TEST(Check, FailsNamingTheAxesOutsideTolerance) {
  RefinementResult r = estimated();
  r.delta[1] = -0.8;  // pitch, degrees
  r.delta[3] = 0.03;  // x, metres
  const CheckResult c = checkCalibration(r, {});
  EXPECT_EQ(c.verdict, Verdict::kFail);
  EXPECT_EQ(c.failed_axes, (std::vector<std::string>{"pitch", "x"}));
  EXPECT_EQ(c.reason, "outside tolerance on pitch, x");
  // A looser tolerance passes the same estimate.
  EXPECT_EQ(checkCalibration(r, {1.0, 0.05}).verdict, Verdict::kPass);
}

TEST(Check, HeldOrUncertainAxesAreInconclusiveUnlessAnotherFails) {
  RefinementResult r = estimated();
  r.held[0] = true;
  r.delta[0].reset();
  r.sigma[0].reset();
  r.sigma[5] = 0.05;  // z: 5 cm 1σ against a 2 cm tolerance
  CheckResult c = checkCalibration(r, {});
  EXPECT_EQ(c.verdict, Verdict::kInconclusive);
  EXPECT_EQ(c.axes[0], AxisStatus::kUnobservable);
  EXPECT_EQ(c.axes[5], AxisStatus::kUncertain);
  EXPECT_EQ(c.undetermined_axes, (std::vector<std::string>{"roll", "z"}));
  r.delta[2] = 2.0;  // yaw fails: that is known whatever roll is
  c = checkCalibration(r, {});
  EXPECT_EQ(c.verdict, Verdict::kFail);
  EXPECT_EQ(c.failed_axes, (std::vector<std::string>{"yaw"}));
}

TEST(Check, AxesLeftOutAreNotCheckedAndDoNotMakeItInconclusive) {
  RefinementResult r = estimated();
  for (std::size_t i = 3; i < 6; ++i) {  // translation held, as on a road rig
    r.held[i] = true;
    r.delta[i].reset();
    r.sigma[i].reset();
  }
  EXPECT_EQ(checkCalibration(r, {}).verdict, Verdict::kInconclusive);
  CheckOptions rotation;
  rotation.axes = parseAxes("rotation", "--axes");
  CheckResult c = checkCalibration(r, rotation);
  EXPECT_EQ(c.verdict, Verdict::kPass);
  EXPECT_EQ(c.reason, "every checked axis within tolerance");
  EXPECT_EQ(c.axes[4], AxisStatus::kNotChecked);
  EXPECT_STREQ(toString(c.axes[4]), "not checked");
  EXPECT_TRUE(c.undetermined_axes.empty());
  r.delta[2] = 1.0;  // yaw
  c = checkCalibration(r, rotation);
  EXPECT_EQ(c.verdict, Verdict::kFail);
  // A failing axis that is not checked does not fail the check.
  rotation.axes = parseAxes("roll,pitch", "--axes");
  EXPECT_EQ(checkCalibration(r, rotation).verdict, Verdict::kPass);
}

TEST(Check, ParseAxesNamesAxesAndGroups) {
  EXPECT_EQ(parseAxes("roll,pitch,yaw,x,y,z", "a"),
            (std::array<bool, 6>{true, true, true, true, true, true}));
  EXPECT_EQ(parseAxes("translation", "a"),
            (std::array<bool, 6>{false, false, false, true, true, true}));
  EXPECT_EQ(parseAxes("yaw,z", "a"), (std::array<bool, 6>{false, false, true, false, false, true}));
  for (const char* bad : {"", "heading", "roll,", "roll,,yaw"}) {
    EXPECT_THROW((void)parseAxes(bad, "--axes"), OptionError) << bad;
  }
  CheckOptions none;
  none.axes.fill(false);
  EXPECT_THROW(none.validate(), OptionError);
}

TEST(Check, NoEstimateIsInconclusive) {
  RefinementResult r;
  r.failure = "too few objects: 1 landmarks";
  const CheckResult c = checkCalibration(r, {});
  EXPECT_EQ(c.verdict, Verdict::kInconclusive);
  EXPECT_EQ(c.reason, "no estimate: too few objects: 1 landmarks");
  EXPECT_EQ(c.undetermined_axes.size(), 6u);
}

TEST(Check, RejectsBadTolerances) {
  EXPECT_THROW(checkCalibration(estimated(), {0.0, 0.02}), OptionError);
  EXPECT_THROW(checkCalibration(estimated(), {0.5, -1.0}), OptionError);
}

}  // namespace
}  // namespace voxmatch::calib
