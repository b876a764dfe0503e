#include "mrt/runtime/MrtSolver.h"

#include "mrt/util/Check.h"

#include <chrono>
#include <limits>

namespace mrt {

namespace {

double msSince(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
        .count();
}

} // namespace

MrtSolver::MrtSolver(const Level& level, const LevelMesh& mesh, ModuleCache& cache,
                     BasisType basis, int k, const CacheLog& log)
    : m_mesh(mesh), m_basis(basis), m_requestedK(k), m_usedK(k) {
    MRT_CHECK(k >= 1, "k = %d", k);
    MRT_CHECK(mesh.resolution() == cache.settings().resolution,
              "mesh resolution %d, cache resolution %d", mesh.resolution(),
              cache.settings().resolution);
    // Group cells by variant, then fetch (or precompute) every variant at once.
    std::vector<ModuleVariant> variants;
    std::vector<int> groupOfCell(level.cells.size());
    for (std::size_t c = 0; c < level.cells.size(); ++c) {
        const ModuleVariant v = moduleVariantOf(level, static_cast<int>(c));
        std::size_t g = 0;
        while (g < variants.size() && !(variants[g] == v))
            ++g;
        if (g == variants.size())
            variants.push_back(v);
        groupOfCell[c] = static_cast<int>(g);
    }
    cache.prepare(variants, log);
    m_groups.resize(variants.size());
    m_usedK = variants.empty() ? k : std::numeric_limits<int>::max();
    for (std::size_t g = 0; g < variants.size(); ++g) {
        Group& group = m_groups[g];
        group.module = cache.get(variants[g], log);
        group.channels = group.module->channelCount();
        for (int ch = 0; ch < group.channels; ++ch) {
            const ModuleBasis& b = group.module->basis(ch, basis);
            const int used = std::min(k, b.kMax());
            m_usedK = std::min(m_usedK, used);
            group.coeffFromDirect[ch] = b.projectionForRank(used).cast<float>();
            group.indirectFromCoeff[ch] = b.indirectFromCoeff.leftCols(used).cast<float>();
        }
    }
    for (std::size_t c = 0; c < level.cells.size(); ++c)
        m_groups[groupOfCell[c]].cells.push_back(static_cast<int>(c));
}

std::vector<Vec3> MrtSolver::relight(const std::vector<Vec3>& direct,
                                     MrtTimings* timings) const {
    MRT_CHECK(direct.size() == m_mesh.vertices().size(), "%zu direct values for %zu vertices",
              direct.size(), m_mesh.vertices().size());
    std::vector<Vec3> indirect(direct.size());
    MrtTimings t;
    for (const Group& group : m_groups) {
        const int n = group.module->vertexCount;
        const int m = static_cast<int>(group.cells.size());
        // A grey variant has one operator for all three channels of (coloured) direct light:
        // its channels become 3 m columns of one product.
        const int passes = group.channels;
        const int channelsPerPass = 3 / passes;
        for (int pass = 0; pass < passes; ++pass) {
            // Gather each cell's direct light into columns: local vertex i is level vertex
            // cellFirstVertex + i, whatever the rotation.
            auto start = std::chrono::steady_clock::now();
            Eigen::MatrixXf ed(n, m * channelsPerPass);
            for (int j = 0; j < m; ++j) {
                const int first = m_mesh.cellFirstVertex(group.cells[j]);
                for (int c = 0; c < channelsPerPass; ++c) {
                    const int ch = passes == 1 ? c : pass;
                    for (int i = 0; i < n; ++i)
                        ed(i, j * channelsPerPass + c) = static_cast<float>(direct[first + i][ch]);
                }
            }
            // Project direct light onto the basis.
            const Eigen::MatrixXf w = group.coeffFromDirect[pass] * ed;
            t.project += msSince(start);
            // Reconstruct indirect light from the coefficients.
            start = std::chrono::steady_clock::now();
            const Eigen::MatrixXf eind = group.indirectFromCoeff[pass] * w;
            for (int j = 0; j < m; ++j) {
                const int first = m_mesh.cellFirstVertex(group.cells[j]);
                for (int c = 0; c < channelsPerPass; ++c) {
                    const int ch = passes == 1 ? c : pass;
                    for (int i = 0; i < n; ++i)
                        indirect[first + i][ch] = eind(i, j * channelsPerPass + c);
                }
            }
            t.reconstruct += msSince(start);
        }
    }
    if (timings)
        *timings = t;
    return indirect;
}

} // namespace mrt
