// mrt: the headless command-line tool. Parses arguments and hands off to one command.
#include "Commands.h"
#include "ExitCode.h"

#include "mrt/util/ParallelFor.h"

#include <CLI/CLI.hpp>

int main(int argc, char** argv) {
    using namespace mrt::cli;
    CLI::App app{"mrt: Modular Radiance Transfer level tools (headless)"};
    app.set_version_flag("--version", std::string("mrt ") + MRT_VERSION);
    app.require_subcommand(1);
    int threads = 0;
    app.add_option("--threads", threads, "Worker threads (default: all cores)")
        ->check(CLI::NonNegativeNumber);

    ValidateOptions validate;
    auto* validateCmd = app.add_subcommand("validate", "Check a level file; exit 0 valid, 2 not");
    validateCmd->add_option("level", validate.level, "Level file (JSON)")->required();

    SolveOptions solve;
    auto* solveCmd = app.add_subcommand("solve", "Light a level and report power and timings");
    solveCmd->add_option("level", solve.level, "Level file (JSON)")->required();
    solveCmd->add_option("--method", solve.method, "Solver")
        ->check(CLI::IsMember({"reference"}))
        ->capture_default_str();
    solveCmd->add_flag("--json", solve.json, "Print one JSON object on stdout");
    solveCmd->add_option("-o,--output", solve.plyPath, "Write the lit mesh as PLY");
    solveCmd->add_option("--resolution", solve.resolution,
                         "Quads per face edge (default: settings.resolution, else 8)")
        ->check(CLI::Range(1, 64));
    solveCmd->add_option("--tolerance", solve.tolerance, "Reference solve relative tolerance")
        ->check(CLI::Range(1e-12, 0.5))
        ->capture_default_str();

    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        const int code = app.exit(e);
        return code == 0 ? kExitOk : kExitBadInput;
    }
    mrt::setWorkerThreadCount(threads);
    if (*validateCmd)
        return runValidate(validate);
    if (*solveCmd)
        return runSolve(solve);
    return kExitBadInput;
}
