// Mining kernels on a simulated demo home: inverse perspective mapping, polygon overlap and
// polygon matching; frustum enumeration, the voxel miner's stages (incidences, carving,
// fusion, pair scoring) and the whole voxel miner, with OctoMap's per-incidence
// OcTree::updateNode as the reference for fusion and a streaming sum and copy over as many
// records as the home has incidences as the memory reference. End-to-end figures (reading,
// mining, writing the `paper` preset) come from `voxmatch mine` (see docs/benchmarks.md).

#include <benchmark/benchmark.h>
#include <octomap/OcTree.h>

#include <algorithm>

#include "voxmatch/mining/detail/floor_polygon.hpp"
#include "voxmatch/mining/detail/voxel_stages.hpp"
#include "voxmatch/mining/frustum.hpp"
#include "voxmatch/mining/polygon_miner.hpp"
#include "voxmatch/mining/voxel_miner.hpp"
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

const mining::VoxelIncidences& demoIncidences() {
  static const mining::VoxelIncidences table =
      mining::enumerateIncidences(demoHome().episode, mining::VoxelMinerOptions{});
  return table;
}

// Carving is off by default; its stage (and the fusion of its misses) is measured with it on.
mining::VoxelMinerOptions carvingOptions() {
  mining::VoxelMinerOptions options;
  options.carve = true;
  return options;
}

const std::vector<std::uint32_t>& demoMisses() {
  static const std::vector<std::uint32_t> misses =
      mining::carveMisses(demoHome().episode, demoIncidences(), carvingOptions());
  return misses;
}

octomap::OcTreeKey keyOf(const mining::VoxelIndex& v) {
  return {static_cast<octomap::key_type>(v.x() + 32768),
          static_cast<octomap::key_type>(v.y() + 32768),
          static_cast<octomap::key_type>(v.z() + 32768)};
}

// One detection's bounded frustum (floor slab and floor contact, 2 cm voxels), enumerated
// column by column. Items: voxels.
void BM_FrustumEnumeration(benchmark::State& state) {
  const Episode& e = demoHome().episode;
  const mining::VoxelMinerOptions options;
  std::vector<mining::Frustum> frusta;
  for (const Detection& d : e.detections()) {
    frusta.push_back(
        mining::makeFrustum(e.camera(), e.worldFromCamera(e.frame(d.frame_id)), d.box_px));
    mining::boundByFloorContact(frusta.back(), options.floor_z_m, options.max_object_depth_m,
                                options.contact_margin_m);
  }
  const mining::FrustumBounds bounds = options.bounds();
  std::size_t i = 0;
  std::int64_t voxels = 0;
  for (auto _ : state) {
    mining::forEachVoxelInFrustum(frusta[i++ % frusta.size()], bounds,
                                  [&](int, int, int) { ++voxels; });
  }
  benchmark::DoNotOptimize(voxels);
  state.SetItemsProcessed(voxels);
}
BENCHMARK(BM_FrustumEnumeration);

// Stage 1 on the whole home: frusta, enumeration, sort into the CSR table. Items: incidences.
void BM_VoxelIncidences(benchmark::State& state) {
  const Episode& e = demoHome().episode;
  const mining::VoxelMinerOptions options;
  for (auto _ : state) benchmark::DoNotOptimize(mining::enumerateIncidences(e, options));
  state.SetItemsProcessed(state.iterations() *
                          static_cast<std::int64_t>(demoIncidences().detection.size()));
}
BENCHMARK(BM_VoxelIncidences)->Unit(benchmark::kMillisecond);

// Stage 2: every frame visits the pairable voxels within its depth. Items: frame × pairable
// voxel candidates are not fixed, so items are the home's incidences (comparable with the other
// stages); the counter is the misses found.
void BM_Carving(benchmark::State& state) {
  const Episode& e = demoHome().episode;
  const mining::VoxelMinerOptions options = carvingOptions();
  for (auto _ : state) benchmark::DoNotOptimize(mining::carveMisses(e, demoIncidences(), options));
  std::uint64_t misses = 0;
  for (const std::uint32_t m : demoMisses()) misses += m;
  state.counters["misses"] = static_cast<double>(misses);
  state.SetItemsProcessed(state.iterations() *
                          static_cast<std::int64_t>(demoIncidences().detection.size()));
}
BENCHMARK(BM_Carving)->Unit(benchmark::kMillisecond);

// What the machine allows: streaming over as many 16-byte records (the size of one (voxel key,
// detection) pair as stage 1 sorts it) as the demo home has incidences, read and summed
// (BM_StreamSumIncidenceRecords) or copied (BM_StreamCopyIncidenceRecords). Items: records,
// so the rates compare with the stages' incidences/s; bytes/s is the memory bandwidth.
struct IncidenceRecord {
  std::uint64_t key = 0;
  std::uint64_t detection = 0;
};

std::vector<IncidenceRecord>& incidenceRecords() {
  static std::vector<IncidenceRecord> records = [] {
    std::vector<IncidenceRecord> r(demoIncidences().detection.size());
    for (std::size_t i = 0; i < r.size(); ++i) r[i] = {i * 2654435761u, i};
    return r;
  }();
  return records;
}

