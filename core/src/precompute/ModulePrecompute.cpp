#include "mrt/precompute/ModulePrecompute.h"

#include "mrt/precompute/InModuleTransfer.h"

#include <chrono>
#include <cstdio>
#include <cstring>

namespace mrt {

namespace {

double msSince(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
        .count();
}

/// FNV-1a over bytes: stable across runs and machines (unlike std::hash).
std::uint64_t fnv1a(const void* data, std::size_t size, std::uint64_t h) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < size; ++i) {
        h ^= p[i];
        h *= 0x100000001b3ull;
    }
    return h;
}

} // namespace

bool ModuleVariant::grey() const {
    for (SurfaceGroup g : {SurfaceGroup::Floor, SurfaceGroup::Ceiling, SurfaceGroup::Wall}) {
        const Vec3& a = materials[g];
        if (a.x != a.y || a.y != a.z)
            return false;
    }
    return true;
}

std::uint64_t precomputeKey(const ModuleVariant& variant, const PrecomputeSettings& settings) {
    // A textual description with exact (hex-float) numbers, hashed: readable when debugging.
    char text[768];
    const Materials& m = variant.materials;
    std::snprintf(text, sizeof text,
                  "transport %u; module %s open %u; albedo %a %a %a %a %a %a %a %a %a; "
                  "resolution %d; cell %a; prior samples %d; kmax %d floor %a truncation %a; "
                  "interfaces %d %d %d %d",
                  kTransportVersion, moduleTypeName(variant.type),
                  static_cast<unsigned>(openSidesAtRotation0(variant.type).bits), m.floor.x,
                  m.floor.y, m.floor.z, m.ceiling.x, m.ceiling.y, m.ceiling.z, m.wall.x,
                  m.wall.y, m.wall.z, settings.resolution, settings.cellSize,
                  settings.prior.samples, settings.basis.kMax, settings.basis.priorFloor,
                  settings.basis.truncation, settings.interfaces.positions,
                  settings.interfaces.directions, settings.interfaces.basis,
                  settings.interfaces.raysPerBin);
    // Truncated bounces are named only when asked for: the default's key, and every cache
    // written before the setting existed, stay valid.
    std::size_t length = std::strlen(text);
    if (settings.bounces > 0)
        length += static_cast<std::size_t>(std::snprintf(text + length, sizeof text - length,
                                                         "; bounces %d", settings.bounces));
    return fnv1a(text, length, 0xcbf29ce484222325ull);
}

std::uint64_t interfaceKey(const PrecomputeSettings& settings) {
    char text[256];
    std::snprintf(text, sizeof text,
                  "interfaces; transport %u; resolution %d; cell %a; prior samples %d; "
                  "positions %d directions %d basis %d rays %d",
                  kTransportVersion, settings.resolution, settings.cellSize,
                  settings.prior.samples, settings.interfaces.positions,
                  settings.interfaces.directions, settings.interfaces.basis,
                  settings.interfaces.raysPerBin);
    return fnv1a(text, std::strlen(text), 0xcbf29ce484222325ull);
}

PrecomputedModule precomputeModule(const ModuleVariant& variant,
                                   const PrecomputeSettings& settings,
                                   const InterfaceOperators* interfaces) {
    PrecomputedModule out;
    out.variant = variant;
    out.resolution = settings.resolution;
    out.cellSize = settings.cellSize;
    out.grey = variant.grey();
    const ModuleMesh mesh(variant.type, settings.resolution, settings.cellSize);
    out.vertexCount = static_cast<int>(mesh.vertices().size());

    auto t = std::chrono::steady_clock::now();
    const InModuleTransfer transfer =
        computeInModuleTransfer(mesh, variant.materials, settings.bounces);
    out.timings.transfer = msSince(t);

    t = std::chrono::steady_clock::now();
    LightingPrior lightingPrior = buildLightingPrior(mesh, settings.prior);
    if (interfaces) {
        // Light arriving through each open side: Pin of every field basis vector.
        std::vector<Eigen::VectorXd> injected;
        for (Side side : kAllSides) {
            const Eigen::MatrixXd& pin =
                interfaces->irradianceFromField[static_cast<int>(variant.type)]
                                               [static_cast<int>(side)];
            for (Eigen::Index j = 0; j < pin.cols(); ++j)
                if (pin.col(j).norm() > 0)
                    injected.push_back(pin.col(j));
        }
        PriorSampleSet set{"interfaces",
                           Eigen::MatrixXd(mesh.vertices().size(), injected.size())};
        for (std::size_t c = 0; c < injected.size(); ++c)
            set.columns.col(static_cast<Eigen::Index>(c)) = injected[c];
        lightingPrior.append(std::move(set));
    }
    const Eigen::MatrixXd prior = lightingPrior.matrix();
    out.priorSamples = static_cast<int>(prior.cols());
    out.timings.prior = msSince(t);

    t = std::chrono::steady_clock::now();
    Eigen::VectorXd area(out.vertexCount);
    for (int i = 0; i < out.vertexCount; ++i)
        area(i) = mesh.vertices()[i].area;
    for (int c = 0; c < out.channelCount(); ++c)
        out.bases[c] = buildModuleBases(transfer.transfer[c], prior, area, settings.basis);
    out.timings.bases = msSince(t);
    return out;
}

ModuleVariant moduleVariantOf(const Level& level, int cellIndex) {
    const Cell& cell = level.cells[cellIndex];
    return {cell.module, cell.material.appliedTo(level.materials)};
}

LevelVariants levelVariants(const Level& level) {
    LevelVariants out;
    out.ofCell.reserve(level.cells.size());
    for (std::size_t c = 0; c < level.cells.size(); ++c) {
        const ModuleVariant v = moduleVariantOf(level, static_cast<int>(c));
        std::size_t g = 0;
        while (g < out.variants.size() && !(out.variants[g] == v))
            ++g;
        if (g == out.variants.size())
            out.variants.push_back(v);
        out.ofCell.push_back(static_cast<int>(g));
    }
    return out;
}

} // namespace mrt
