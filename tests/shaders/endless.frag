#version 450
// Never finishes: x climbs to 2^24, where x + 1.0 == x, and stays >= 0. The
// output depends on x so the loop cannot be removed as dead code.
layout(location = 0) in vec3 vertex_color;
layout(location = 0) out vec3 frag_color;
void main() {
    float x = gl_FragCoord.x;
    while (x >= 0.0) {
        x = x + 1.0;
    }
    frag_color = vertex_color * x;
}
