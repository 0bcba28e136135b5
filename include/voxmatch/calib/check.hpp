#pragma once
// The calibration check: a verdict on a logged (nominal) extrinsic from its refinement.
//
// Per axis: `unobservable` when the refinement held it; `uncertain` when its 1σ exceeds the
// tolerance (the data cannot tell); `fail` when the estimate differs from the nominal by more
// than the tolerance; `pass` otherwise. The verdict is FAIL when any axis fails, else
// INCONCLUSIVE when any axis is unobservable or uncertain (or there is no estimate: too few
// objects), else PASS.

#include <array>
#include <string>
#include <vector>

#include "voxmatch/calib/extrinsic_refiner.hpp"

namespace voxmatch::calib {

struct CheckOptions {
  double tolerance_deg = 0.5;  ///< per rotation axis
  double tolerance_m = 0.02;   ///< per translation axis

  /// Throws OptionError naming the field when a tolerance is not positive and finite.
  void validate() const;
};

enum class Verdict { kPass, kFail, kInconclusive };
[[nodiscard]] const char* toString(Verdict v);

enum class AxisStatus { kPass, kFail, kUncertain, kUnobservable };
[[nodiscard]] const char* toString(AxisStatus s);

struct CheckResult {
  Verdict verdict = Verdict::kInconclusive;
  std::array<AxisStatus, 6> axes{};  ///< roll, pitch, yaw, x, y, z (kAxisNames)
  std::vector<std::string> failed_axes;
  std::vector<std::string> undetermined_axes;  ///< unobservable or uncertain
  std::string reason;                          ///< one line explaining the verdict
};

/// Validates the options.
[[nodiscard]] CheckResult checkCalibration(const RefinementResult& refinement,
                                           const CheckOptions& options);

}  // namespace voxmatch::calib
