#include "voxmatch/ssl/augment.hpp"

#include <cmath>

#include "voxmatch/core/error.hpp"
#include "voxmatch/io/text.hpp"
#include "voxmatch/sim/random.hpp"

namespace voxmatch::ssl {
namespace F = torch::nn::functional;

void AugmentOptions::validate() const {
  const auto probability = [](double p, const char* name) {
    if (!std::isfinite(p) || p < 0.0 || p > 1.0) {
      throw OptionError(name, "must be a probability in [0, 1]", io::formatDouble(p));
    }
  };
  probability(flip, "flip");
  probability(jitter, "jitter");
  probability(grayscale, "grayscale");
  if (!std::isfinite(min_scale) || min_scale <= 0.0 || min_scale > 1.0) {
    throw OptionError("min_scale", "must be in (0, 1]", io::formatDouble(min_scale));
  }
  if (!std::isfinite(jitter_strength) || jitter_strength < 0.0 || jitter_strength >= 1.0) {
    throw OptionError("jitter_strength", "must be in [0, 1)", io::formatDouble(jitter_strength));
  }
}

std::uint64_t viewSeed(std::uint64_t seed, int epoch, std::int64_t item, int view) {
  std::uint64_t h = seed * 0x9e3779b97f4a7c15ULL;
  for (const std::uint64_t v : {static_cast<std::uint64_t>(epoch), static_cast<std::uint64_t>(item),
                                static_cast<std::uint64_t>(view)}) {
    h ^= v + 0x9e3779b97f4a7c15ULL + (h << 6) + (h >> 2);
    h = (h ^ (h >> 31)) * 0xbf58476d1ce4e5b9ULL;
  }
  return h;
}

torch::Tensor augment(const torch::Tensor& image, int out_size, const AugmentOptions& o,
                      std::uint64_t seed) {
  sim::Rng rng(seed);
  const auto h = image.size(1), w = image.size(2);
  // Random resized crop; the whole image when ten draws do not fit.
  std::int64_t ch = h, cw = w, y0 = 0, x0 = 0;
  for (int attempt = 0; attempt < 10; ++attempt) {
    const double area = rng.uniform(o.min_scale, 1.0) * static_cast<double>(h * w);
    const double ratio = std::exp(rng.uniform(std::log(3.0 / 4.0), std::log(4.0 / 3.0)));
    const auto tw = static_cast<std::int64_t>(std::lround(std::sqrt(area * ratio)));
    const auto th = static_cast<std::int64_t>(std::lround(std::sqrt(area / ratio)));
    if (tw >= 1 && th >= 1 && tw <= w && th <= h) {
      cw = tw;
      ch = th;
      y0 = rng.integer(0, h - th);
      x0 = rng.integer(0, w - tw);
      break;
    }
  }
  torch::Tensor view = image.slice(1, y0, y0 + ch).slice(2, x0, x0 + cw).unsqueeze(0);
  view = F::interpolate(view, F::InterpolateFuncOptions()
                                  .size(std::vector<std::int64_t>{out_size, out_size})
                                  .mode(torch::kBilinear)
                                  .align_corners(false))
             .squeeze(0);
  if (rng.bernoulli(o.flip)) view = view.flip({2});
  // Luma of B, G, R.
  const auto gray = [](const torch::Tensor& v) {
    return (0.114 * v[0] + 0.587 * v[1] + 0.299 * v[2]).unsqueeze(0);
  };
  if (rng.bernoulli(o.jitter)) {
    const double s = o.jitter_strength;
    const double brightness = rng.uniform(1.0 - s, 1.0 + s);
    const double contrast = rng.uniform(1.0 - s, 1.0 + s);
    const double saturation = rng.uniform(1.0 - s, 1.0 + s);
    view = (view * brightness).clamp(0.0, 1.0);
    const torch::Tensor mean = gray(view).mean();
    view = ((view - mean) * contrast + mean).clamp(0.0, 1.0);
    const torch::Tensor g = gray(view);
    view = ((view - g) * saturation + g).clamp(0.0, 1.0);
  }
  if (rng.bernoulli(o.grayscale)) view = gray(view).expand({3, out_size, out_size}).clone();
  return view.contiguous();
}

}  // namespace voxmatch::ssl
