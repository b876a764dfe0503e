#version 450
// Depth-only pass into one face of a light's cube shadow map.
layout(location = 0) in vec3 inPosition;
layout(push_constant) uniform Push {
    mat4 shadowFromWorld;
} push;

void main() {
    gl_Position = push.shadowFromWorld * vec4(inPosition, 1.0);
}
