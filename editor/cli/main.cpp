// mrt: the headless command-line tool. Parses arguments and hands off to one command.
#include "CacheFlags.h"
#include "Commands.h"
#include "ExitCode.h"

#include "mrt/util/ParallelFor.h"

#ifdef MRT_HAVE_RENDER
#include "ViewMode.h"
#endif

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

    ScriptCommandOptions script;
    auto* scriptCmd = app.add_subcommand(
        "script", "Run edit scripts headless; exit 0 all pass, 1 a step failed, 2 invalid script");
    scriptCmd->add_option("files", script.files, "Script files (mrt-script JSON)")->required();
    scriptCmd->add_option("--output-dir", script.outputDir,
                          "Folder for the scripts' saves (default: beside each script)");

    SolveOptions solve;
    auto* solveCmd = app.add_subcommand("solve", "Light a level and report power and timings");
    solveCmd->add_option("level", solve.level, "Level file (JSON)")->required();
    solveCmd->add_option("--method", solve.method, "Solver: reference (global) or mrt (modular)")
        ->check(CLI::IsMember({"reference", "mrt"}))
        ->capture_default_str();
    solveCmd->add_option("--k", solve.k, "MRT basis vectors per module")
        ->check(CLI::Range(1, 1024))
        ->capture_default_str();
    solveCmd->add_option("--basis", solve.basis, "MRT basis: hybrid, direct or indirect")
        ->check(CLI::IsMember({"hybrid", "direct", "indirect"}))
        ->capture_default_str();
    solveCmd->add_option("--depth", solve.depth,
                         "MRT propagation: 0 alone, 1 neighbours, 2 two cells away (3, 4 farther)")
        ->check(CLI::Range(0, 4))
        ->capture_default_str();
    solveCmd->add_flag("--no-carry", solve.noCarry,
                       "MRT: drop light still travelling after --depth cells (the default sends "
                       "it on in the next bounce iteration)");
    solveCmd->add_option("--bounce-tolerance", solve.bounceTolerance,
                         "MRT: stop the bounce loop between modules at this relative change")
        ->check(CLI::Range(1e-12, 0.5))
        ->capture_default_str();
    solveCmd->add_option("--probe-direct", solve.probeDirect,
                         "Light probes (levels with objects): their cell's reflected direct "
                         "light from every vertex (exact) or through the basis (basis, faster)")
        ->check(CLI::IsMember({"exact", "basis"}))
        ->capture_default_str();
    solveCmd->add_option("--reconstruct", solve.reconstruct,
                         "MRT: the reconstruction at every vertex in float (fp32) or with its "
                         "operator and the cells' state in bfloat16 (bf16, about 2x faster)")
        ->check(CLI::IsMember({"fp32", "bf16"}))
        ->capture_default_str();
    solveCmd->add_option("--project", solve.project,
                         "MRT: the projection of the direct light onto the basis in float "
                         "(fp32) or with its operator and the direct light in bfloat16 (bf16)")
        ->check(CLI::IsMember({"fp32", "bf16"}))
        ->capture_default_str();
    solveCmd->add_flag("--compare", solve.compare,
                       "With --method mrt: also run the reference and report the error");
    addCacheFlags(*solveCmd, solve.cache);

    PrecomputeOptions precompute;
    auto* precomputeCmd = app.add_subcommand(
        "precompute", "Precompute the module operators into the cache (all five types by default)");
    precomputeCmd->add_option("--types", precompute.types,
                              "Module types to precompute (default: all five)")
        ->delimiter(',');
    precomputeCmd->add_option("--level", precompute.level,
                              "Precompute the module variants this level uses");
    precomputeCmd->add_option("--resolution", precompute.resolution,
                              "Quads per face edge (default 8)")
        ->check(CLI::Range(1, 64));
    precomputeCmd->add_option("--cell-size", precompute.cellSize, "Cell size, metres")
        ->check(CLI::Range(0.01, 1000.0))
        ->capture_default_str();
    precomputeCmd->add_flag("--force", precompute.force, "Recompute even if the cache is valid");
    precomputeCmd->add_flag("--json", precompute.json, "Print one JSON object on stdout");
    addCacheFlags(*precomputeCmd, precompute.cache);

    BenchOptions bench;
    bench.levelsDir = MRT_LEVELS_DIR;
    auto* benchCmd = app.add_subcommand(
        "bench", "Measure what accuracy costs in time: CSV, summary.md and plots");
    benchCmd->add_flag("--quick", bench.quick, "CI smoke run (under two minutes)");
    benchCmd->add_option("--repeats", bench.repeats,
                         "Timed repeats per configuration (default 15 with --quick, else 60)")
        ->check(CLI::Range(1, 1000));
    benchCmd->add_option("--out", bench.outDir, "Output folder")->capture_default_str();
    benchCmd->add_option("--levels", bench.levelsDir, "Folder of the sample levels")
        ->capture_default_str();
    addCacheFlags(*benchCmd, bench.cache);
    solveCmd->add_flag("--json", solve.json, "Print one JSON object on stdout");
    solveCmd->add_option("-o,--output", solve.plyPath, "Write the lit mesh as PLY");
    solveCmd->add_option("--resolution", solve.resolution,
                         "Quads per face edge (default: settings.resolution, else 8)")
        ->check(CLI::Range(1, 64));
    solveCmd->add_option("--tolerance", solve.tolerance, "Reference solve relative tolerance")
        ->check(CLI::Range(1e-12, 0.5))
        ->capture_default_str();

