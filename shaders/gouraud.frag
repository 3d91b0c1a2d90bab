#version 450
// Gouraud raster pass: linear radiance into a float32 target (no tone mapping); alpha carries the
// emitter mask the exposure needs. The second target is the visibility buffer (shared/raster.h)
// the ray pass starts from (Weghorst, Hooper & Greenberg 1984's item buffer).
layout(location = 0) in vec3 inRadiance;
layout(location = 1) in float inEmitter;
layout(location = 2) in vec2 inBarycentric;
layout(location = 3) flat in uint inTriangle;
layout(location = 0) out vec4 outColor;
layout(location = 1) out uvec4 outVisibility;

void main() {
    outColor = vec4(inRadiance, inEmitter);
    outVisibility = uvec4(inTriangle, floatBitsToUint(inBarycentric.x), floatBitsToUint(inBarycentric.y), 0u);
}
