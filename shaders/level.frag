#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "lighting.glsl"

layout(set = 0, binding = 1) uniform sampler2D giAtlas;           // rgb: indirect E; a: |error|

layout(location = 0) in vec3 inPosition;
layout(location = 1) flat in vec3 inNormal;
layout(location = 2) flat in vec3 inAlbedo;
layout(location = 3) in vec2 inAtlasUv;
layout(location = 4) in vec2 inFaceUv;
layout(location = 5) flat in int inCell;
layout(location = 6) flat in uint inLights; // LightCulling mask of the cell (level.vert)

layout(location = 0) out vec4 outColor;

// The view mode is a specialization constant (one pipeline per mode): lavapipe then compiles
// only that mode's path instead of masking through all of them.
layout(constant_id = 0) const int kViewMode = VIEW_FULL;

// Heat map: blue (0) -> cyan -> green -> yellow -> red (1). Same stops as HeatMap.h.
vec3 heat(float t) {
    t = clamp(t, 0.0, 1.0) * 4.0;
    vec3 c0 = vec3(0.05, 0.10, 0.60), c1 = vec3(0.00, 0.70, 0.90), c2 = vec3(0.10, 0.80, 0.20);
    vec3 c3 = vec3(0.95, 0.90, 0.10), c4 = vec3(0.90, 0.10, 0.05);
    if (t < 1.0) return mix(c0, c1, t);
    if (t < 2.0) return mix(c1, c2, t - 1.0);
    if (t < 3.0) return mix(c2, c3, t - 2.0);
    return mix(c3, c4, t - 3.0);
}

// Anti-aliased line mask where x is near an integer, width in pixels.
float gridLine(vec2 x, float width) {
    vec2 w = fwidth(x);
    vec2 g = abs(fract(x - 0.5) - 0.5) / max(w, vec2(1e-6));
    return 1.0 - clamp(min(g.x, g.y) - 0.5 * width + 0.5, 0.0, 1.0);
}

void main() {
    vec3 n = inNormal;
    const int mode = kViewMode;
    vec3 color;
    if (mode == VIEW_ALBEDO) {
        color = srgbFromLinear(inAlbedo);
    } else if (mode == VIEW_ERROR) {
        color = srgbFromLinear(heat(textureLod(giAtlas, inAtlasUv, 0.0).a / max(frame.params.y, 1e-12)));
    } else {
        vec3 irradiance = vec3(0.0);
        if (mode != VIEW_INDIRECT)
            irradiance += directIrradiance(inPosition, n, inLights);
        if (mode != VIEW_DIRECT)
            irradiance += textureLod(giAtlas, inAtlasUv, 0.0).rgb;
        vec3 radiance = inAlbedo * irradiance / PI;
        color = srgbFromLinear(toneMap(radiance * frame.cameraPos.w));
    }
    if (mode == VIEW_WIREFRAME) {
        float res = float(frame.modes2.x);
        float giGrid = gridLine(inFaceUv * res, 1.0);
        float boundary = gridLine(inFaceUv, 2.5);
        color = mix(color * 0.8, vec3(0.55, 0.75, 1.0), 0.5 * giGrid);
        color = mix(color, vec3(1.0, 0.55, 0.1), boundary);
    }
    if (inCell == frame.modes.z)
        color = mix(color, vec3(1.0, 0.6, 0.1), 0.25);
    else if (inCell == frame.modes.w)
        color = mix(color, vec3(1.0), 0.12);
    outColor = vec4(color, 1.0);
}
