#include "Commands.h"
#include "ExitCode.h"

#include "mrt/level/ScriptRunner.h"

#include <chrono>
#include <cstdio>
#include <filesystem>

namespace mrt::cli {

int runScript(const ScriptCommandOptions& options) {
    int exitCode = kExitOk;
    int passed = 0;
    for (const std::string& file : options.files) {
        ScriptOptions runOptions;
        if (!options.outputDir.empty()) {
            // Several scripts in one call each get their own folder, so their saves never meet.
            runOptions.outputDir = options.files.size() == 1
                                       ? options.outputDir
                                       : (std::filesystem::path(options.outputDir) /
                                          std::filesystem::path(file).stem())
                                             .string();
        }
        ScriptRunner runner(runOptions);
        const auto start = std::chrono::steady_clock::now();
        const ScriptOutcome outcome = runner.runFile(file);
        const double seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        switch (outcome.status) {
        case ScriptStatus::Passed:
            ++passed;
            std::printf("PASS %s (%d steps, %.2f s)\n", file.c_str(), outcome.stepsRun, seconds);
            break;
        case ScriptStatus::Failed:
            std::printf("FAIL %s\n", file.c_str());
            fail(kExitRuntime, outcome.message);
            if (exitCode == kExitOk)
                exitCode = kExitRuntime;
            break;
        case ScriptStatus::Invalid:
            std::printf("INVALID %s\n", file.c_str());
            fail(kExitBadInput, outcome.message);
            exitCode = kExitBadInput;
            break;
        }
        std::fflush(stdout);
    }
    if (options.files.size() > 1)
        std::printf("%d of %zu scripts passed\n", passed, options.files.size());
    return exitCode;
}

} // namespace mrt::cli
