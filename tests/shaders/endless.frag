#version 450
// Does not finish in any useful time. lavapipe ends any loop after 65535
// iterations, so the loop condition never failing is not enough there: each
// fragment also runs four such loops one after another, and the test draws a
// full-screen quad, so the draw takes tens of seconds on lavapipe (and forever
// on a GPU). The output depends on x so the loops are not dead code.
layout(location = 0) in vec3 vertex_color;
layout(location = 0) out vec3 frag_color;
void main() {
    float x = gl_FragCoord.x;
    while (x >= 0.0) { x = x * 1.0001 + 1.0; }
    while (x >= 0.0) { x = x * 0.9999 + 1.0; }
    while (x >= 0.0) { x = x * 1.0001 + 1.0; }
    while (x >= 0.0) { x = x * 0.9999 + 1.0; }
    frag_color = vertex_color * x;
}
