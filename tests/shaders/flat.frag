#version 450
layout(location = 0) in vec3 vertex_color;
layout(location = 0) out vec3 frag_color;
void main() {
    frag_color = vertex_color;
}
