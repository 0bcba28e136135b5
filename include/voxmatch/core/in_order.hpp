#pragma once
// A parallel map whose results are consumed in order: the shape of every streaming pass over a
// dataset (read and mine episodes on every core, write them one after another).

#include <cstddef>
#include <functional>
#include <memory>
#include <type_traits>
#include <utility>

namespace voxmatch {

namespace detail {
void forEachInOrder(std::size_t n, int threads, std::size_t max_in_flight,
                    const std::function<std::shared_ptr<void>(std::size_t)>& produce,
                    const std::function<void(std::size_t, void*)>& consume);
}  // namespace detail

/// The results that forEachInOrder holds at once by default: two per worker thread.
[[nodiscard]] std::size_t defaultInFlight(int threads);

/// Calls produce(i) for every i in [0, n) on up to workerThreads(threads) threads (threads.hpp),
/// concurrently and in any order, and consume(i, result) for each i in increasing order, one
/// at a time, from any thread, as soon as every earlier item has been consumed. At most
/// `max_in_flight` results (0: defaultInFlight(threads)) exist at once, so memory is bounded by
/// them and not by n. The first exception in item order, thrown by produce or consume, is
/// rethrown after every earlier item has been consumed; no later item is consumed, and items
/// after it may not be produced at all.
template <class Produce, class Consume>
void forEachInOrder(std::size_t n, int threads, Produce&& produce, Consume&& consume,
                    std::size_t max_in_flight = 0) {
  using Result = std::decay_t<std::invoke_result_t<Produce&, std::size_t>>;
  detail::forEachInOrder(
      n, threads, max_in_flight == 0 ? defaultInFlight(threads) : max_in_flight,
      [&](std::size_t i) -> std::shared_ptr<void> { return std::make_shared<Result>(produce(i)); },
      [&](std::size_t i, void* result) { consume(i, *static_cast<Result*>(result)); });
}

}  // namespace voxmatch