#ifdef MRT_HAVE_RENDER
    RenderOptions render;
    auto* renderCmd = app.add_subcommand("render", "Render a level to PNG offscreen (no display needed)");
    renderCmd->add_option("level", render.level, "Level file (JSON)")->required();
    renderCmd->add_option("-o,--output", render.output, "PNG to write")->required();
    renderCmd->add_option("--width", render.width, "Image width")->check(CLI::Range(16, 8192))->capture_default_str();
    renderCmd->add_option("--height", render.height, "Image height")->check(CLI::Range(16, 8192))->capture_default_str();
    renderCmd->add_option("--view", render.view, "View mode")
        ->check(CLI::IsMember(mrt::render::viewModeNames()))
        ->capture_default_str();
    renderCmd->add_option("--camera-pos", render.cameraPos, "Camera position X,Y,Z (metres)")
        ->expected(3)->delimiter(',');
    renderCmd->add_option("--camera-target", render.cameraTarget, "Camera target X,Y,Z (metres)")
        ->expected(3)->delimiter(',');
    renderCmd->add_option("--exposure", render.exposure, "Linear exposure scale")->capture_default_str();
    renderCmd->add_option("--shadow-size", render.shadowMapSize, "Shadow cube face size (texels)")
        ->check(CLI::Range(32, 4096))->capture_default_str();
    renderCmd->add_flag("--no-overlay", render.noOverlay, "No grid and no light gizmos");
    renderCmd->add_flag("--validation", render.validation, "Enable the Vulkan validation layer");
    renderCmd->add_option("--method", render.method, "Solver (default: settings.method, else mrt)")
        ->check(CLI::IsMember({"mrt", "reference"}));
    renderCmd->add_option("--resolution", render.resolution, "Quads per face edge")->check(CLI::Range(1, 64));
    renderCmd->add_option("--k", render.k, "MRT basis size per module")->check(CLI::Range(1, 1024));
    renderCmd->add_option("--depth", render.depth, "MRT propagation depth")->check(CLI::Range(0, 4));
    renderCmd->add_flag("--no-carry", render.noCarry, "MRT: drop light still travelling after --depth cells");
    renderCmd->add_option("--basis", render.basis, "MRT basis")->check(CLI::IsMember({"hybrid", "direct", "indirect"}));
    renderCmd->add_option("--tolerance", render.tolerance, "Solver tolerance")->check(CLI::Range(1e-12, 0.5));
    renderCmd->add_option("--probe-direct", render.probeDirect,
                          "Light probes: their cell's direct light, exact or basis")
        ->check(CLI::IsMember({"exact", "basis"}));
    renderCmd->add_option("--reconstruct", render.reconstruct,
                          "MRT: the reconstruction in fp32 or bf16")
        ->check(CLI::IsMember({"fp32", "bf16"}));
    renderCmd->add_option("--project", render.project, "MRT: the projection in fp32 or bf16")
        ->check(CLI::IsMember({"fp32", "bf16"}));
#endif

    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        const int code = app.exit(e);
        return code == 0 ? kExitOk : kExitBadInput;
    }
    mrt::setWorkerThreadCount(threads);
    if (*validateCmd)
        return runValidate(validate);
    if (*scriptCmd)
        return runScript(script);
    if (*solveCmd)
        return runSolve(solve);
    if (*precomputeCmd)
        return runPrecompute(precompute);
    if (*benchCmd)
        return runBench(bench);
#ifdef MRT_HAVE_RENDER
    if (*renderCmd)
        return runRender(render);
#endif
    return kExitBadInput;
}
