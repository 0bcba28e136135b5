#include "voxmatch/calib/check.hpp"

#include <algorithm>
#include <cmath>

#include "voxmatch/core/error.hpp"
#include "voxmatch/io/text.hpp"

namespace voxmatch::calib {

void CheckOptions::validate() const {
  if (!std::isfinite(tolerance_deg) || !(tolerance_deg > 0.0)) {
    throw OptionError("tolerance_deg", "must be positive", io::formatDouble(tolerance_deg));
  }
  if (!std::isfinite(tolerance_m) || !(tolerance_m > 0.0)) {
    throw OptionError("tolerance_m", "must be positive", io::formatDouble(tolerance_m));
  }
  if (std::none_of(axes.begin(), axes.end(), [](bool b) { return b; })) {
    throw OptionError("axes", "check at least one axis");
  }
}

std::array<bool, 6> parseAxes(const std::string& text, const std::string& option) {
  std::array<bool, 6> axes{};
  for (const std::string_view name_view : io::splitCommas(text)) {
    const std::string name(name_view);
    bool known = false;
    for (std::size_t i = 0; i < 6; ++i) {
      if (name == kAxisNames[i] || (name == "rotation" && i < 3) ||
          (name == "translation" && i >= 3)) {
        axes[i] = true;
        known = true;
      }
    }
    if (!known) {
      throw OptionError(option, "axes are roll, pitch, yaw, x, y, z, rotation, translation", name);
    }
  }
  return axes;
}

const char* toString(Verdict v) {
  switch (v) {
    case Verdict::kPass:
      return "PASS";
    case Verdict::kFail:
      return "FAIL";
    case Verdict::kInconclusive:
      return "INCONCLUSIVE";
  }
  return "INCONCLUSIVE";
}

const char* toString(AxisStatus s) {
  switch (s) {
    case AxisStatus::kPass:
      return "pass";
    case AxisStatus::kFail:
      return "fail";
    case AxisStatus::kUncertain:
      return "uncertain";
    case AxisStatus::kUnobservable:
      return "unobservable";
    case AxisStatus::kNotChecked:
      return "not checked";
  }
  return "uncertain";
}

CheckResult checkCalibration(const RefinementResult& r, const CheckOptions& o) {
  o.validate();
  CheckResult c;
  if (!r.ok()) {
    for (std::size_t i = 0; i < 6; ++i) {
      c.axes[i] = o.axes[i] ? AxisStatus::kUncertain : AxisStatus::kNotChecked;
      if (o.axes[i]) c.undetermined_axes.emplace_back(kAxisNames[i]);
    }
    c.reason = "no estimate: " + r.failure;
    return c;
  }
  for (std::size_t i = 0; i < 6; ++i) {
    const double tolerance = i < 3 ? o.tolerance_deg : o.tolerance_m;
    if (!o.axes[i]) {
      c.axes[i] = AxisStatus::kNotChecked;
    } else if (r.held[i] || !r.delta[i]) {
      c.axes[i] = AxisStatus::kUnobservable;
    } else if (!r.sigma[i] || *r.sigma[i] > tolerance) {
      c.axes[i] = AxisStatus::kUncertain;
    } else if (std::abs(*r.delta[i]) > tolerance) {
      c.axes[i] = AxisStatus::kFail;
    } else {
      c.axes[i] = AxisStatus::kPass;
    }
    if (c.axes[i] == AxisStatus::kFail) c.failed_axes.emplace_back(kAxisNames[i]);
    if (c.axes[i] == AxisStatus::kUncertain || c.axes[i] == AxisStatus::kUnobservable) {
      c.undetermined_axes.emplace_back(kAxisNames[i]);
    }
  }
  const auto join = [](const std::vector<std::string>& names) {
    std::string out;
    for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
    return out;
  };
  if (!c.failed_axes.empty()) {
    c.verdict = Verdict::kFail;
    c.reason = "outside tolerance on " + join(c.failed_axes);
  } else if (!c.undetermined_axes.empty()) {
    c.verdict = Verdict::kInconclusive;
    c.reason = "within tolerance where observable; cannot determine " + join(c.undetermined_axes);
  } else {
    c.verdict = Verdict::kPass;
    c.reason = std::all_of(o.axes.begin(), o.axes.end(), [](bool b) { return b; })
                   ? "every axis within tolerance"
                   : "every checked axis within tolerance";
  }
  return c;
}

}  // namespace voxmatch::calib
