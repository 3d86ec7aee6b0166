#version 450
layout(location = 0) in vec3 position;
layout(location = 4) in vec2 texcoord;
layout(set = 0, binding = 0, std140) uniform Uniforms {
    mat4 ModelViewProjection;
};
layout(location = 0) out vec2 uv;
void main() {
    uv = texcoord;
    gl_Position = ModelViewProjection * vec4(position, 1.0);
}
