#include "mrt/transport/TransferMatrix.h"

#include "mrt/geometry/LevelMesh.h"
#include "mrt/transport/CellVisibility.h"
#include "mrt/transport/FormFactor.h"
#include "mrt/transport/RayScene.h"
#include "mrt/util/Check.h"
#include "mrt/util/ParallelFor.h"

#include <algorithm>
#include <atomic>
#include <cstdlib>

namespace mrt {

namespace {

struct Entry {
    std::uint32_t row;
    std::uint32_t column;
    float value;
};

struct CellPair {
    int a, b;
    CellPairVisibility visibility;
};

// Visibility rays per vertex pair whose cells can partly hide each other: one per stratum of a
// side x side grid on the patch. Neighbouring cells exchange large form factors, so they get more.
constexpr int kNearStrata = 4;
constexpr int kFarStrata = 2;
constexpr int kMaxRays = kNearStrata * kNearStrata;

/// A deterministic number in [0, 1) from a key (splitmix64 finaliser).
double unitHash(std::uint64_t key) {
    std::uint64_t z = key * 0x9e3779b97f4a7c15ull;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    z ^= z >> 31;
    return static_cast<double>(z >> 11) * 0x1.0p-53;
}

/// A point of stratum `k` (of side x side strata) of a patch, jittered by `key`, in world space.
/// Strata and jitter live in the module frame, so a rotated level samples rotated points.
Vec3 patchSample(const AxisRect& r, const ModulePlacement& placement, int k, int side,
                 std::uint64_t key) {
    const double fa = ((k % side) + unitHash(2 * key)) / side;
    const double fb = ((k / side) + unitHash(2 * key + 1)) / side;
    const Vec3 local = r.point(r.lo[0] + fa * (r.hi[0] - r.lo[0]), r.lo[1] + fb * (r.hi[1] - r.lo[1]));
    return placement.worldFromModulePoint(local);
}

/// Visibility rays between patches i < j: ray k joins stratum k of i to a scrambled stratum
/// of j, with fresh jitter for every pair. Sharing one fixed point set of i across all j
/// biased whole rows (a point that sees past a wall end counted for a quarter of the patch);
/// per-pair jitter turns that bias into noise that averages out over the many j of a row.
/// Rays always run from the lower index to the higher, so G stays exactly symmetric.
void fillRays(const LevelMesh& mesh, std::uint64_t i, std::uint64_t j, int side, double eps,
              ShadowRay* rays) {
    const LevelVertex &vi = mesh.vertices()[i], &vj = mesh.vertices()[j];
    const ModulePlacement &pi = mesh.placement(vi.cell), &pj = mesh.placement(vj.cell);
    const AxisRect &ri = mesh.localPatch(i), &rj = mesh.localPatch(j);
    const int count = side * side;
    const std::uint64_t pairKey = (i * 0x100000001b3ull) ^ (j + 0x9e3779b97f4a7c15ull);
    for (int k = 0; k < count; ++k) {
        const int kj = (k * 7 + 3) % count; // a fixed scramble: strata of j in another order
        const Vec3 o = patchSample(ri, pi, k, side, pairKey * 64 + 2 * k) + vi.normal * eps;
        const Vec3 t = patchSample(rj, pj, kj, side, pairKey * 64 + 2 * k + 1) + vj.normal * eps;
        const Vec3 d = t - o;
        const double len = length(d);
        for (int c = 0; c < 3; ++c) {
            rays[k].origin[c] = static_cast<float>(o[c]);
            rays[k].direction[c] = static_cast<float>(d[c] / len);
        }
        rays[k].length = static_cast<float>(len - eps);
    }
}

} // namespace

TransferMatrix::TransferMatrix(const LevelMesh& mesh, const RayScene& scene) {
    build(mesh, &scene);
}

TransferMatrix::TransferMatrix(const LevelMesh& mesh) { build(mesh, nullptr); }

void TransferMatrix::build(const LevelMesh& mesh, const RayScene* scene) {
    const auto& verts = mesh.vertices();
    const std::size_t n = verts.size();
    MRT_CHECK(n < 0xffffffffu, "too many vertices: %zu", n);
    m_areas.resize(n);
    std::vector<AxisRect> patches(n);
    for (std::size_t i = 0; i < n; ++i) {
        m_areas[i] = verts[i].area;
        patches[i] = mesh.patch(i);
    }

    // Unordered cell pairs (a <= b) that can exchange light.
    const LevelGrid& grid = mesh.grid();
    std::vector<CellPair> pairs;
    if (scene) {
        CellVisibility visibility(grid);
        for (int a = 0; a < mesh.cellCount(); ++a)
            for (int b : visibility.potentiallyVisible(a))
                if (b >= a)
                    pairs.push_back({a, b, a == b ? CellPairVisibility::Clear
                                                  : visibility.classify(a, b)});
    } else {
        for (int a = 0; a < mesh.cellCount(); ++a)
            pairs.push_back({a, a, CellPairVisibility::Clear});
    }
    m_stats.cellPairs = pairs.size();

    const double eps = kRayOffsetRelative * mesh.cellSize();
    std::vector<std::vector<Entry>> blocks(pairs.size());
    std::atomic<std::size_t> traced{0}, rays{0};
    parallelFor(pairs.size(), 1, [&](std::size_t begin, std::size_t end) {
        std::vector<ShadowRay> batch(kMaxRays);
        std::uint8_t hit[kMaxRays];
        for (std::size_t p = begin; p < end; ++p) {
            const CellPair& pair = pairs[p];
            const int ca = pair.a, cb = pair.b;
            const int dx = std::abs(grid.cellX(ca) - grid.cellX(cb));
            const int dz = std::abs(grid.cellZ(ca) - grid.cellZ(cb));
            // Closed forms near (where point rules fail), Gauss points farther away.
            const bool near = dx <= 1 && dz <= 1;
            const bool trace = pair.visibility == CellPairVisibility::Partial;
            std::size_t localTraced = 0, localRays = 0;
            auto& out = blocks[p];
            const int ia0 = mesh.cellFirstVertex(ca), ia1 = ia0 + mesh.cellVertexCount(ca);
            const int ib0 = mesh.cellFirstVertex(cb), ib1 = ib0 + mesh.cellVertexCount(cb);
            for (int i = ia0; i < ia1; ++i) {
                for (int j = (ca == cb ? i + 1 : ib0); j < ib1; ++j) {
                    double g = near ? areaFormFactor(patches[i], patches[j])
                                    : areaFormFactorGauss(patches[i], patches[j]);
                    if (g <= 0)
                        continue;
                    if (trace) {
                        const int side = near ? kNearStrata : kFarStrata;
                        const int count = side * side;
                        fillRays(mesh, static_cast<std::uint64_t>(i), static_cast<std::uint64_t>(j),
                                 side, eps, batch.data());
                        scene->occluded(batch.data(), count, hit);
                        ++localTraced;
                        localRays += count;
                        int open = count;
                        for (int k = 0; k < count; ++k)
                            open -= hit[k];
                        if (open == 0)
                            continue;
                        g *= static_cast<double>(open) / count;
                    }
                    out.push_back({static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j),
                                   static_cast<float>(g)});
                }
            }
            traced += localTraced;
            rays += localRays;
        }
    });
    m_stats.tracedPairs = traced;
    m_stats.rays = rays;

