// Shared by the level and object shaders. Mirrors editor/render/GpuTypes.h (std140; sizes checked
// there with static_assert).
#define MAX_LIGHTS 16

#define VIEW_FULL 0
#define VIEW_DIRECT 1
#define VIEW_INDIRECT 2
#define VIEW_ALBEDO 3
#define VIEW_ERROR 4
#define VIEW_WIREFRAME 5
#define VIEW_PROBES 6

struct GpuLight {
    vec4 positionType;  // xyz: metres; w: 0 point, 1 spot
    vec4 intensity;     // rgb: W/sr; w: 1 when the light has a shadow map
    vec4 directionCos;  // xyz: spot axis (unit); w: cos(outer half-angle)
    vec4 params;        // x: cos(inner half-angle)
};

layout(std140, set = 0, binding = 0) uniform Frame {
    mat4 viewProj;
    vec4 cameraPos;     // xyz: metres; w: exposure (linear scale)
    vec4 params;        // x: r_min (m); y: error heat-map scale (W/m^2); z: shadow normal bias (m/m)
    ivec4 modes;        // x: view mode; y: light count; z: selected cell; w: hovered cell
    ivec4 modes2;       // x: GI resolution N; y: selected light
    vec4 shadow;        // x: near, y: far plane of the cube shadow maps (m)
    GpuLight lights[MAX_LIGHTS];
} frame;
