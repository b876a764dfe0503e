#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(location = 0) in vec3 inPosition;
layout(location = 1) in vec3 inNormal;
layout(location = 2) in vec3 inAlbedo;
layout(location = 3) in vec2 inAtlasUv;
layout(location = 4) in vec2 inFaceUv;
layout(location = 5) in int inCell;

layout(location = 0) out vec3 outPosition;
layout(location = 1) flat out vec3 outNormal;
layout(location = 2) flat out vec3 outAlbedo;
layout(location = 3) out vec2 outAtlasUv;
layout(location = 4) out vec2 outFaceUv;
layout(location = 5) flat out int outCell;
layout(location = 6) flat out uint outLights;

layout(std430, set = 0, binding = 3) readonly buffer CellLights {
    uint cellLights[]; // per cell: bit i: light i can reach it; bit 16 + i: light i is inside it
};

// The depth pre-pass and the shading pass (depth test EQUAL) run this same module, so both
// compute gl_Position with the same instructions. (An `invariant` qualifier would say so too,
// but lavapipe's SPIR-V front end warns about it through the debug messenger.)

void main() {
    outPosition = inPosition;
    outNormal = inNormal;
    outAlbedo = inAlbedo;
    outAtlasUv = inAtlasUv;
    outFaceUv = inFaceUv;
    outCell = inCell;
    // Read per vertex, not per pixel: a flat input costs lavapipe nothing per pixel, a
    // storage-buffer load a gather.
    outLights = cellLights[inCell];
    gl_Position = frame.viewProj * vec4(inPosition, 1.0);
}
