// The extrinsic refinement (calib::refineExtrinsic, default options: drift model, guided
// matching) on 1 and 2 simulated demo homes calibrated together, with sparse (SPARSE_SCHUR,
// SPARSE_QR covariance) and dense (DENSE_SCHUR, DENSE_SVD) linear algebra, and on one home
// with the cuboid and the cylinder box models. The associations
// are mined once, outside the timing, as `voxmatch calibrate` mines them (voxel miner,
// calib::associationVoxelOptions). Items: observations used.

#include <benchmark/benchmark.h>

#include <map>
#include <string>
#include <vector>

#include "voxmatch/calib/calibrate.hpp"
#include "voxmatch/calib/extrinsic_refiner.hpp"
#include "voxmatch/mining/pair_set.hpp"
#include "voxmatch/mining/voxel_miner.hpp"
#include "voxmatch/sim/simulator.hpp"

namespace {

using namespace voxmatch;

struct Homes {
  std::vector<Episode> episodes;
  std::vector<calib::Associations> associations;
};

// The first `count` demo homes, their cameras bumped by 1° roll, 2° pitch, 1.5° yaw and
// 3 cm forward (the logged extrinsic stays nominal), with their mined groups.
const Homes& demoHomes(int count) {
  static std::map<int, Homes> cache;
  auto [it, inserted] = cache.try_emplace(count);
  Homes& homes = it->second;
  if (!inserted) return homes;
  sim::SimulatorOptions o = sim::SimulatorOptions::preset(sim::Preset::kDemo);
  o.perturbation.rotation_deg = {1.0, 2.0, 1.5};
  o.perturbation.translation_m = {0.03, 0.0, 0.0};
  for (int i = 0; i < count; ++i) homes.episodes.push_back(sim::simulateHome(o, i).episode);
  const mining::VoxelMiner miner(calib::associationVoxelOptions());
  for (const Episode& e : homes.episodes) {
    const std::vector<mining::Pair> pairs = miner.mineEpisode(e);
    homes.associations.push_back({&e, mining::groupDetections(e, pairs)});
  }
  return homes;
}

void BM_RefineExtrinsic(benchmark::State& state) {
  const Homes& homes = demoHomes(static_cast<int>(state.range(0)));
  calib::RefinerOptions o;
  o.sparse_linear_algebra = state.range(1) != 0;
  o.box_model = state.range(2) != 0 ? calib::BoxModel::kCuboid : calib::BoxModel::kCylinder;
  std::size_t observations = 0;
  for (auto _ : state) {
    const calib::RefinementResult r = calib::refineExtrinsic(homes.associations, o);
    if (!r.ok()) state.SkipWithError(r.failure.c_str());
    observations = r.observations;
    benchmark::DoNotOptimize(r.refined);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(observations));
  state.SetLabel(std::string(o.sparse_linear_algebra ? "sparse" : "dense") +
                 (state.range(2) != 0 ? ", cuboid" : ", cylinder"));
}
BENCHMARK(BM_RefineExtrinsic)
    ->ArgNames({"homes", "sparse", "cuboid"})
    ->Args({1, 1, 1})
    ->Args({1, 1, 0})
    ->Args({1, 0, 1})
    ->Args({2, 1, 1})
    ->Args({2, 0, 1})
    ->Iterations(1)
    ->Unit(benchmark::kSecond);

}  // namespace
