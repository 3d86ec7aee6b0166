#version 450
// Green where the rasteriser says front-facing, red where back-facing.
layout(location = 0) in vec3 vertex_color;
layout(location = 0) out vec3 frag_color;
void main() {
    frag_color = gl_FrontFacing ? vec3(0.0, 1.0, 0.0) : vec3(1.0, 0.0, 0.0);
}
