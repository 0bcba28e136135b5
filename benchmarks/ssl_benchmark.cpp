// Self-supervised training throughput: one SimSiam step (two views of a batch, forward,
// backward, SGD) of the small-stem ResNet-18 at the widths and image sizes of docs/ssl.md,
// on random images, with one libtorch thread per core (as `voxmatch train --threads 0`).

#include <benchmark/benchmark.h>

#include "voxmatch/ssl/losses.hpp"
#include "voxmatch/ssl/model.hpp"
#include "voxmatch/ssl/train.hpp"

namespace {

using namespace voxmatch::ssl;

void BM_SimSiamStep(benchmark::State& state) {
  const double width = static_cast<double>(state.range(0)) / 1000.0;
  const std::int64_t size = state.range(1), batch = 128;
  setThreads(0);
  torch::manual_seed(1);
  SslNet net(Loss::kSimSiam, width);
  net->train();
  torch::optim::SGD optimizer(net->parameters(), torch::optim::SGDOptions(0.05).momentum(0.9));
  const torch::Tensor x1 = torch::rand({batch, 3, size, size});
  const torch::Tensor x2 = torch::rand({batch, 3, size, size});
  for (auto _ : state) {
    optimizer.zero_grad();
    const torch::Tensor z1 = net->projector->forward(net->backbone->forward(x1));
    const torch::Tensor z2 = net->projector->forward(net->backbone->forward(x2));
    const torch::Tensor loss =
        simSiamLoss(net->predictor->forward(z1), net->predictor->forward(z2), z1, z2);
    loss.backward();
    optimizer.step();
    benchmark::DoNotOptimize(loss.item<double>());
  }
  state.SetItemsProcessed(state.iterations() * batch);  // crops (two views each)
}
BENCHMARK(BM_SimSiamStep)
    ->Args({125, 32})
    ->Args({250, 32})
    ->Args({1000, 32})
    ->Args({125, 64})
    ->Args({1000, 64})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);

}  // namespace
