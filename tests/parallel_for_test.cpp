// The worker loops of core/util: every task runs exactly once whatever the worker count and
// the parts, and parallelRounds' rounds are ordered (a task sees every write of the round
// before it), which the bounce loop's Jacobi iteration relies on.
#include "mrt/util/ParallelFor.h"

#include <gtest/gtest.h>

#include <atomic>
#include <vector>

namespace mrt {
namespace {

/// Sets the worker count for one test and restores the default after it.
class Workers {
public:
    explicit Workers(int count) { setWorkerThreadCount(count); }
    ~Workers() { setWorkerThreadCount(0); }
};

const std::vector<std::vector<std::size_t>> kParts = {
    {0, 12},              // one part
    {0, 6, 12},           // two equal parts
    {0, 1, 40},           // very unequal: the first worker helps with the second part
    {0, 0, 9},            // an empty part
    {0, 3, 3, 7, 20},     // more parts than workers, one of them empty
    {0},                  // no tasks at all
};

TEST(ParallelForParts, RunsEveryTaskOnceForAnyWorkerCountAndParts) {
    for (int workers : {1, 2, 3, 8})
        for (const auto& parts : kParts) {
            Workers scope(workers);
            std::vector<std::atomic<int>> runs(parts.back());
            parallelForParts(parts, [&](std::size_t task) { runs[task].fetch_add(1); });
            for (std::size_t t = 0; t < runs.size(); ++t)
                EXPECT_EQ(runs[t].load(), 1) << "task " << t << ", " << workers << " workers, "
                                             << parts.size() - 1 << " parts";
        }
}

TEST(ParallelForPartsDeathTest, StopsOnPartsThatDoNotStartAtTaskZero) {
    // A caller bug (MRT_CHECK): the tasks before the first part would never run.
    EXPECT_DEATH(parallelForParts({2, 5}, [](std::size_t) {}), "parts must start at task 0");
    EXPECT_DEATH(parallelForParts({}, [](std::size_t) {}), "parts must start at task 0");
}

TEST(ParallelRounds, EveryRoundSeesAllOfTheRoundBefore) {
    for (int workers : {1, 2, 4})
        for (const auto& parts : kParts) {
            Workers scope(workers);
            const std::size_t count = parts.back();
            // Each task writes its round into its own slot, and checks that every slot holds
            // the round before: a worker that ran ahead into the next round, before the
            // others had finished, would find a slot still two rounds back.
            std::vector<int> value(count, -1);
            std::atomic<int> stale{0}, calls{0};
            std::vector<int> decided;
            const int rounds = parallelRounds(
                parts, 100,
                [&](int round, std::size_t task) {
                    for (std::size_t j = 0; j < count; ++j) {
                        const int v = __atomic_load_n(&value[j], __ATOMIC_RELAXED);
                        if (v != round - 1 && v != round)
                            stale.fetch_add(1);
                    }
                    __atomic_store_n(&value[task], round, __ATOMIC_RELAXED);
                    calls.fetch_add(1);
                },
                [&](int round) {
                    // Runs once per round, after all of its tasks: they all hold `round`.
                    for (std::size_t j = 0; j < count; ++j)
                        if (value[j] != round)
                            stale.fetch_add(1);
                    decided.push_back(round);
                    return round < 6;
                });
            EXPECT_EQ(rounds, 7);
            EXPECT_EQ(stale.load(), 0) << workers << " workers, " << parts.size() - 1 << " parts";
            EXPECT_EQ(calls.load(), static_cast<int>(7 * count));
            EXPECT_EQ(decided, (std::vector<int>{0, 1, 2, 3, 4, 5, 6}));
        }
}

TEST(ParallelRounds, StopsAtTheMostRoundsAllowed) {
    for (int workers : {1, 2}) {
        Workers scope(workers);
        int decisions = 0;
        std::atomic<int> calls{0};
        const int rounds = parallelRounds(
            {0, 5, 10}, 4, [&](int, std::size_t) { calls.fetch_add(1); },
            [&](int) {
                ++decisions;
                return true; // always another: the cap ends it
            });
        EXPECT_EQ(rounds, 4);
        EXPECT_EQ(decisions, 4); // the last round is still reported (the solver marks it)
        EXPECT_EQ(calls.load(), 40);
    }
}

TEST(ParallelRounds, NoRoundsAllowedRunsNothing) {
    for (int workers : {1, 2}) {
        Workers scope(workers);
        std::atomic<int> calls{0}, decisions{0};
        EXPECT_EQ(parallelRounds({0, 3, 6}, 0, [&](int, std::size_t) { calls.fetch_add(1); },
                                 [&](int) {
                                     decisions.fetch_add(1);
                                     return true;
                                 }),
                  0);
        EXPECT_EQ(calls.load(), 0) << workers << " workers";
        EXPECT_EQ(decisions.load(), 0) << workers << " workers";
    }
}

TEST(ParallelRounds, InsideAParallelLoopRunsOnItsOwnThread) {
    Workers scope(2);
    std::atomic<int> calls{0};
    parallelFor(4, 1, [&](std::size_t, std::size_t) {
        const int rounds = parallelRounds(
            {0, 2, 4}, 10, [&](int, std::size_t) { calls.fetch_add(1); },
            [](int round) { return round < 2; });
        EXPECT_EQ(rounds, 3);
    });
    EXPECT_EQ(calls.load(), 4 * 3 * 4);
}

} // namespace
} // namespace mrt
