#version 450
// Vertex colours, no lighting: for depth, orientation and MSAA checks.
layout(location = 0) in vec3 position;
layout(location = 2) in vec3 color;
layout(set = 0, binding = 0, std140) uniform Uniforms {
    mat4 ModelViewProjection;
};
layout(location = 0) out vec3 vertex_color;
void main() {
    vertex_color = color;
    gl_Position = ModelViewProjection * vec4(position, 1.0);
}
