#pragma once

#include <chrono>
#include <string>

namespace mrt::cli {

/// A one-line progress bar on stderr, redrawn in place. Silent when stderr is not a
/// terminal, so logs and pipes stay clean.
class ProgressBar {
public:
    explicit ProgressBar(std::string label);
    ~ProgressBar();

    /// Show `done` of `total` steps.
    void update(int done, int total);
    /// Clear the line (before printing something else, or at the end).
    void finish();

private:
    std::string m_label;
    bool m_enabled;
    bool m_drawn = false;
    std::chrono::steady_clock::time_point m_start;
};

} // namespace mrt::cli
