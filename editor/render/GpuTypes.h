#pragma once

// Structs shared with the shaders (shaders/common.glsl), declared once here and checked.

#include <glm/glm.hpp>

#include <cstdint>

namespace mrt::render {

inline constexpr int kMaxLights = 16;

/// One light as level.frag reads it (std140).
struct GpuLight {
    glm::vec4 positionType; ///< xyz metres; w 0 point, 1 spot
    glm::vec4 intensity;    ///< rgb W/sr; w 1 when the light has a shadow map
    glm::vec4 directionCos; ///< xyz spot axis; w cos(outer half-angle)
    glm::vec4 params;       ///< x cos(inner half-angle)
};
static_assert(sizeof(GpuLight) == 64);

/// The per-frame uniform block `Frame` (std140).
struct FrameUniforms {
    glm::mat4 viewProj;
    glm::vec4 cameraPos; ///< xyz metres; w exposure
    glm::vec4 params;    ///< x r_min (m); y error scale (W/m^2); z shadow normal bias (m/m)
    glm::ivec4 modes;    ///< x view mode; y light count; z selected cell; w hovered cell
    glm::ivec4 modes2;   ///< x GI resolution; y selected light
    glm::vec4 shadow;    ///< x near, y far plane of the cube shadow maps (m)
    GpuLight lights[kMaxLights];
};
static_assert(sizeof(FrameUniforms) == 64 + 5 * 16 + kMaxLights * 64);

/// A corner of a module face quad (level.vert inputs).
struct FaceVertex {
    float position[3];
    float normal[3];
    float albedo[3];
    float atlasUv[2]; ///< where the face's GI tile is sampled (texel centres = GI vertices)
    float faceUv[2];  ///< 0..1 across the face (wireframe and boundaries)
    std::int32_t cell;
};
static_assert(sizeof(FaceVertex) == 56);

/// A vertex of the unit sphere the object shaders place per instance (object.vert input); on
/// the unit sphere the position is also the normal.
struct ObjectVertex {
    float position[3];
};
static_assert(sizeof(ObjectVertex) == 12);

/// One sphere instance as object.vert / object.frag read it (std430 `GpuObject` in
/// shaders/objects.glsl): a dynamic object, or a light probe in the probes view.
struct GpuObject {
    glm::vec4 centreRadius; ///< xyz centre (m); w radius (m)
    glm::vec4 albedo;       ///< rgb diffuse albedo
    glm::uvec4 flags; ///< x light mask (LightCulling bits); y 1: add direct light; z 1: selected
    glm::vec4 sh[9];  ///< rgb irradiance SH9 (W/m^2), SphericalHarmonics.h order
};
static_assert(sizeof(GpuObject) == 12 * 16);

/// A vertex of the flat-coloured overlay (color.vert inputs).
struct ColorVertex {
    float position[3];
    float color[4]; ///< display-referred RGBA (already sRGB-encoded)
};
static_assert(sizeof(ColorVertex) == 28);

} // namespace mrt::render
