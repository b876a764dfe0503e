#include "mrt/util/ParallelFor.h"

#include <algorithm>
#include <atomic>
#include <thread>
#include <vector>

namespace mrt {

namespace {
std::atomic<int> g_threadCount{0};
}

int workerThreadCount() {
    int n = g_threadCount.load();
    if (n > 0)
        return n;
    return std::max(1u, std::thread::hardware_concurrency());
}

void setWorkerThreadCount(int count) { g_threadCount.store(std::max(0, count)); }

void parallelFor(std::size_t count, std::size_t grain,
                 const std::function<void(std::size_t, std::size_t)>& body) {
    if (count == 0)
        return;
    grain = std::max<std::size_t>(1, grain);
    const std::size_t chunks = (count + grain - 1) / grain;
    const int threads = static_cast<int>(std::min<std::size_t>(workerThreadCount(), chunks));
    if (threads <= 1) {
        body(0, count);
        return;
    }
    std::atomic<std::size_t> next{0};
    auto worker = [&] {
        for (;;) {
            std::size_t c = next.fetch_add(1);
            if (c >= chunks)
                return;
            std::size_t begin = c * grain;
            body(begin, std::min(count, begin + grain));
        }
    };
    std::vector<std::thread> pool;
    pool.reserve(threads - 1);
    for (int t = 1; t < threads; ++t)
        pool.emplace_back(worker);
    worker();
    for (auto& t : pool)
        t.join();
}

} // namespace mrt
