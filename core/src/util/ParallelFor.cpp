#include "mrt/util/ParallelFor.h"

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <mutex>
#include <thread>
#include <vector>

namespace mrt {

namespace {

std::atomic<int> g_threadCount{0};
/// Set on pool threads: a parallel loop started inside one runs serially (no deadlock, no
/// oversubscription).
thread_local bool t_inPool = false;

/// Worker threads kept for the life of the process, so that a parallel loop over a few
/// hundred microseconds of work does not pay for creating threads each time.
class ThreadPool {
public:
    static ThreadPool& instance() {
        static ThreadPool pool;
        return pool;
    }

    /// Run `job` on `helpers` pool threads and the caller; returns when all are done.
    void run(int helpers, const std::function<void()>& job) {
        std::unique_lock lock(m_runMutex); // one parallel loop at a time uses the pool
        grow(helpers);
        {
            std::lock_guard guard(m_mutex);
            m_job = &job;
            m_wanted = helpers;
            m_active.store(helpers, std::memory_order_relaxed);
            ++m_generation;
            m_published.store(m_generation, std::memory_order_release);
        }
        m_wake.notify_all();
        // The caller works too; loops it starts inside the job run serially, like the pool's.
        const bool wasInPool = t_inPool;
        t_inPool = true;
        job();
        t_inPool = wasInPool;
        // Helpers usually finish within microseconds of the caller: spin before sleeping, as
        // a futex wake-up costs more than that (the runtime runs ~20 loops per relight).
        // Briefly (~0.1 ms): on a busy machine the helper may not be running at all, and
        // then sleeping frees the core for it.
        for (int spin = 0; spin < 2000 && m_active.load(std::memory_order_acquire) != 0; ++spin)
            __builtin_ia32_pause();
        std::unique_lock wait(m_mutex);
        m_done.wait(wait, [&] { return m_active.load(std::memory_order_acquire) == 0; });
        m_job = nullptr;
    }

    ~ThreadPool() {
        {
            std::lock_guard guard(m_mutex);
            m_stop = true;
        }
        m_wake.notify_all();
        for (auto& t : m_threads)
            t.join();
    }

private:
    void grow(int count) {
        while (static_cast<int>(m_threads.size()) < count)
            m_threads.emplace_back([this, index = static_cast<int>(m_threads.size())] {
                loop(index);
            });
    }

    void loop(int index) {
        t_inPool = true;
        std::uint64_t seen = 0;
        for (;;) {
            const std::function<void()>* job;
            // Spin briefly before sleeping: the runtime starts loops back to back (a few per
            // bounce iteration), and waking a sleeping thread costs more than the work.
            for (int spin = 0; spin < 20000 && m_published.load(std::memory_order_acquire) == seen;
                 ++spin)
                __builtin_ia32_pause();
            {
                std::unique_lock lock(m_mutex);
                m_wake.wait(lock, [&] { return m_stop || (m_generation != seen && index < m_wanted); });
                if (m_stop)
                    return;
                seen = m_generation;
                job = m_job;
            }
            (*job)();
            // The last helper wakes the caller if it sleeps; taking the mutex orders the
            // notification after the caller's check of m_active (no lost wake-up).
            if (m_active.fetch_sub(1, std::memory_order_acq_rel) == 1) {
                std::lock_guard guard(m_mutex);
                m_done.notify_one();
            }
        }
    }

    std::mutex m_runMutex;
    std::mutex m_mutex;
    std::condition_variable m_wake, m_done;
    std::vector<std::thread> m_threads;
    const std::function<void()>* m_job = nullptr;
    std::uint64_t m_generation = 0;
    std::atomic<std::uint64_t> m_published{0}; ///< m_generation, readable without the lock
    int m_wanted = 0;
    std::atomic<int> m_active{0}; ///< helpers still running the current job
    bool m_stop = false;
};

} // namespace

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
    if (threads <= 1 || t_inPool) {
        body(0, count);
        return;
    }
    std::atomic<std::size_t> next{0};
    const std::function<void()> worker = [&] {
        for (;;) {
            std::size_t c = next.fetch_add(1);
            if (c >= chunks)
                return;
            std::size_t begin = c * grain;
            body(begin, std::min(count, begin + grain));
        }
    };
    ThreadPool::instance().run(threads - 1, worker);
}

} // namespace mrt
