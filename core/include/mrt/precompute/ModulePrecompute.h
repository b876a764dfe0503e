#pragma once

#include "mrt/precompute/InterfaceField.h"
#include "mrt/precompute/LightingPrior.h"
#include "mrt/precompute/ModuleBasis.h"

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace mrt {

/// Version of the transport code that produces cached data. Bump it whenever the
/// discretization, form factors, prior or basis construction change, so old caches are
/// recomputed instead of silently used.
inline constexpr std::uint32_t kTransportVersion = 3;

/// Everything a precompute depends on besides the module variant.
struct PrecomputeSettings {
    int resolution = kDefaultResolution; ///< quads per face edge
    double cellSize = 4.0;               ///< metres
    PriorSettings prior;
    BasisSettings basis;
    InterfaceSettings interfaces;
    /// In-module bounces of the transfer T: 0 every one (direct inversion, the default), N > 0
    /// the first N (computeInModuleTransfer).
    int bounces = 0;
};

/// What is precomputed once: a module type with its albedos (overrides applied).
struct ModuleVariant {
    ModuleType type = ModuleType::Cross;
    Materials materials;

    /// True when every surface group has R = G = B: one colour channel suffices.
    bool grey() const;
    bool operator==(const ModuleVariant& o) const {
        return type == o.type && materials == o.materials;
    }
};

/// Wall-clock cost of one module's precompute, milliseconds.
struct PrecomputeTimings {
    double transfer = 0; ///< in-module transfer T (form factors + all-bounce inverse)
    double prior = 0;    ///< direct-light samples
    double bases = 0;    ///< the SVDs of all bases and channels
};

/// The precomputed operators of one module variant, in its local frame. Rotation permutes
/// sides only, so one set serves every placement.
struct PrecomputedModule {
    ModuleVariant variant;
    int resolution = kDefaultResolution;
    double cellSize = 4.0;
    bool grey = false;
    int vertexCount = 0;
    int priorSamples = 0;
    /// bases[channel][basis type]; a grey variant fills channel 0 only.
    std::array<std::array<ModuleBasis, kBasisTypeCount>, 3> bases;
    PrecomputeTimings timings;

    const ModuleBasis& basis(int channel, BasisType type) const {
        return bases[grey ? 0 : channel][static_cast<int>(type)];
    }
    int channelCount() const { return grey ? 1 : 3; }
};

/// Run the whole precompute of one variant: transfer, prior, bases. With `interfaces`, the
/// prior also holds the light each open side can inject (Pin of every field basis vector), so
/// the basis spans light arriving from neighbours.
PrecomputedModule precomputeModule(const ModuleVariant& variant,
                                   const PrecomputeSettings& settings,
                                   const InterfaceOperators* interfaces = nullptr);

/// Key of the interface operators (shared by all variants of a resolution and cell size).
std::uint64_t interfaceKey(const PrecomputeSettings& settings);

/// A stable 64-bit key of everything the result depends on: module definition (type and
/// open sides), albedos, resolution, cell size, prior, basis settings and kTransportVersion.
std::uint64_t precomputeKey(const ModuleVariant& variant, const PrecomputeSettings& settings);

/// The variant of the module placed in `cell` of `level` (its materials with overrides).
ModuleVariant moduleVariantOf(const Level& level, int cellIndex);

/// The distinct variants of `level`'s cells, in order of first use, and each cell's index
/// into them (what the solver and the probes group their cells by).
struct LevelVariants {
    std::vector<ModuleVariant> variants;
    std::vector<int> ofCell;
};
LevelVariants levelVariants(const Level& level);

} // namespace mrt
