#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "objects.glsl"

// A unit sphere (SphereMesh) placed per instance: object i of the Objects buffer.
layout(location = 0) in vec3 inPosition; // on the unit sphere: also the normal

layout(location = 0) out vec3 outPosition;
layout(location = 1) out vec3 outNormal;
layout(location = 2) flat out int outObject;

void main() {
    vec4 cr = objects[gl_InstanceIndex].centreRadius;
    outPosition = cr.xyz + cr.w * inPosition;
    outNormal = inPosition;
    outObject = gl_InstanceIndex;
    gl_Position = frame.viewProj * vec4(outPosition, 1.0);
}
