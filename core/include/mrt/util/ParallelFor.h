#pragma once

#include <cstddef>
#include <functional>
#include <vector>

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

/// Run body(i) for every task i in [0, partBegin.back()), grouped into parts: part p is
/// [partBegin[p], partBegin[p + 1]). Worker w (the caller is worker 0) runs the tasks of
/// part w % parts first, in order, and then helps with what is left of the others. A caller
/// that gives the same parts to the same tasks call after call keeps each part's data in
/// one core's cache: the bounce loop reads what the same core wrote the iteration before.
/// As with parallelFor, the body must not depend on which thread runs a task.
void parallelForParts(const std::vector<std::size_t>& partBegin,
                      const std::function<void(std::size_t task)>& body);

/// Rounds of the tasks of parallelForParts: round r + 1 starts once every task of round r
/// is done. body(r, i) runs every task i of round r; then `next(r)` runs once, on the worker
/// that finished the round, and says whether another round follows. The workers stay in one
/// parallel loop for all rounds and wait for each other at the end of a round, which costs
/// far less than starting a parallel loop per round. Returns the number of rounds run.
int parallelRounds(const std::vector<std::size_t>& partBegin, int maxRounds,
                   const std::function<void(int round, std::size_t task)>& body,
                   const std::function<bool(int round)>& next);

} // namespace mrt
