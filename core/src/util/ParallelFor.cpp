#include "mrt/util/ParallelFor.h"

#include "mrt/util/Check.h"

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
/// 0 on the thread that starts a parallel loop, i + 1 on the pool's i-th helper.
thread_local int t_worker = 0;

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
        t_worker = index + 1;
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
    // Asked once: glibc answers hardware_concurrency() by reading /sys (open, read, close),
    // and every parallel loop asks. On this VM those syscalls cost a relight of cedec_scale
    // 15 us of its 71 (86 us with the default thread count against 71 with it set to 2, in a
    // loop outside the repository): the processes that kept the default (mrt bench, the
    // editor) timed 20 % slower than one that set it.
    static const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    return cores;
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

namespace {

/// A part's next unclaimed task, tagged with the round it belongs to: round << 32 | task.
struct alignas(64) Claim {
    std::atomic<std::uint64_t> value{0};
};

/// Claim the next task of `round` below `end`; false once they are all claimed, or when the
/// counter has moved on to a later round (a worker that fell behind never takes its tasks).
bool claimTask(Claim& claim, std::uint64_t round, std::size_t end, std::size_t& task) {
    std::uint64_t v = claim.value.load(std::memory_order_relaxed);
    for (;;) {
        if ((v >> 32) != round || (v & 0xffffffffu) >= end)
            return false;
        if (claim.value.compare_exchange_weak(v, v + 1, std::memory_order_relaxed)) {
            task = static_cast<std::size_t>(v & 0xffffffffu);
            return true;
        }
    }
}

/// Spin until `done()`, pausing; then yield the core, in case the thread waited for is not
/// running (a busy machine) and needs it.
template <class Done> void spinUntil(Done done) {
    for (int spin = 0; !done(); ++spin) {
        if (spin < 4000)
            __builtin_ia32_pause();
        else
            std::this_thread::yield();
    }
}

} // namespace

int parallelRounds(const std::vector<std::size_t>& partBegin, int maxRounds,
                   const std::function<void(int round, std::size_t task)>& body,
                   const std::function<bool(int round)>& next) {
    MRT_CHECK(!partBegin.empty() && partBegin.front() == 0, "parts must start at task 0");
    const std::size_t parts = partBegin.size() - 1;
    const std::size_t count = partBegin.back();
    MRT_CHECK(count < (std::size_t{1} << 32), "%zu tasks", count);
    if (maxRounds <= 0)
        return 0;
    const int threads = static_cast<int>(std::min<std::size_t>(workerThreadCount(), count));
    if (threads <= 1 || t_inPool) {
        for (int r = 0; r < maxRounds; ++r) {
            for (std::size_t i = 0; i < count; ++i)
                body(r, i);
            if (!next(r) || r + 1 >= maxRounds)
                return r + 1;
        }
        return 0;
    }
    // Two sets of claim counters, for even and odd rounds: the worker that ends round r
    // sets up round r + 1's (the set round r - 1 used) before it opens that round.
    std::vector<Claim> claims(2 * parts);
    auto arm = [&](int round) {
        for (std::size_t p = 0; p < parts; ++p)
            claims[(round % 2) * parts + p].value.store(
                static_cast<std::uint64_t>(round) << 32 | partBegin[p], std::memory_order_relaxed);
    };
    arm(0);
    alignas(64) std::atomic<int> open{0};          // the round the workers are in
    alignas(64) std::atomic<bool> finished{false};  // no round follows `open - 1`
    alignas(64) std::atomic<std::uint64_t> completed{0}; // tasks done, over all rounds
    const std::function<void()> worker = [&] {
        const std::size_t own = static_cast<std::size_t>(t_worker) % parts;
        for (;;) {
            const int round = open.load(std::memory_order_acquire);
            if (finished.load(std::memory_order_acquire))
                return;
            std::uint64_t mine = 0;
            for (std::size_t step = 0; step < parts; ++step) {
                const std::size_t p = (own + step) % parts;
                std::size_t task;
                while (claimTask(claims[(round % 2) * parts + p], static_cast<std::uint64_t>(round),
                                 partBegin[p + 1], task)) {
                    body(round, task);
                    ++mine;
                }
            }
            // Adding what this worker did publishes it (acq_rel); the worker that brings the
            // count to the end of the round has seen every task's writes, and decides.
            const std::uint64_t end = static_cast<std::uint64_t>(round + 1) * count;
            if (mine > 0 && completed.fetch_add(mine, std::memory_order_acq_rel) + mine == end) {
                const bool more = next(round) && round + 1 < maxRounds;
                if (more)
                    arm(round + 1);
                else
                    finished.store(true, std::memory_order_relaxed);
                open.store(round + 1, std::memory_order_release);
            } else {
                spinUntil([&] { return open.load(std::memory_order_acquire) != round; });
            }
        }
    };
    ThreadPool::instance().run(threads - 1, worker);
    return open.load(std::memory_order_relaxed);
}

void parallelForParts(const std::vector<std::size_t>& partBegin,
                      const std::function<void(std::size_t task)>& body) {
    // One round of parallelRounds: the same claims, per part, with the same preference.
    parallelRounds(partBegin, 1, [&](int, std::size_t task) { body(task); },
                   [](int) { return false; });
}

} // namespace mrt
