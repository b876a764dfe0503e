#include "SphereMesh.h"

#include "mrt/util/Check.h"

#include <glm/glm.hpp>

#include <algorithm>
#include <array>
#include <map>
#include <utility>

namespace mrt::render {

SphereMesh icosphere(int subdivisions) {
    MRT_CHECK(subdivisions >= 0 && subdivisions <= 6, "icosphere subdivisions %d", subdivisions);
    // The icosahedron: three orthogonal golden rectangles.
    const float t = 1.6180339887f;
    std::vector<glm::vec3> points = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                                     {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                                     {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
    for (glm::vec3& p : points)
        p = glm::normalize(p);
    std::vector<std::array<std::uint32_t, 3>> tris = {
        {0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
        {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
        {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
    // Split every triangle into four at its edge midpoints (shared between neighbours).
    for (int s = 0; s < subdivisions; ++s) {
        std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> midpoints;
        auto midpoint = [&](std::uint32_t a, std::uint32_t b) {
            const auto key = std::minmax(a, b);
            auto it = midpoints.find(key);
            if (it != midpoints.end())
                return it->second;
            points.push_back(glm::normalize(points[a] + points[b]));
            const auto index = static_cast<std::uint32_t>(points.size() - 1);
            midpoints.emplace(key, index);
            return index;
        };
        std::vector<std::array<std::uint32_t, 3>> finer;
        finer.reserve(tris.size() * 4);
        for (const auto& [a, b, c] : tris) {
            const std::uint32_t ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
            finer.push_back({a, ab, ca});
            finer.push_back({b, bc, ab});
            finer.push_back({c, ca, bc});
            finer.push_back({ab, bc, ca});
        }
        tris = std::move(finer);
    }
    SphereMesh mesh;
    mesh.vertices.reserve(points.size());
    for (const glm::vec3& p : points)
        mesh.vertices.push_back({{p.x, p.y, p.z}});
    mesh.indices.reserve(tris.size() * 3);
    for (const auto& tri : tris)
        mesh.indices.insert(mesh.indices.end(), tri.begin(), tri.end());
    return mesh;
}

} // namespace mrt::render
