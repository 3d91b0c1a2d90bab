#version 450
// Gouraud raster pass: linear radiance into a float32 target (no tone mapping); alpha carries the
// emitter mask the exposure needs.
layout(location = 0) in vec3 inRadiance;
layout(location = 1) in float inEmitter;
layout(location = 0) out vec4 outColor;

void main() { outColor = vec4(inRadiance, inEmitter); }
