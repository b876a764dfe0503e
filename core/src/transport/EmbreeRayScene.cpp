// The only translation unit that includes Embree.
#include "mrt/transport/RayScene.h"

#include "mrt/geometry/LevelMesh.h"
#include "mrt/util/Check.h"

#include <embree3/rtcore.h>

#include <cmath>
#include <limits>

namespace mrt {

namespace {
void reportEmbreeError(void*, RTCError code, const char* message) {
    std::fprintf(stderr, "embree error %d: %s\n", static_cast<int>(code),
                 message ? message : "");
}
} // namespace

RayScene::RayScene(const LevelMesh& mesh) {
    m_device = rtcNewDevice(nullptr);
    MRT_CHECK(m_device != nullptr, "rtcNewDevice failed (error %d)", rtcGetDeviceError(nullptr));
    rtcSetDeviceErrorFunction(m_device, reportEmbreeError, nullptr);
    m_scene = rtcNewScene(m_device);
    // Robust mode makes triangle tests watertight: a ray crossing exactly on the edge shared
    // by two triangles of a wall must not slip between them (it did, on grid-aligned rays).
    // Dynamic with low scene quality: Embree's two-level index, a BVH per cell under a tree
    // of cells, so an edit rebuilds only what changed (medium quality rebuilds it all: 76 ms
    // on maze32). Against the single-BVH scene this had before: direct light bit-identical on
    // every sample level; of 200 000 random vertex-to-vertex rays in maze16, 101 grazing ones
    // more are blocked and none fewer (instancing per-cell scenes lost 439, so it is not used).
    rtcSetSceneFlags(m_scene, RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_DYNAMIC);
    rtcSetSceneBuildQuality(m_scene, RTC_BUILD_QUALITY_LOW);
    update(mesh, std::vector<int>(static_cast<std::size_t>(mesh.cellCount()), -1));
}

unsigned RayScene::attachCell(const LevelMesh& mesh, int c) {
    const auto& verts = mesh.vertices();
    const auto& tris = mesh.triangles();
    const int v0 = mesh.cellFirstVertex(c), nv = mesh.cellVertexCount(c);
    const int t0 = mesh.cellFirstTriangle(c), nt = mesh.cellFirstTriangle(c + 1) - t0;
    RTCGeometry geom = rtcNewGeometry(m_device, RTC_GEOMETRY_TYPE_TRIANGLE);
    rtcSetGeometryBuildQuality(geom, RTC_BUILD_QUALITY_HIGH);
    auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(
        geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float),
        static_cast<std::size_t>(nv)));
    for (int i = 0; i < nv; ++i)
        for (int k = 0; k < 3; ++k)
            vb[3 * i + k] = static_cast<float>(verts[static_cast<std::size_t>(v0 + i)].position[k]);
    auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
        geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned),
        static_cast<std::size_t>(nt)));
    for (int t = 0; t < nt; ++t)
        for (int k = 0; k < 3; ++k)
            ib[3 * t + k] = tris[static_cast<std::size_t>(t0 + t)][k] - static_cast<unsigned>(v0);
    rtcCommitGeometry(geom);
    const unsigned id = rtcAttachGeometry(m_scene, geom);
    rtcReleaseGeometry(geom);
    return id;
}

void RayScene::update(const LevelMesh& mesh, const std::vector<int>& kept) {
    const int n = mesh.cellCount();
    MRT_CHECK(static_cast<int>(kept.size()) == n, "scene update: %zu cells kept, mesh has %d",
              kept.size(), n);
    std::vector<char> keep(m_geometryOfCell.size(), 0);
    for (int c = 0; c < n; ++c)
        if (kept[c] >= 0)
            keep[static_cast<std::size_t>(kept[c])] = 1;
    for (std::size_t old = 0; old < m_geometryOfCell.size(); ++old)
        if (!keep[old]) {
            rtcDetachGeometry(m_scene, m_geometryOfCell[old]);
            m_cellOfGeometry[m_geometryOfCell[old]] = -1;
        }
    std::vector<unsigned> geometry(static_cast<std::size_t>(n));
    for (int c = 0; c < n; ++c) {
        const unsigned id = kept[c] >= 0 ? m_geometryOfCell[static_cast<std::size_t>(kept[c])]
                                         : attachCell(mesh, c);
        if (m_cellOfGeometry.size() <= id)
            m_cellOfGeometry.resize(id + 1, -1);
        m_cellOfGeometry[id] = c;
        geometry[static_cast<std::size_t>(c)] = id;
    }
    m_geometryOfCell = std::move(geometry);
    m_firstTriangle.resize(static_cast<std::size_t>(n));
    for (int c = 0; c < n; ++c)
        m_firstTriangle[static_cast<std::size_t>(c)] =
            static_cast<std::uint32_t>(mesh.cellFirstTriangle(c));
    rtcCommitScene(m_scene);
}

RayScene::~RayScene() {
    if (m_scene)
        rtcReleaseScene(m_scene);
    if (m_device)
        rtcReleaseDevice(m_device);
}

bool RayScene::occluded(const Vec3& a, const Vec3& b, double endGap) const {
    const Vec3 d = b - a;
    const double len = length(d);
    if (len <= endGap)
        return false;
    ShadowRay ray;
    for (int k = 0; k < 3; ++k) {
        ray.origin[k] = static_cast<float>(a[k]);
        ray.direction[k] = static_cast<float>(d[k] / len);
    }
    ray.length = static_cast<float>(len - endGap);
    std::uint8_t hit = 0;
    occluded(&ray, 1, &hit);
    return hit != 0;
}

void RayScene::occluded(const ShadowRay* rays, std::size_t count, std::uint8_t* hit) const {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
    for (std::size_t i = 0; i < count; ++i) {
        RTCRay ray;
        ray.org_x = rays[i].origin[0];
        ray.org_y = rays[i].origin[1];
        ray.org_z = rays[i].origin[2];
        ray.dir_x = rays[i].direction[0];
        ray.dir_y = rays[i].direction[1];
        ray.dir_z = rays[i].direction[2];
        ray.tnear = 0.0f;
        ray.tfar = rays[i].length;
        ray.time = 0.0f;
        ray.mask = std::numeric_limits<unsigned>::max();
        ray.id = 0;
        ray.flags = 0;
        rtcOccluded1(m_scene, &context, &ray);
        // Embree marks an occluded ray by setting tfar to -inf.
        hit[i] = ray.tfar < 0.0f ? 1 : 0;
    }
}

std::optional<RayScene::Hit> RayScene::intersect(const ShadowRay& r) const {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    RTCRayHit rh;
    rh.ray.org_x = r.origin[0];
    rh.ray.org_y = r.origin[1];
    rh.ray.org_z = r.origin[2];
    rh.ray.dir_x = r.direction[0];
    rh.ray.dir_y = r.direction[1];
    rh.ray.dir_z = r.direction[2];
    rh.ray.tnear = 0.0f;
    rh.ray.tfar = r.length;
    rh.ray.time = 0.0f;
    rh.ray.mask = std::numeric_limits<unsigned>::max();
    rh.ray.id = 0;
    rh.ray.flags = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(m_scene, &context, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID)
        return std::nullopt;
    const int cell = m_cellOfGeometry[rh.hit.geomID];
    return Hit{m_firstTriangle[static_cast<std::size_t>(cell)] + rh.hit.primID, rh.ray.tfar,
               rh.hit.u, rh.hit.v};
}

} // namespace mrt
