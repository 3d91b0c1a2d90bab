#version 450
// Raw rasterizer rate probe: positions already in clip space, nothing else.
layout(location = 0) in vec4 inClip;
void main() { gl_Position = inClip; }