    // Assemble CSR with both (i, j) and (j, i).
    m_rowStart.assign(n + 1, 0);
    for (const auto& block : blocks)
        for (const Entry& e : block) {
            ++m_rowStart[e.row + 1];
            ++m_rowStart[e.column + 1];
        }
    for (std::size_t i = 0; i < n; ++i)
        m_rowStart[i + 1] += m_rowStart[i];
    m_stats.nonZeros = m_rowStart[n];
    m_columns.resize(m_stats.nonZeros);
    m_values.resize(m_stats.nonZeros);
    std::vector<std::uint64_t> fill(m_rowStart.begin(), m_rowStart.end() - 1);
    for (auto& block : blocks) {
        for (const Entry& e : block) {
            m_columns[fill[e.row]] = e.column;
            m_values[fill[e.row]++] = e.value;
            m_columns[fill[e.column]] = e.row;
            m_values[fill[e.column]++] = e.value;
        }
        std::vector<Entry>().swap(block);
    }
    // Sort each row by column so products sum in a fixed order.
    parallelFor(n, 256, [&](std::size_t begin, std::size_t end) {
        std::vector<std::pair<std::uint32_t, float>> row;
        for (std::size_t i = begin; i < end; ++i) {
            const auto s = m_rowStart[i], e = m_rowStart[i + 1];
            row.clear();
            for (auto k = s; k < e; ++k)
                row.emplace_back(m_columns[k], m_values[k]);
            std::sort(row.begin(), row.end());
            for (auto k = s; k < e; ++k) {
                m_columns[k] = row[k - s].first;
                m_values[k] = row[k - s].second;
            }
        }
    });
}

std::size_t TransferMatrix::peakBytesBound(const LevelMesh& mesh) {
    CellVisibility visibility(mesh.grid());
    std::size_t pairs = 0;
    for (int a = 0; a < mesh.cellCount(); ++a)
        for (int b : visibility.potentiallyVisible(a))
            if (b >= a)
                pairs += static_cast<std::size_t>(mesh.cellVertexCount(a)) * mesh.cellVertexCount(b);
    // Per stored pair: one triplet while building, then two CSR entries (column + value).
    return pairs * (sizeof(Entry) + 2 * (sizeof(std::uint32_t) + sizeof(float))) +
           mesh.vertices().size() * sizeof(std::uint64_t);
}

void TransferMatrix::multiply(const std::vector<double>& x, std::vector<double>& y) const {
    const std::size_t n = size();
    y.resize(n);
    parallelFor(n, 1024, [&](std::size_t begin, std::size_t end) {
        for (std::size_t i = begin; i < end; ++i) {
            double sum = 0.0;
            for (auto k = m_rowStart[i]; k < m_rowStart[i + 1]; ++k)
                sum += static_cast<double>(m_values[k]) * x[m_columns[k]];
            y[i] = sum;
        }
    });
}

double TransferMatrix::rowSum(std::size_t i) const {
    double sum = 0.0;
    for (auto k = m_rowStart[i]; k < m_rowStart[i + 1]; ++k)
        sum += m_values[k];
    return sum / m_areas[i];
}

double TransferMatrix::entry(std::size_t i, std::size_t j) const {
    const auto begin = m_columns.begin() + static_cast<std::ptrdiff_t>(m_rowStart[i]);
    const auto end = m_columns.begin() + static_cast<std::ptrdiff_t>(m_rowStart[i + 1]);
    auto it = std::lower_bound(begin, end, static_cast<std::uint32_t>(j));
    if (it == end || *it != j)
        return 0.0;
    return m_values[static_cast<std::size_t>(it - m_columns.begin())];
}

} // namespace mrt
