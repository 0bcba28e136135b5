#pragma once
// --perturb-rotation R,P,Y and --perturb-translation X,Y,Z, shared by `simulate` (the true
// mounting differs from the logged one) and `import-kitti` (the logged one differs from the
// published one).

#include <string>
#include <vector>

#include "voxmatch/core/error.hpp"
#include "voxmatch/sim/simulator.hpp"

namespace voxmatch::cli {

/// The perturbation the two options give (an empty option: no change on those axes).
/// Throws OptionError naming the option when one does not hold exactly three numbers, and
/// as ExtrinsicPerturbation::validate() for values out of range.
[[nodiscard]] inline sim::ExtrinsicPerturbation perturbationFromOptions(
    const std::vector<double>& rotation_deg, const std::vector<double>& translation_m) {
  const auto triple = [](const std::vector<double>& v, const char* option) {
    if (v.size() != 3) {
      throw OptionError(option, "expects three comma-separated numbers",
                        std::to_string(v.size()) + " given");
    }
    return Eigen::Vector3d(v[0], v[1], v[2]);
  };
  sim::ExtrinsicPerturbation p;
  if (!rotation_deg.empty()) p.rotation_deg = triple(rotation_deg, "--perturb-rotation");
  if (!translation_m.empty()) p.translation_m = triple(translation_m, "--perturb-translation");
  p.validate();
  return p;
}

}  // namespace voxmatch::cli
