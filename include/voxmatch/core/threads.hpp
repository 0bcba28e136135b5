#pragma once
// How many worker threads a parallel stage runs with.

namespace voxmatch {

/// `requested` when it is positive, capped at the cores this process may run on (its CPU
/// affinity); all of those cores when it is 0 or negative. Asking for more threads than cores
/// changes nothing in any output, so the cap only spares oversubscription.
[[nodiscard]] int workerThreads(int requested);

}  // namespace voxmatch
