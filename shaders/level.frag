#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(set = 0, binding = 1) uniform sampler2D giAtlas;           // rgb: indirect E; a: |error|
layout(set = 0, binding = 2) uniform sampler2DArrayShadow shadowMaps; // 6 layers per light
layout(std430, set = 0, binding = 3) readonly buffer CellLights {
    uint cellLights[]; // per cell: bit i: light i can reach it; bit 16 + i: light i is inside it
};

layout(location = 0) in vec3 inPosition;
layout(location = 1) in vec3 inNormal;
layout(location = 2) in vec3 inAlbedo;
layout(location = 3) in vec2 inAtlasUv;
layout(location = 4) in vec2 inFaceUv;
layout(location = 5) flat in int inCell;

layout(location = 0) out vec4 outColor;

// The view mode is a specialization constant (one pipeline per mode): lavapipe then compiles
// only that mode's path instead of masking through all of them.
layout(constant_id = 0) const int kViewMode = VIEW_FULL;

const float PI = 3.14159265358979;

// Fraction of the light that reaches p (1 lit, 0 shadowed), from the light's cube shadow map.
// Face f (+X -X +Y -Y +Z -Z) was drawn with glm::lookAt(light, light + F_f, up_f) and a 90
// degree perspective (ShadowMaps.cpp); its projection is written out here per face instead of
// gathering a matrix per pixel: with m = |d| along the face axis, ndc = (R.d, U.d) / m and
// depth = far / (far - near) * (1 - near / m).
float visibility(int light, vec3 p, vec3 n, float dist) {
    // Normal offset grows with distance (one shadow texel subtends a fixed angle).
    vec3 q = p + n * (0.01 + frame.params.z * dist);
    vec3 d = q - frame.lights[light].positionType.xyz;
    vec3 a = abs(d);
    int face;
    float m;
    vec2 xy;
    if (a.x >= a.y && a.x >= a.z) {
        m = a.x;
        face = d.x > 0.0 ? 0 : 1;
        xy = vec2(d.x > 0.0 ? -d.z : d.z, -d.y);
    } else if (a.y >= a.z) {
        m = a.y;
        face = d.y > 0.0 ? 2 : 3;
        xy = vec2(d.x, d.y > 0.0 ? d.z : -d.z);
    } else {
        m = a.z;
        face = d.z > 0.0 ? 4 : 5;
        xy = vec2(d.z > 0.0 ? d.x : -d.x, -d.y);
    }
    float near = frame.shadow.x, far = frame.shadow.y;
    float depth = far / (far - near) * (1.0 - near / m);
    vec2 uv = 0.5 + 0.5 * xy / m;
    // Explicit zero gradients: one mip, so lavapipe need not compute a level of detail.
    return textureGrad(shadowMaps, vec4(uv, float(light * 6 + face), depth), vec2(0.0), vec2(0.0));
}

// Direct irradiance E = I cos(theta) / max(r^2, r_min^2) with the spot cone and shadows,
// the formula core's DirectLight uses at the vertices.
vec3 directIrradiance(vec3 p, vec3 n) {
    vec3 sum = vec3(0.0);
    float rMin = frame.params.x;
    uint mask = cellLights[inCell];
    // Visit only the set bits: lavapipe runs a loop until every lane of a SIMD group is done,
    // but executes a skipped (masked) body anyway, so `for all lights { if (!bit) continue; }`
    // would cost every light everywhere.
    uint pending = mask & 0xFFFFu;
    while (pending != 0u) {
        int i = findLSB(pending);
        pending &= pending - 1u;
        vec3 toLight = frame.lights[i].positionType.xyz - p;
        float r2 = dot(toLight, toLight);
        float r = sqrt(r2);
        if (r <= 0.0)
            continue;
        float cosTheta = dot(n, toLight) / r;
        if (cosTheta <= 0.0)
            continue;
        float factor = 1.0;
        if (frame.lights[i].positionType.w > 0.5) {
            float cosAngle = dot(-toLight / r, frame.lights[i].directionCos.xyz);
            float cosOuter = frame.lights[i].directionCos.w;
            float cosInner = frame.lights[i].params.x;
            factor = cosAngle >= cosInner ? 1.0 : (cosAngle <= cosOuter ? 0.0 :
                     smoothstep(0.0, 1.0, (cosAngle - cosOuter) / (cosInner - cosOuter)));
            if (factor <= 0.0)
                continue;
        }
        // In the light's own cell (a convex box) nothing can shadow: skip the map.
        bool ownCell = ((mask >> uint(16 + i)) & 1u) != 0u;
        float vis = frame.lights[i].intensity.w > 0.5 && !ownCell ? visibility(i, p, n, r) : 1.0;
        sum += frame.lights[i].intensity.rgb * (factor * vis * cosTheta / max(r2, rMin * rMin));
    }
    return sum;
}

// ACES filmic fit (Narkowicz 2015): linear radiance x exposure -> display-referred [0, 1].
vec3 toneMap(vec3 x) {
    return clamp((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14), 0.0, 1.0);
}

vec3 srgbFromLinear(vec3 c) {
    return mix(12.92 * c, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(0.0031308, c));
}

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
    vec3 n = normalize(inNormal);
    const int mode = kViewMode;
    vec3 color;
    if (mode == VIEW_ALBEDO) {
        color = srgbFromLinear(inAlbedo);
    } else if (mode == VIEW_ERROR) {
        color = srgbFromLinear(heat(textureLod(giAtlas, inAtlasUv, 0.0).a / max(frame.params.y, 1e-12)));
    } else {
        vec3 irradiance = vec3(0.0);
        if (mode != VIEW_INDIRECT)
            irradiance += directIrradiance(inPosition, n);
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
