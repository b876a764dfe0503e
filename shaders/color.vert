#version 450
// Flat-coloured lines and triangles: grid, gizmos, selection, legend.
layout(location = 0) in vec3 inPosition;
layout(location = 1) in vec4 inColor;
layout(location = 0) out vec4 outColor;
layout(push_constant) uniform Push {
    mat4 clipFromWorld;
} push;

void main() {
    outColor = inColor;
    gl_Position = push.clipFromWorld * vec4(inPosition, 1.0);
}
