#version 450
// Raw rasterizer rate probe: writes the primitive id, as an item buffer does.
layout(location = 0) out uint outItem;
void main() { outItem = uint(gl_PrimitiveID); }
