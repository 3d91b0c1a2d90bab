#version 450
// Gouraud raster pass: world-space vertices with per-vertex radiance (W / (m^2 sr)).
layout(location = 0) in vec3 inPosition;
layout(location = 1) in vec3 inRadiance;
layout(location = 0) out vec3 outRadiance;
layout(push_constant) uniform PushConstants { mat4 clipFromWorld; } pc;
void main() {
    outRadiance = inRadiance;
    gl_Position = pc.clipFromWorld * vec4(inPosition, 1.0);
}
