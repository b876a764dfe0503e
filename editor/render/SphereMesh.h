#pragma once

#include "GpuTypes.h"

#include <cstdint>
#include <vector>

namespace mrt::render {

/// A unit sphere as an indexed triangle list, wound counter-clockwise seen from outside (the
/// renderer's front faces), for the dynamic objects and the probes view.
struct SphereMesh {
    std::vector<ObjectVertex> vertices;
    std::vector<std::uint32_t> indices;
};

/// An icosahedron subdivided `subdivisions` times with the new vertices pushed onto the unit
/// sphere: 20 * 4^subdivisions triangles, edges within a few percent of equal length (no
/// sliver triangles at poles, unlike a UV sphere).
SphereMesh icosphere(int subdivisions);

} // namespace mrt::render
