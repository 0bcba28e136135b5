// Mining kernels: inverse perspective mapping, polygon overlap, and polygon matching of a
// whole simulated demo home. End-to-end figures (reading, mining, writing the `paper`
// preset) come from `voxmatch mine` (see docs/benchmarks.md).

#include <benchmark/benchmark.h>

#include "voxmatch/mining/polygon_miner.hpp"
#include "voxmatch/sim/simulator.hpp"

namespace {

using namespace voxmatch;

const sim::SimulatedHome& demoHome() {
  static const sim::SimulatedHome home =
      sim::simulateHome(sim::SimulatorOptions::preset(sim::Preset::kDemo), 0);
  return home;
}

void BM_FloorPolygon(benchmark::State& state) {
  const Episode& e = demoHome().episode;
  const mining::PolygonMinerOptions options;
  std::size_t i = 0;
  for (auto _ : state) {
    const Detection& d = e.detections()[i++ % e.detections().size()];
    benchmark::DoNotOptimize(mining::floorPolygon(
        e.camera(), e.worldFromCamera(e.frame(d.frame_id)), d.box_px, options));
  }
  state.SetItemsProcessed(state.iterations());  // boxes
}
BENCHMARK(BM_FloorPolygon);

void BM_PolygonOverlap(benchmark::State& state) {
  const Episode& e = demoHome().episode;
  std::vector<mining::FloorPolygon> polygons;
  for (const Detection& d : e.detections()) {
    if (auto p = mining::floorPolygon(e.camera(), e.worldFromCamera(e.frame(d.frame_id)), d.box_px,
                                      {})) {
      polygons.push_back(*p);
    }
  }
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        mining::overlap(polygons[i % polygons.size()], polygons[(i + 1) % polygons.size()]));
    ++i;
  }
  state.SetItemsProcessed(state.iterations());  // polygon pairs
}
BENCHMARK(BM_PolygonOverlap);

void BM_PolygonMineDemoHome(benchmark::State& state) {
  const Episode& e = demoHome().episode;
  const mining::PolygonMiner miner(mining::PolygonMinerOptions{});
  for (auto _ : state) benchmark::DoNotOptimize(miner.mineEpisode(e));
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(e.detections().size()));
}
BENCHMARK(BM_PolygonMineDemoHome)->Unit(benchmark::kMillisecond);

}  // namespace
