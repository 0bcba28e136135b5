// Camera kernels: the pinhole path against OpenCV's distortion, one point at a time and in
// batches (the batch amortises OpenCV's per-call overhead; later miners use the batch form).

#include <benchmark/benchmark.h>

#include <random>

#include "voxmatch/core/camera.hpp"
#include "voxmatch/core/trajectory.hpp"
#include "voxmatch/core/transform.hpp"

namespace {

voxmatch::Camera camera(bool distorted) {
  voxmatch::Camera c;
  c.width_px = 640;
  c.height_px = 480;
  c.K << 320, 0, 320, 0, 320, 240, 0, 0, 1;
  if (distorted) {
    c.distortion_model = voxmatch::DistortionModel::kPlumbBob;
    c.distortion = {-0.28, 0.07, 0.0008, -0.0005, 0.01};
  }
  return c;
}

std::vector<Eigen::Vector3d> points(std::size_t n) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> xy(-0.8, 0.8);
  std::uniform_real_distribution<double> z(0.2, 3.0);
  std::vector<Eigen::Vector3d> p(n);
  for (auto& q : p) q = Eigen::Vector3d(xy(rng), xy(rng), 1.0) * z(rng);
  return p;
}

void BM_ProjectSingle(benchmark::State& state) {
  const auto c = camera(state.range(0) != 0);
  const auto p = points(1024);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(c.project(p[i++ & 1023]));
  }
  state.SetItemsProcessed(state.iterations());
  state.SetLabel(state.range(0) != 0 ? "plumb_bob" : "pinhole");
}
BENCHMARK(BM_ProjectSingle)->Arg(0)->Arg(1);

void BM_ProjectBatch(benchmark::State& state) {
  const auto c = camera(state.range(0) != 0);
  const auto p = points(4096);
  for (auto _ : state) benchmark::DoNotOptimize(c.project(p));
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(p.size()));
  state.SetLabel(state.range(0) != 0 ? "plumb_bob" : "pinhole");
}
BENCHMARK(BM_ProjectBatch)->Arg(0)->Arg(1);

void BM_UndistortBatch(benchmark::State& state) {
  const auto c = camera(true);
  std::vector<Eigen::Vector2d> pixels;
  for (const auto& q : points(4096)) pixels.push_back(*c.project(q));
  for (auto _ : state) benchmark::DoNotOptimize(c.undistort(pixels));
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(pixels.size()));
}
BENCHMARK(BM_UndistortBatch);

void BM_TrajectoryPoseAt(benchmark::State& state) {
  std::vector<double> t;
  std::vector<Eigen::Isometry3d> poses;
  for (int i = 0; i < 10000; ++i) {
    t.push_back(0.1 * i);
    poses.push_back(voxmatch::makeRigid(
        Eigen::Quaterniond(Eigen::AngleAxisd(0.01 * i, Eigen::Vector3d::UnitZ())),
        Eigen::Vector3d(0.03 * i, 0, 0)));
  }
  const voxmatch::Trajectory trajectory(t, poses);
  double query = 0.05;
  for (auto _ : state) {
    benchmark::DoNotOptimize(trajectory.poseAt(query));
    query = query > 999.0 ? 0.05 : query + 0.37;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_TrajectoryPoseAt);

}  // namespace
