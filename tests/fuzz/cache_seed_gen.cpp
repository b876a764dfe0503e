// Writes the seed corpus of the cache fuzz target: a real module cache file and a real
// interface operators file (resolution 1, a small prior), each whole (mode 0 / 1) and as a
// bare payload (mode 2 / 3), with the key the target expects. Generated at build time, not
// committed. Usage: cache_seed_gen OUTPUT_DIR
#include "CacheFuzzKey.h"

#include "mrt/precompute/ModuleCache.h"
#include "mrt/util/AtomicFile.h"

#include <cstdio>
#include <filesystem>
#include <fstream>

namespace {

void writeSeed(const std::string& path, char mode, const std::string& bytes) {
    std::ofstream(path, std::ios::binary | std::ios::trunc) << mode << bytes;
}

} // namespace

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: cache_seed_gen OUTPUT_DIR\n");
        return 2;
    }
    namespace fs = std::filesystem;
    const fs::path out = argv[1];
    fs::create_directories(out);
    mrt::PrecomputeSettings settings;
    settings.resolution = 1;
    settings.prior.samples = 40;
    settings.basis.kMax = 4;
    settings.interfaces.positions = 1;
    settings.interfaces.directions = 2;
    settings.interfaces.basis = 2;
    settings.interfaces.raysPerBin = 1;
    const mrt::InterfaceOperators ops = mrt::computeInterfaceOperators(
        settings.resolution, settings.cellSize, settings.interfaces, settings.prior.samples);
    int written = 0;
    for (mrt::ModuleType type : {mrt::ModuleType::Corner, mrt::ModuleType::DeadEnd}) {
        mrt::ModuleVariant variant{type, {}};
        if (type == mrt::ModuleType::Corner)
            variant.materials.wall = {0.7, 0.3, 0.2}; // coloured: three channels
        const mrt::PrecomputedModule module = mrt::precomputeModule(variant, settings, &ops);
        const fs::path file = out / "module.tmp";
        if (!mrt::writeCacheFile(file.string(), module, mrt::fuzz::kCacheFuzzKey))
            return 1;
        const std::string bytes = *mrt::readFile(file.string());
        fs::remove(file);
        const std::string name = mrt::moduleTypeName(type);
        writeSeed((out / (name + "-file")).string(), 0, bytes);
        writeSeed((out / (name + "-payload")).string(), 2, bytes.substr(48));
        written += 2;
    }
    const fs::path file = out / "interfaces.tmp";
    if (!mrt::writeInterfaceFile(file.string(), ops, mrt::fuzz::kCacheFuzzKey))
        return 1;
    const std::string bytes = *mrt::readFile(file.string());
    fs::remove(file);
    writeSeed((out / "interfaces-file").string(), 1, bytes);
    writeSeed((out / "interfaces-payload").string(), 3, bytes.substr(48));
    std::printf("cache_seed_gen: %d seeds in %s\n", written + 2, out.string().c_str());
    return 0;
}
