#pragma once
// The calibration check: a verdict on a logged (nominal) extrinsic from its refinement.
//
// Per axis: `unobservable` when the refinement held it; `uncertain` when its 1σ
// (RefinementResult::sigma: the covariance's or the jackknife's, whichever is larger, with the
// model-error term) exceeds the tolerance (the data cannot tell); `fail` when the estimate differs
// from the nominal by more than the tolerance; `pass` otherwise. The verdict is FAIL when any axis
// fails, else INCONCLUSIVE when any axis is unobservable or uncertain (or there is no estimate: too
// few objects), else PASS. Axes left out of CheckOptions::axes are reported `not checked` and do
// not count (a road rig's translation, for instance, is not observable from landmarks tens of
// metres away: check its rotation alone).

#include <array>
#include <string>
#include <vector>

#include "voxmatch/calib/extrinsic_refiner.hpp"

namespace voxmatch::calib {

struct CheckOptions {
  double tolerance_deg = 0.5;  ///< per rotation axis
  double tolerance_m = 0.02;   ///< per translation axis
  /// The axes the verdict covers (roll, pitch, yaw, x, y, z); at least one.
  std::array<bool, 6> axes = {true, true, true, true, true, true};

  /// Throws OptionError naming the field when a tolerance is not positive and finite, or no
  /// axis is checked.
  void validate() const;
};

enum class Verdict { kPass, kFail, kInconclusive };
[[nodiscard]] const char* toString(Verdict v);

enum class AxisStatus { kPass, kFail, kUncertain, kUnobservable, kNotChecked };
[[nodiscard]] const char* toString(AxisStatus s);

struct CheckResult {
  Verdict verdict = Verdict::kInconclusive;
  std::array<AxisStatus, 6> axes{};  ///< roll, pitch, yaw, x, y, z (kAxisNames)
  std::vector<std::string> failed_axes;
  std::vector<std::string> undetermined_axes;  ///< unobservable or uncertain
  std::string reason;                          ///< one line explaining the verdict
};

/// Parses a comma-separated list of axis names (roll, pitch, yaw, x, y, z; `rotation` and
/// `translation` name three each). Throws OptionError naming `option` for an unknown name or an
/// empty list.
[[nodiscard]] std::array<bool, 6> parseAxes(const std::string& text, const std::string& option);

/// Validates the options.
[[nodiscard]] CheckResult checkCalibration(const RefinementResult& refinement,
                                           const CheckOptions& options);

}  // namespace voxmatch::calib
