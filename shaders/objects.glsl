// Per-instance data of the sphere draws (object.vert / object.frag). Mirrors GpuObject in
// editor/render/GpuTypes.h (std430; size checked there).

struct GpuObject {
    vec4 centreRadius; // xyz: centre (m); w: radius (m)
    vec4 albedo;       // rgb: diffuse albedo
    uvec4 flags;       // x: LightCulling mask of the cells the sphere overlaps; y: 1 adds direct
                       // light; z: 1 selected
    vec4 sh[9];        // rgb: irradiance SH9 (W/m^2), SphericalHarmonics.h order and convention
};

layout(std430, set = 0, binding = 4) readonly buffer Objects {
    GpuObject objects[];
};

// Irradiance facing unit normal n from irradiance SH9, clamped at zero: what
// LightProbes::irradiance computes (shBasis in SphericalHarmonics.cpp, same order).
vec3 shIrradiance(int object, vec3 n) {
    float y[9] = float[9](0.282094791773878,
                          0.488602511902920 * n.y,
                          0.488602511902920 * n.z,
                          0.488602511902920 * n.x,
                          1.092548430592079 * n.x * n.y,
                          1.092548430592079 * n.y * n.z,
                          0.315391565252520 * (3.0 * n.z * n.z - 1.0),
                          1.092548430592079 * n.x * n.z,
                          0.546274215296040 * (n.x * n.x - n.y * n.y));
    vec3 e = vec3(0.0);
    for (int i = 0; i < 9; ++i)
        e += objects[object].sh[i].rgb * y[i];
    return max(e, vec3(0.0));
}
