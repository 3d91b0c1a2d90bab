#version 450
// Gouraud raster pass: linear radiance straight into a float32 target, no tone mapping.
layout(location = 0) in vec3 inRadiance;
layout(location = 0) out vec4 outColor;
void main() { outColor = vec4(inRadiance, 1.0); }
