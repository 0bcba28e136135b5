// Simulator kernels: home generation, coverage planning, the detector per frame and one
// whole demo home. The end-to-end figure for the `paper` preset comes from
// `voxmatch simulate --preset paper` (see docs/benchmarks.md).

#include <benchmark/benchmark.h>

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

}  // namespace
