#pragma once

#include "LitLevel.h"

#include "mrt/runtime/Relighter.h"

#include <condition_variable>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

namespace mrt::editor {

/// Relights level snapshots on a worker thread so the UI never waits for a solve: submit()
/// replaces any snapshot still waiting (only the newest matters), takeResult() hands the UI
/// the newest finished result once.
class RelightWorker {
public:
    RelightWorker();
    ~RelightWorker();
    RelightWorker(const RelightWorker&) = delete;
    RelightWorker& operator=(const RelightWorker&) = delete;

    /// Queue `level` for relighting with `settings`; with `withReference` (error view) the
    /// reference solve of the same snapshot comes along.
    void submit(std::shared_ptr<const Level> level, const RelightSettings& settings,
                bool withReference);
    /// The newest finished result not taken yet.
    std::optional<render::LitLevel> takeResult();
    /// True while a snapshot is being relit or waits.
    bool busy() const;
    /// The last relight error (empty after a success).
    std::string lastError() const;

private:
    void run();

    struct Job {
        std::shared_ptr<const Level> level;
        RelightSettings settings;
        bool withReference = false;
    };
    mutable std::mutex m_mutex;
    std::condition_variable m_wake;
    std::optional<Job> m_pending;
    std::optional<render::LitLevel> m_result;
    std::string m_error;
    bool m_working = false;
    bool m_stop = false;
    std::thread m_thread;
};

} // namespace mrt::editor
