#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "lighting.glsl"
#include "objects.glsl"

// A diffuse sphere: radiance albedo / pi * (E_direct(n) + E_probes(n)), per pixel. Direct
// light and shadows are level.frag's; indirect light is the irradiance SH the renderer looked
// up for this sphere (LightProbes::shAt at its centre, or a probe's own SH in the probes view).

layout(location = 0) in vec3 inPosition;
layout(location = 1) in vec3 inNormal;
layout(location = 2) flat in int inObject;

layout(location = 0) out vec4 outColor;

// The view mode, as in level.frag: one pipeline per mode.
layout(constant_id = 0) const int kViewMode = VIEW_FULL;

void main() {
    // Interpolated unit-sphere positions: normalising gives the exact sphere normal.
    vec3 n = normalize(inNormal);
    const int mode = kViewMode;
    vec3 albedo = objects[inObject].albedo.rgb;
    uvec4 flags = objects[inObject].flags;
    vec3 color;
    if (mode == VIEW_ALBEDO || mode == VIEW_ERROR) {
        // Objects have no reference to compare with: the error view shows their albedo.
        color = srgbFromLinear(albedo);
    } else {
        vec3 irradiance = vec3(0.0);
        if (mode != VIEW_INDIRECT && flags.y != 0u)
            irradiance += directIrradiance(inPosition, n, flags.x);
        if (mode != VIEW_DIRECT)
            irradiance += shIrradiance(inObject, n);
        vec3 radiance = albedo * irradiance / PI;
        color = srgbFromLinear(toneMap(radiance * frame.cameraPos.w));
    }
    if (flags.z != 0u)
        color = mix(color, vec3(1.0, 0.6, 0.1), 0.25);
    outColor = vec4(color, 1.0);
}
