#include "RelightWorker.h"

namespace mrt::editor {

RelightWorker::RelightWorker() : m_thread([this] { run(); }) {}

RelightWorker::~RelightWorker() {
    {
        std::lock_guard lock(m_mutex);
        m_stop = true;
        m_pending.reset();
    }
    m_wake.notify_all();
    m_thread.join();
}

void RelightWorker::submit(std::shared_ptr<const Level> level, const RelightSettings& settings,
                           bool withReference) {
    {
        std::lock_guard lock(m_mutex);
        m_pending = Job{std::move(level), settings, withReference};
    }
    m_wake.notify_one();
}

std::optional<render::LitLevel> RelightWorker::takeResult() {
    std::lock_guard lock(m_mutex);
    std::optional<render::LitLevel> out = std::move(m_result);
    m_result.reset();
    return out;
}

bool RelightWorker::busy() const {
    std::lock_guard lock(m_mutex);
    return m_working || m_pending.has_value();
}

std::string RelightWorker::lastError() const {
    std::lock_guard lock(m_mutex);
    return m_error;
}

void RelightWorker::run() {
    Relighter relighter;
    for (;;) {
        Job job;
        {
            std::unique_lock lock(m_mutex);
            m_wake.wait(lock, [&] { return m_stop || m_pending.has_value(); });
            if (m_stop)
                return;
            job = std::move(*m_pending);
            m_pending.reset();
            m_working = true;
        }
        render::LitLevel lit;
        lit.level = job.level;
        std::string error;
        auto lighting = relighter.relight(*job.level, job.settings);
        if (lighting) {
            lit.lighting = *lighting;
            if (job.withReference) {
                RelightSettings reference = job.settings;
                reference.method = RelightMethod::Reference;
                if (job.settings.method == RelightMethod::Reference) {
                    lit.reference = lit.lighting;
                } else if (auto ref = relighter.relight(*job.level, reference)) {
                    lit.reference = *ref;
                } else {
                    error = ref.error();
                }
            }
        } else {
            error = lighting.error();
        }
        std::lock_guard lock(m_mutex);
        m_working = false;
        m_error = error;
        if (lit.lighting)
            m_result = std::move(lit);
    }
}

} // namespace mrt::editor
