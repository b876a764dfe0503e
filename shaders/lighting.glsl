// Direct light with cube-map shadows, tone mapping and sRGB encoding: what level.frag and
// object.frag share, so dynamic objects are lit by exactly the same formula as the walls.
// Include after common.glsl.

layout(set = 0, binding = 2) uniform sampler2DArrayShadow shadowMaps; // 6 layers per light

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
// `mask` is the LightCulling mask of where p lies (bit i: light i may reach it; bit 16 + i:
// p is in light i's own cell).
vec3 directIrradiance(vec3 p, vec3 n, uint mask) {
    vec3 sum = vec3(0.0);
    float rMin = frame.params.x;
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
