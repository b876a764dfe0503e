#pragma once

#include <cstddef>
#include <functional>

namespace mrt {

/// Number of worker threads parallel loops use (default: hardware concurrency).
int workerThreadCount();

/// Set the worker count; 0 restores the default.
void setWorkerThreadCount(int count);

/// Run body(begin, end) over [0, count) split into chunks of about `grain` items, on the
/// worker threads. Chunks are handed out dynamically; the body must not depend on which
/// thread runs which chunk, so results stay deterministic.
void parallelFor(std::size_t count, std::size_t grain,
                 const std::function<void(std::size_t begin, std::size_t end)>& body);

} // namespace mrt
