#pragma once

// Small levels built in code, shared by the tests.

#include "mrt/geometry/LevelMesh.h"
#include "mrt/precompute/ModuleCache.h"
#include "mrt/level/Level.h"
#include "mrt/transport/DirectLight.h"
#include "mrt/transport/RayScene.h"
#include "mrt/transport/ReferenceSolver.h"
#include "mrt/transport/TransferMatrix.h"
#include "TestCache.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <unistd.h>
#include <vector>

namespace mrt::test {

/// The module cache of the default settings at one resolution (TestCache.h: shared by the
/// test processes of a ctest run).
inline ModuleCache& sharedCache(int resolution) {
    static std::map<int, std::unique_ptr<ModuleCache>> caches;
    auto& cache = caches[resolution];
    if (!cache) {
        PrecomputeSettings s;
        s.resolution = resolution;
        cache = std::make_unique<ModuleCache>(cacheDir("defaults-r" + std::to_string(resolution)), s);
    }
    return *cache;
}

inline Cell cell(int x, int z, ModuleType type, int rotation) {
    Cell c;
    c.x = x;
    c.z = z;
    c.module = type;
    c.rotation = rotation;
    return c;
}

inline Light pointLight(Vec3 position, Vec3 intensity) {
    Light l;
    l.type = LightType::Point;
    l.position = position;
    l.intensity = intensity;
    return l;
}

inline Level uniformLevel(std::vector<Cell> cells, double rho) {
    Level level;
    level.cells = std::move(cells);
    level.materials.floor = level.materials.ceiling = level.materials.wall = {rho, rho, rho};
    return level;
}

/// Two dead ends facing each other: a closed 1x2 room spanning x in [0, 8], z in [0, 4].
inline Level closedRoom(double rho) {
    Level level = uniformLevel(
        {cell(0, 0, ModuleType::DeadEnd, 90), cell(1, 0, ModuleType::DeadEnd, 270)}, rho);
    level.lights.push_back(pointLight({2.7, 2.6, 1.9}, {20, 20, 20}));
    return level;
}

/// A small closed maze (every open side meets an open side) with a loop, L-turns,
/// back-to-back walls and coloured albedo.
inline Level smallMaze() {
    Level level;
    level.cells = {cell(0, 0, ModuleType::Corner, 90),   cell(1, 0, ModuleType::Tee, 90),
                   cell(2, 0, ModuleType::Corner, 180),  cell(0, 1, ModuleType::Corner, 0),
                   cell(1, 1, ModuleType::Corner, 270),  cell(2, 1, ModuleType::DeadEnd, 0)};
    level.materials.wall = {0.7, 0.3, 0.2};
    level.lights.push_back(pointLight({2.1, 2.5, 1.7}, {20, 15, 10}));
    level.lights.push_back(pointLight({5.5, 1.5, 6.2}, {5, 10, 20}));
    return level;
}

/// `level` turned 90 degrees about the origin: cell (x, z) -> (-z - 1, x), every module a
/// quarter turn more, lights moved with it (point (x, y, z) -> (-z, y, x)).
inline Level rotatedQuarterTurn(const Level& level) {
    Level rotated = level;
    for (Cell& c : rotated.cells) {
        const int x = c.x;
        c.x = -c.z - 1;
        c.z = x;
        c.rotation = (c.rotation + 90) % 360;
    }
    for (Light& l : rotated.lights)
        l.position = {-l.position.z, l.position.y, l.position.x};
    return rotated;
}

/// Everything the reference solve produces for a level.
struct Solved {
    LevelMesh mesh;
    std::vector<Vec3> direct;
    ReferenceSolution solution;
};

inline std::vector<Vec3> albedos(const LevelMesh& mesh) {
    std::vector<Vec3> a;
    for (const auto& v : mesh.vertices())
        a.push_back(v.albedo);
    return a;
}

inline Solved solveLevel(const Level& level, int resolution, double tolerance = 1e-8) {
    Solved s{LevelMesh(level, resolution), {}, {}};
    RayScene scene(s.mesh);
    s.direct = computeDirectIrradiance(s.mesh, scene, level.lights);
    TransferMatrix transfer(s.mesh, scene);
    ReferenceSettings settings;
    settings.tolerance = tolerance;
    s.solution = solveReference(transfer, albedos(s.mesh), s.direct, settings);
    return s;
}

/// RMS of a - b over the RMS of b, all channels.
inline double relativeRms(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
    double d2 = 0, b2 = 0;
    for (std::size_t i = 0; i < a.size(); ++i)
        for (int c = 0; c < 3; ++c) {
            d2 += (a[i][c] - b[i][c]) * (a[i][c] - b[i][c]);
            b2 += b[i][c] * b[i][c];
        }
    return b2 > 0 ? std::sqrt(d2 / b2) : std::sqrt(d2);
}

/// Largest |a - b| over the largest |b|, all channels.
inline double maxRelativeDifference(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
    double maxValue = 0, maxDiff = 0;
    for (std::size_t i = 0; i < a.size(); ++i)
        for (int c = 0; c < 3; ++c) {
            maxValue = std::max(maxValue, std::abs(b[i][c]));
            maxDiff = std::max(maxDiff, std::abs(a[i][c] - b[i][c]));
        }
    return maxValue > 0 ? maxDiff / maxValue : maxDiff;
}


} // namespace mrt::test