void BM_StreamSumIncidenceRecords(benchmark::State& state) {
  const std::vector<IncidenceRecord>& records = incidenceRecords();
  for (auto _ : state) {
    std::uint64_t sum = 0;
    for (const IncidenceRecord& r : records) sum += r.key ^ r.detection;
    benchmark::DoNotOptimize(sum);
  }
  const auto n = static_cast<std::int64_t>(records.size());
  state.SetItemsProcessed(state.iterations() * n);
  state.SetBytesProcessed(state.iterations() * n *
                          static_cast<std::int64_t>(sizeof(IncidenceRecord)));
}
BENCHMARK(BM_StreamSumIncidenceRecords)->Unit(benchmark::kMillisecond);

void BM_StreamCopyIncidenceRecords(benchmark::State& state) {
  const std::vector<IncidenceRecord>& records = incidenceRecords();
  std::vector<IncidenceRecord> copy(records.size());
  for (auto _ : state) {
    std::copy(records.begin(), records.end(), copy.begin());
    benchmark::DoNotOptimize(copy.data());
    benchmark::ClobberMemory();
  }
  const auto n = static_cast<std::int64_t>(records.size());
  state.SetItemsProcessed(state.iterations() * n);
  state.SetBytesProcessed(state.iterations() * n * 2 *
                          static_cast<std::int64_t>(sizeof(IncidenceRecord)));
}
BENCHMARK(BM_StreamCopyIncidenceRecords)->Unit(benchmark::kMillisecond);

// Stage 3: one log-odds update per distinct voxel into a fresh OcTree. Items: incidences (and
// misses) folded in, so the rate compares with the per-incidence reference below.
void BM_FuseIntoOctree(benchmark::State& state) {
  const mining::VoxelMinerOptions options = carvingOptions();
  for (auto _ : state) {
    octomap::OcTree tree(options.voxel_size_m);
    benchmark::DoNotOptimize(mining::fuseIntoOctree(demoIncidences(), demoMisses(), options, tree));
  }
  std::int64_t updates = static_cast<std::int64_t>(demoIncidences().detection.size());
  for (const std::uint32_t m : demoMisses()) updates += m;
  state.SetItemsProcessed(state.iterations() * updates);
}
BENCHMARK(BM_FuseIntoOctree)->Unit(benchmark::kMillisecond);

// Reference: the same evidence inserted the usual OctoMap way, one OcTree::updateNode per
// incidence (a hit) and per miss, then the inner nodes updated once. Items as above.
void BM_OctreeUpdateNodePerIncidence(benchmark::State& state) {
  const mining::VoxelMinerOptions options = carvingOptions();
  const mining::VoxelIncidences& table = demoIncidences();
  const std::vector<std::uint32_t>& misses = demoMisses();
  std::vector<octomap::OcTreeKey> keys;
  for (std::size_t v = 0; v < table.voxels.size(); ++v) keys.push_back(keyOf(table.voxel(v)));
  for (auto _ : state) {
    octomap::OcTree tree(options.voxel_size_m);
    tree.setProbHit(options.prob_hit);
    tree.setProbMiss(options.prob_miss);
    for (std::size_t v = 0; v < keys.size(); ++v) {
      for (std::uint32_t r = table.start[v]; r < table.start[v + 1]; ++r) {
        tree.updateNode(keys[v], true, true);
      }
      for (std::uint32_t k = 0; k < misses[v]; ++k) tree.updateNode(keys[v], false, true);
    }
    tree.updateInnerOccupancy();
    benchmark::DoNotOptimize(tree.size());
  }
  std::int64_t updates = static_cast<std::int64_t>(table.detection.size());
  for (const std::uint32_t m : misses) updates += m;
  state.SetItemsProcessed(state.iterations() * updates);
}
BENCHMARK(BM_OctreeUpdateNodePerIncidence)->Unit(benchmark::kMillisecond);

// Stage 4: shared voxels (AᵀA) and scores over the occupied voxels, default options (no
// carving). Items: incidences.
void BM_ScoreVoxelPairs(benchmark::State& state) {
  const Episode& e = demoHome().episode;
  const mining::VoxelMinerOptions options;
  const std::vector<std::uint32_t> no_misses(demoIncidences().voxels.size(), 0);
  const std::vector<bool> occupied = mining::occupiedVoxels(demoIncidences(), no_misses, options);
  for (auto _ : state) {
    benchmark::DoNotOptimize(mining::scoreVoxelPairs(e, demoIncidences(), occupied, options));
  }
  state.SetItemsProcessed(state.iterations() *
                          static_cast<std::int64_t>(demoIncidences().detection.size()));
}
BENCHMARK(BM_ScoreVoxelPairs)->Unit(benchmark::kMillisecond);

void BM_VoxelMineDemoHome(benchmark::State& state) {
  const Episode& e = demoHome().episode;
  const mining::VoxelMiner miner(mining::VoxelMinerOptions{});
  for (auto _ : state) benchmark::DoNotOptimize(miner.mineEpisode(e));
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(e.detections().size()));
}
BENCHMARK(BM_VoxelMineDemoHome)->Unit(benchmark::kMillisecond);

}  // namespace
