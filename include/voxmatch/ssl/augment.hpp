#pragma once
// The augmentations of SimCLR-style training, seeded: random resized crop (area 0.2–1 of the
// image, aspect 3/4–4/3), horizontal flip (p 0.5), colour jitter (p 0.8: brightness,
// contrast and saturation each by a factor in [0.6, 1.4], in that order) and grayscale
// (p 0.2). Hue is not jittered.

#include <torch/torch.h>

#include <cstdint>

namespace voxmatch::ssl {

struct AugmentOptions {
  double min_scale = 0.2;  ///< smallest share of the image's area a crop keeps
  double flip = 0.5;
  double jitter = 0.8;
  double jitter_strength = 0.4;  ///< factors in [1 − s, 1 + s]
  double grayscale = 0.2;
  /// Throws OptionError naming the field: probabilities outside [0, 1], a scale outside
  /// (0, 1], a strength outside [0, 1).
  void validate() const;
};

/// One augmented view of a float image [3, H, W] in [0, 1], at out_size × out_size, in [0, 1].
/// Deterministic in `seed`: the same seed gives the same view.
[[nodiscard]] torch::Tensor augment(const torch::Tensor& image, int out_size,
                                    const AugmentOptions& options, std::uint64_t seed);

/// The seed of view `view` (0 or 1) of item `item` in epoch `epoch` of a run seeded `seed`.
[[nodiscard]] std::uint64_t viewSeed(std::uint64_t seed, int epoch, std::int64_t item, int view);

}  // namespace voxmatch::ssl
