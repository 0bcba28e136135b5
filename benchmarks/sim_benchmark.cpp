// Simulator kernels: home generation, coverage planning, the detector per frame, one whole
// demo home, and rendering (crops and frames of the demo home with ETH-80 appearance, read
// from ../shared/data/eth80 or $VOXMATCH_ETH80; skipped without it). The end-to-end figure for the
// `paper` preset comes from `voxmatch simulate --preset paper` (see docs/benchmarks.md).

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <optional>

#include "voxmatch/io/crops.hpp"
#include "voxmatch/io/image_io.hpp"
#include "voxmatch/sim/renderer.hpp"
#include "voxmatch/sim/simulator.hpp"

namespace {

using namespace voxmatch::sim;

void BM_GenerateHome(benchmark::State& state) {
  const SimulatorOptions o = SimulatorOptions::preset(Preset::kDemo);
  std::uint64_t seed = 0;
  for (auto _ : state) {
    Rng rng(++seed);
    benchmark::DoNotOptimize(generateHome(o.home, rng));
  }
}
BENCHMARK(BM_GenerateHome)->Unit(benchmark::kMillisecond);

void BM_PlanCoverage(benchmark::State& state) {
  const SimulatorOptions o = SimulatorOptions::preset(Preset::kDemo);
  Rng rng(1);
  const Scene scene = generateHome(o.home, rng);
  for (auto _ : state) benchmark::DoNotOptimize(planCoverage(scene, o.coverage));
}
BENCHMARK(BM_PlanCoverage)->Unit(benchmark::kMillisecond);

void BM_DetectFrame(benchmark::State& state) {
  const SimulatorOptions o = SimulatorOptions::preset(Preset::kDemo);
  Rng rng(1);
  const Scene scene = generateHome(o.home, rng);
  const auto truth = driveWaypoints(planCoverage(scene, o.coverage), o.coverage, o.frame_rate_hz);
  std::size_t i = 0;
  Rng detector(2);
  for (auto _ : state) {
    const auto world_from_camera = truth.poses()[i++ % truth.size()] * o.camera.body_from_camera;
    benchmark::DoNotOptimize(detectFrame(scene, o.camera, world_from_camera, o.detector, detector));
  }
  state.SetItemsProcessed(state.iterations());  // frames
}
BENCHMARK(BM_DetectFrame);

void BM_SimulateDemoHome(benchmark::State& state) {
  const SimulatorOptions o = SimulatorOptions::preset(Preset::kDemo);
  std::size_t frames = 0;
  for (auto _ : state) {
    const SimulatedHome home = simulateHome(o, 0);
    frames += home.episode.frames().size();
    benchmark::DoNotOptimize(home.episode.detections().size());
  }
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SimulateDemoHome)->Unit(benchmark::kMillisecond);

// The demo home with ETH-80 instances, or nothing when the image set is absent.
struct RenderFixture {
  AppearanceLibrary library;
  SimulatorOptions options;
  SimulatedHome home;
};

const RenderFixture* renderFixture() {
  static const std::optional<RenderFixture> fixture = []() -> std::optional<RenderFixture> {
    std::filesystem::path root =
        std::filesystem::path(VOXMATCH_SOURCE_DIR) / ".." / "shared" / "data" / "eth80";
    if (const char* env = std::getenv("VOXMATCH_ETH80")) root = env;
    if (!std::filesystem::exists(root / "views.csv")) return std::nullopt;
    RenderFixture f{AppearanceLibrary::load(root), SimulatorOptions::preset(Preset::kDemo), {}};
    f.options.appearance.root = root;
    f.home = simulateHome(f.options, 0, &f.library);
    return f;
  }();
  return fixture ? &*fixture : nullptr;
}

// The true camera pose of the frame that holds detection `d` of the fixture's home.
Eigen::Isometry3d cameraPoseOf(const RenderFixture& f, const voxmatch::Detection& d) {
  return f.home.truth.poses()[*f.home.episode.frameIndex(d.frame_id)] *
         f.home.true_camera.body_from_camera;
}

void BM_RenderCrop(benchmark::State& state) {
  const RenderFixture* f = renderFixture();
  if (!f) {
    state.SkipWithError("ETH-80 not found");
    return;
  }
  const SceneRenderer renderer(f->home.scene, &f->library, 1);
  const auto& detections = f->home.episode.detections();
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& d = detections[i++ % detections.size()];
    const auto pose = cameraPoseOf(*f, d);
    benchmark::DoNotOptimize(
        renderCrop(renderer, f->home.true_camera, pose, d.box_px, voxmatch::io::CropOptions{}, {}));
  }
  state.SetItemsProcessed(state.iterations());  // crops
}
BENCHMARK(BM_RenderCrop)->Unit(benchmark::kMillisecond);

// The geometry of the appearance home (objects of toy size change the drive and the
// detections), against which rendering all of its crops is weighed.
void BM_SimulateDemoHomeWithAppearance(benchmark::State& state) {
  const RenderFixture* f = renderFixture();
  if (!f) {
    state.SkipWithError("ETH-80 not found");
    return;
  }
  for (auto _ : state) {
    const SimulatedHome home = simulateHome(f->options, 0, &f->library);
    benchmark::DoNotOptimize(home.episode.detections().size());
  }
}
BENCHMARK(BM_SimulateDemoHomeWithAppearance)->Unit(benchmark::kMillisecond);

// Every crop of that home rendered and PNG-encoded as `simulate` writes it, one thread.
void BM_RenderDemoHomeCrops(benchmark::State& state) {
  const RenderFixture* f = renderFixture();
  if (!f) {
    state.SkipWithError("ETH-80 not found");
    return;
  }
  const SceneRenderer renderer(f->home.scene, &f->library, 1);
  const auto& detections = f->home.episode.detections();
  for (auto _ : state) {
    for (const auto& d : detections) {
      const auto pose = cameraPoseOf(*f, d);
      const auto crop = renderCrop(renderer, f->home.true_camera, pose, d.box_px,
                                   f->options.appearance.crop, framePhotometric(1, 0, 0));
      benchmark::DoNotOptimize(
          voxmatch::io::encodePng(crop, voxmatch::io::PngCompression::kStored));
    }
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * detections.size()));
}
BENCHMARK(BM_RenderDemoHomeCrops)->Unit(benchmark::kMillisecond);

void BM_RenderFrame(benchmark::State& state) {
  const RenderFixture* f = renderFixture();
  if (!f) {
    state.SkipWithError("ETH-80 not found");
    return;
  }
  const SceneRenderer renderer(f->home.scene, &f->library, 1);
  const auto& detections = f->home.episode.detections();
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& d = detections[(i++ * 37) % detections.size()];
    const auto pose = cameraPoseOf(*f, d);
    benchmark::DoNotOptimize(renderer.renderFrame(f->home.true_camera, pose, {}));
  }
  state.SetItemsProcessed(state.iterations());  // frames
}
BENCHMARK(BM_RenderFrame)->Unit(benchmark::kMillisecond);

}  // namespace
