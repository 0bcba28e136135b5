// Session I/O: importing and reading the real KITTI sequence 0000 shipped in examples/.

#include <benchmark/benchmark.h>

#include <unistd.h>
#include <filesystem>

#include "voxmatch/io/kitti.hpp"
#include "voxmatch/io/session.hpp"

namespace {

namespace fs = std::filesystem;

voxmatch::io::KittiImportOptions example() {
  const fs::path root = fs::path(VOXMATCH_SOURCE_DIR) / "examples" / "kitti_0000";
  voxmatch::io::KittiImportOptions o;
  o.labels = root / "label_02" / "0000.txt";
  o.poses = root / "oxts_tum" / "0000.txt";
  o.calibration = root / "calib" / "2011_09_26.txt";
  return o;
}

void BM_ImportKitti0000(benchmark::State& state) {
  const auto options = example();
  for (auto _ : state) benchmark::DoNotOptimize(voxmatch::io::importKittiSequence(options, "k"));
  state.SetItemsProcessed(state.iterations() * 711);  // detections
}
BENCHMARK(BM_ImportKitti0000)->Unit(benchmark::kMillisecond);

void BM_ReadSession(benchmark::State& state) {
  const fs::path folder =
      fs::temp_directory_path() / ("voxmatch_bench_" + std::to_string(::getpid())) / "kitti_0000";
  const auto sequence = voxmatch::io::importKittiSequence(example(), "kitti_0000");
  voxmatch::io::writeSession(folder, sequence.episode, sequence.trajectory, true);
  for (auto _ : state) benchmark::DoNotOptimize(voxmatch::io::readSession(folder));
  state.SetItemsProcessed(state.iterations() * 711);
  fs::remove_all(folder.parent_path());
}
BENCHMARK(BM_ReadSession)->Unit(benchmark::kMillisecond);

}  // namespace
