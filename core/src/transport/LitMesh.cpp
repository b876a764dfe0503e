#include "mrt/transport/LitMesh.h"

#include "mrt/geometry/LevelMesh.h"
#include "mrt/util/AtomicFile.h"
#include "mrt/util/Check.h"

#include <cstring>

namespace mrt {

LightingPower lightingPower(const LevelMesh& mesh, const std::vector<Vec3>& direct,
                            const std::vector<Vec3>& indirect) {
    const auto& verts = mesh.vertices();
    MRT_CHECK(direct.size() == verts.size() && indirect.size() == verts.size(), "size mismatch");
    LightingPower power;
    for (std::size_t i = 0; i < verts.size(); ++i) {
        power.direct += verts[i].area * mean(direct[i]);
        power.indirect += verts[i].area * mean(indirect[i]);
    }
    return power;
}

namespace {

void appendFloat(std::string& out, double v) {
    const float f = static_cast<float>(v);
    char bytes[4];
    std::memcpy(bytes, &f, 4); // x86-64 and every target we build for are little-endian
    out.append(bytes, 4);
}

void appendU32(std::string& out, std::uint32_t v) {
    char bytes[4];
    std::memcpy(bytes, &v, 4);
    out.append(bytes, 4);
}

} // namespace

Status writeLitPly(const std::string& path, const LevelMesh& mesh, const std::vector<Vec3>& direct,
                   const std::vector<Vec3>& indirect) {
    const auto& verts = mesh.vertices();
    const auto& tris = mesh.triangles();
    MRT_CHECK(direct.size() == verts.size() && indirect.size() == verts.size(), "size mismatch");
    std::string out = "ply\nformat binary_little_endian 1.0\ncomment mrt-editor lit level\n";
    out += "element vertex " + std::to_string(verts.size()) + "\n";
    for (const char* name : {"x", "y", "z", "nx", "ny", "nz", "area", "albedo_r", "albedo_g",
                             "albedo_b", "direct_r", "direct_g", "direct_b", "indirect_r",
                             "indirect_g", "indirect_b"})
        out += std::string("property float ") + name + "\n";
    out += "element face " + std::to_string(tris.size()) + "\n";
    out += "property list uchar uint vertex_indices\nend_header\n";
    out.reserve(out.size() + verts.size() * 64 + tris.size() * 13);
    for (std::size_t i = 0; i < verts.size(); ++i) {
        const LevelVertex& v = verts[i];
        for (int k = 0; k < 3; ++k)
            appendFloat(out, v.position[k]);
        for (int k = 0; k < 3; ++k)
            appendFloat(out, v.normal[k]);
        appendFloat(out, v.area);
        for (int k = 0; k < 3; ++k)
            appendFloat(out, v.albedo[k]);
        for (int k = 0; k < 3; ++k)
            appendFloat(out, direct[i][k]);
        for (int k = 0; k < 3; ++k)
            appendFloat(out, indirect[i][k]);
    }
    for (const auto& t : tris) {
        out.push_back(static_cast<char>(3));
        for (int k = 0; k < 3; ++k)
            appendU32(out, t[k]);
    }
    return writeFileAtomically(path, out);
}

} // namespace mrt
