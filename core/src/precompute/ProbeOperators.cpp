#include "mrt/precompute/ProbeOperators.h"

#include "CacheIO.h"

#include "mrt/runtime/SphericalHarmonics.h"
#include "mrt/util/Check.h"
#include "mrt/util/ParallelFor.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <mutex>
#include <numbers>

namespace mrt {

using namespace cacheio;

namespace {

constexpr double kPi = std::numbers::pi;
/// Sub-samples per cell edge when integrating what a probe sees: a surface triangle is split
/// into (kSamplesPerCellEdge / resolution)^2 pieces, an opening into kSamplesPerCellEdge^2.
/// At 4 m cells that is 6 cm pieces, seen from at least s / (2 grid) = 67 cm (grid 3): the
/// solid-angle quadrature is accurate to about 0.1%.
constexpr int kSamplesPerCellEdge = 64;

Vec3 localProbePosition(int slot, const ProbeSettings& settings, double s) {
    const int grid = settings.grid;
    const int ix = slot % grid, iz = (slot / grid) % grid, iy = slot / (grid * grid);
    return Vec3{settings.coordinate(ix), settings.coordinate(iy), settings.coordinate(iz)} * s;
}

/// S of one module type: (probes * 9) x vertices.
Eigen::MatrixXd computeShFromRadiosity(const ModuleMesh& mesh, const ProbeSettings& settings) {
    const int probes = settings.grid * settings.grid * settings.grid;
    const int n = static_cast<int>(mesh.vertices().size());
    const int m = std::max(2, (kSamplesPerCellEdge + mesh.resolution() - 1) / mesh.resolution());
    // Barycentric sub-sample points of a triangle: centroids of its m^2 equal pieces.
    std::vector<std::array<double, 2>> pieces;
    for (int i = 0; i < m; ++i)
        for (int j = 0; i + j < m; ++j) {
            pieces.push_back({(i + 1.0 / 3) / m, (j + 1.0 / 3) / m});
            if (i + j + 2 <= m)
                pieces.push_back({(i + 2.0 / 3) / m, (j + 2.0 / 3) / m});
        }
    Eigen::MatrixXd out = Eigen::MatrixXd::Zero(probes * kShCount, n);
    parallelFor(static_cast<std::size_t>(probes), 1, [&](std::size_t begin, std::size_t end) {
        for (std::size_t p = begin; p < end; ++p) {
            const Vec3 x = localProbePosition(static_cast<int>(p), settings, mesh.cellSize());
            for (const auto& tri : mesh.triangles()) {
                const ModuleVertex& va = mesh.vertices()[tri[0]];
                const Vec3 a = va.position, b = mesh.vertices()[tri[1]].position,
                           c = mesh.vertices()[tri[2]].position;
                const double pieceArea = 0.5 * length(cross(b - a, c - a)) / pieces.size();
                for (const auto& [u, v] : pieces) {
                    // Radiance b / pi interpolated linearly across the triangle, seen over
                    // the piece's solid angle cos / r^2 dA.
                    const Vec3 q = a + (b - a) * u + (c - a) * v;
                    const Vec3 d = q - x;
                    const double r2 = dot(d, d);
                    const Vec3 w = d / std::sqrt(r2);
                    const double cosAtSurface = -dot(w, va.normal);
                    if (cosAtSurface <= 0)
                        continue;
                    const double solidAngle = pieceArea * cosAtSurface / r2;
                    const auto y = shBasis(w);
                    const double weights[3] = {1 - u - v, u, v};
                    for (int i = 0; i < kShCount; ++i) {
                        const double e = shCosineLobe(shBand(i)) * y[i] * solidAngle / kPi;
                        for (int k = 0; k < 3; ++k)
                            out(static_cast<Eigen::Index>(p) * kShCount + i, tri[k]) +=
                                weights[k] * e;
                    }
                }
            }
        }
    });
    return out;
}

} // namespace

Vec3 ProbeOperators::probePosition(int slot) const {
    return localProbePosition(slot, settings, cellSize);
}

Eigen::MatrixXd computeProbeFieldBinOperator(double cellSize, Side side,
                                             const InterfaceSettings& interfaces,
                                             const ProbeSettings& settings) {
    const int probes = settings.grid * settings.grid * settings.grid;
    const double s = cellSize;
    const SideFrame frame = entryFrame(side, s);
    const int m = kSamplesPerCellEdge;
    const double pieceArea = (s / m) * (s / m);
    Eigen::MatrixXd out = Eigen::MatrixXd::Zero(probes * kShCount, interfaces.binCount());
    for (int p = 0; p < probes; ++p) {
        const Vec3 x = localProbePosition(p, settings, s);
        for (int ia = 0; ia < m; ++ia)
            for (int ih = 0; ih < m; ++ih) {
                // Light crossing the opening at q towards the probe travels along d; the
                // probe sees it looking along -d, over the piece's solid angle.
                const double a = (ia + 0.5) / m, h = (ih + 0.5) / m;
                const Vec3 q = frame.origin + (frame.right * a + frame.up * h) * s;
                const Vec3 toProbe = x - q;
                const double r2 = dot(toProbe, toProbe);
                const Vec3 d = toProbe / std::sqrt(r2);
                const double cosAtOpening = dot(d, frame.inward);
                if (cosAtOpening <= 0)
                    continue;
                double u, v;
                diskToSquare(dot(d, frame.right), dot(d, frame.up), u, v);
                const int bin = fieldBinIndex(interfaces, a, h, 0.5 * (u + 1), 0.5 * (v + 1));
                const double solidAngle = pieceArea * cosAtOpening / r2;
                const auto y = shBasis(-d);
                for (int i = 0; i < kShCount; ++i)
                    out(p * kShCount + i, bin) += shCosineLobe(shBand(i)) * y[i] * solidAngle;
            }
    }
    return out;
}

ProbeOperators computeProbeOperators(int resolution, double cellSize,
                                     const InterfaceOperators& interfaces,
                                     const ProbeSettings& settings) {
    MRT_CHECK(settings.grid >= 1 && settings.grid <= 16 && settings.inset >= 0 &&
                  settings.inset < 0.5,
              "probe grid %d, inset %g", settings.grid, settings.inset);
    ProbeOperators ops;
    ops.settings = settings;
    ops.resolution = resolution;
    ops.cellSize = cellSize;
    ops.fieldBasis = interfaces.basisSize();
    const InterfaceSettings& is = interfaces.settings;
    std::array<Eigen::MatrixXd, 4> fieldView;
    for (Side side : kAllSides)
        fieldView[static_cast<int>(side)] =
            computeProbeFieldBinOperator(cellSize, side, is, settings) *
            interfaces.fieldBasis;

    for (ModuleType type : kAllModuleTypes) {
        ProbeTypeOperators& t = ops.types[static_cast<int>(type)];
        const ModuleMesh mesh(type, resolution, cellSize);
        t.shFromRadiosity = computeShFromRadiosity(mesh, settings);
        const SideSet open = openSidesAtRotation0(type);
        for (Side side : kAllSides)
            if (open.has(side))
                t.shFromField[static_cast<int>(side)] = fieldView[static_cast<int>(side)];
    }
    return ops;
}

const char* probeDirectName(ProbeDirect direct) {
    return direct == ProbeDirect::Basis ? "basis" : "exact";
}

std::optional<ProbeDirect> probeDirectFromName(const std::string& name) {
    if (name == "exact")
        return ProbeDirect::Exact;
    if (name == "basis")
        return ProbeDirect::Basis;
    return std::nullopt;
}

std::uint64_t probeOperatorKey(const PrecomputeSettings& precompute, const ProbeSettings& probes) {
    char text[256];
    std::snprintf(text, sizeof text,
                  "probes %u; interfaces %016llx; grid %d; inset %a; samples %d",
                  kProbeOperatorVersion,
                  static_cast<unsigned long long>(interfaceKey(precompute)), probes.grid,
                  probes.insetFraction(), kSamplesPerCellEdge);
    return fnv1a(text);
}

std::string probeOperatorPath(const ModuleCache& cache, const ProbeSettings& probes) {
    char name[64];
    if (probes.grid == ProbeSettings{}.grid && probes.inset == ProbeSettings{}.inset)
        std::snprintf(name, sizeof name, "probes-r%d.mrtc", cache.settings().resolution);
    else
        std::snprintf(name, sizeof name, "probes-r%d-g%d-i%03d.mrtc", cache.settings().resolution,
                      probes.grid, static_cast<int>(std::lround(1000 * probes.insetFraction())));
    return cache.directory() + "/" + name;
}

Status writeProbeOperatorFile(const std::string& path, const ProbeOperators& ops,
                              std::uint64_t key) {
    Writer w;
    w.put<std::int32_t>(ops.settings.grid);
    w.put<double>(ops.settings.inset);
    w.put<std::int32_t>(ops.resolution);
    w.put<double>(ops.cellSize);
    w.put<std::int32_t>(ops.fieldBasis);
    for (const ProbeTypeOperators& t : ops.types) {
        w.put(t.shFromRadiosity);
        for (const Eigen::MatrixXd& v : t.shFromField)
            w.put(v);
    }
    return writeCachePayload(path, w.bytes(), key);
}

Result<ProbeOperators> readProbeOperatorFile(const std::string& path, std::uint64_t expectedKey) {
    auto payload = readCachePayload(path, expectedKey);
    if (!payload)
        return Error{payload.error()};
    Reader r(*payload);
    ProbeOperators ops;
    ops.settings.grid = r.get<std::int32_t>();
    ops.settings.inset = r.get<double>();
    ops.resolution = r.get<std::int32_t>();
    ops.cellSize = r.get<double>();
    ops.fieldBasis = r.get<std::int32_t>();
    bool shaped = r.ok() && ops.settings.grid >= 1 && ops.settings.grid <= 16 &&
                  ops.settings.inset >= 0 && ops.settings.inset < 0.5 &&
                  ops.resolution >= 1 && ops.resolution <= kMaxResolution && ops.cellSize > 0 &&
                  std::isfinite(ops.cellSize);
    const Eigen::Index rows = shaped ? Eigen::Index{ops.probesPerCell()} * kShCount : 0;
    for (int type = 0; shaped && type < kModuleTypeCount; ++type) {
        ProbeTypeOperators& t = ops.types[type];
        t.shFromRadiosity = r.matrix();
        const SideSet open = openSidesAtRotation0(static_cast<ModuleType>(type));
        for (int side = 0; side < 4; ++side) {
            t.shFromField[side] = r.matrix();
            const Eigen::MatrixXd& v = t.shFromField[side];
            shaped = shaped && (open.has(static_cast<Side>(side))
                                    ? v.rows() == rows && v.cols() == ops.fieldBasis
                                    : v.size() == 0);
        }
        const ModuleMesh mesh(static_cast<ModuleType>(type), ops.resolution, ops.cellSize);
        shaped = shaped && r.ok() && t.shFromRadiosity.rows() == rows &&
                 t.shFromRadiosity.cols() == static_cast<Eigen::Index>(mesh.vertices().size());
    }
    if (!r.ok() || !r.atEnd() || !shaped)
        return Error{path + ": cache payload is malformed"};
    return ops;
}

std::shared_ptr<const ProbeOperators> probeOperators(ModuleCache& cache,
                                                     const ProbeSettings& probes,
                                                     const CacheLog& log) {
    // One copy per file and key for the life of the process: relights after a layout edit
    // find them here.
    static std::mutex mutex;
    static std::map<std::pair<std::string, std::uint64_t>, std::shared_ptr<const ProbeOperators>>
        loaded;
    const std::uint64_t key = probeOperatorKey(cache.settings(), probes);
    const std::string path = probeOperatorPath(cache, probes);
    std::lock_guard lock(mutex);
    if (auto it = loaded.find({path, key}); it != loaded.end())
        return it->second;
    std::error_code ec;
    if (std::filesystem::exists(path, ec)) {
        auto read = readProbeOperatorFile(path, key);
        if (read) {
            auto ops = std::make_shared<const ProbeOperators>(std::move(*read));
            loaded[{path, key}] = ops;
            return ops;
        }
        if (log)
            log(read.error() + "; recomputing");
    }
    const auto interfaces = cache.interfaces(log);
    auto ops = std::make_shared<const ProbeOperators>(computeProbeOperators(
        cache.settings().resolution, cache.settings().cellSize, *interfaces, probes));
    std::filesystem::create_directories(cache.directory(), ec);
    if (Status s = writeProbeOperatorFile(path, *ops, key); !s && log)
        log(s.error() + "; the probe operators are kept in memory only");
    loaded[{path, key}] = ops;
    return ops;
}

} // namespace mrt
