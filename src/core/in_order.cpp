#include "voxmatch/core/in_order.hpp"

#include <tbb/parallel_pipeline.h>
#include <tbb/task_arena.h>

#include <atomic>
#include <exception>
#include <stdexcept>

#include "voxmatch/core/threads.hpp"

namespace voxmatch {

std::size_t defaultInFlight(int threads) {
  return 2 * static_cast<std::size_t>(workerThreads(threads));
}

namespace detail {

void forEachInOrder(std::size_t n, int threads, std::size_t max_in_flight,
                    const std::function<std::shared_ptr<void>(std::size_t)>& produce,
                    const std::function<void(std::size_t, void*)>& consume) {
  if (max_in_flight == 0) throw std::invalid_argument("forEachInOrder: max_in_flight must be > 0");
  if (n == 0) return;
  struct Item {
    std::size_t index = 0;
    std::shared_ptr<void> result;
    std::exception_ptr error;
  };
  // Items after the first that failed are not produced: the run ends at that one anyway.
  std::atomic<std::size_t> first_failed{n};
  // Set once an error reaches the consuming stage; nothing is consumed after it. The error is
  // rethrown after the pipeline has drained, not inside it: a pipeline cancelled by an
  // exception leaves the items in flight undestroyed (LeakSanitizer reports them).
  std::atomic<bool> stopped{false};
  std::exception_ptr error;
  std::size_t next = 0;
  tbb::task_arena arena(workerThreads(threads));
  arena.execute([&] {
    tbb::parallel_pipeline(
        max_in_flight,
        tbb::make_filter<void, Item>(tbb::filter_mode::serial_in_order, [&](tbb::flow_control&
                                                                                control) {
          if (next == n || next > first_failed.load() || stopped.load()) {
            control.stop();
            return Item{};
          }
          return Item{next++, nullptr, nullptr};
        }) & tbb::make_filter<Item, Item>(tbb::filter_mode::parallel, [&](Item item) {
          if (item.index > first_failed.load() || stopped.load()) return item;
          try {
            item.result = produce(item.index);
          } catch (...) {
            item.error = std::current_exception();
            std::size_t seen = first_failed.load();
            while (item.index < seen && !first_failed.compare_exchange_weak(seen, item.index)) {
            }
          }
          return item;
        }) & tbb::make_filter<Item, void>(tbb::filter_mode::serial_in_order, [&](Item item) {
          if (stopped.load()) return;
          if (item.error) {
            error = item.error;
            stopped = true;
            return;
          }
          if (!item.result) return;  // skipped: an earlier item has failed
          try {
            consume(item.index, item.result.get());
          } catch (...) {
            error = std::current_exception();
            stopped = true;
          }
        }));
  });
  if (error) std::rethrow_exception(error);
}

}  // namespace detail
}  // namespace voxmatch
