#pragma once

#include "mrt/level/LevelEditor.h"
#include "mrt/level/Script.h"
#include "mrt/runtime/Relighter.h"

#include <map>
#include <memory>
#include <string>

namespace mrt {

/// How a script run ended.
enum class ScriptStatus : std::uint8_t {
    Passed,  ///< every step ran and every expectation held
    Failed,  ///< an expectation did not hold, or a step could not run (message says which)
    Invalid, ///< the script file itself was refused (unreadable, bad JSON, bad step)
};

/// Outcome of one script: for `mrt script` and the tests.
struct ScriptOutcome {
    ScriptStatus status = ScriptStatus::Passed;
    std::string message; ///< "<script>: steps[4] (expect cell): ..." when not Passed
    int failedStep = -1; ///< index of the failing step, -1 when none
    int stepsRun = 0;    ///< steps completed
};

/// Where a script run reads and writes files.
struct ScriptOptions {
    /// Folder for relative save paths; empty: the script's folder. Created when missing.
    std::string outputDir;
};

/// Runs scripts headless through the same LevelEditor commands as the GUI, with lighting
/// from Relighter. A run stops at the first failing step.
class ScriptRunner {
public:
    explicit ScriptRunner(ScriptOptions options = {});
    ~ScriptRunner();
    ScriptRunner(const ScriptRunner&) = delete;
    ScriptRunner& operator=(const ScriptRunner&) = delete;

    /// Run a parsed script from its start level (or an empty one).
    ScriptOutcome run(const Script& script);
    /// Load, parse and run a script file.
    ScriptOutcome runFile(const std::string& path);

    /// The editor of the last run, as the run left it (for tests).
    const LevelEditor& editor() const { return m_editor; }

private:
    struct Run;

    LevelEditor m_editor;
    ScriptOptions m_options;
    Relighter m_relighter;
};

} // namespace mrt
