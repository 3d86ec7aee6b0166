#version 450
// Diffuse lighting in world space; the uniform block's layout is mirrored by
// tests/common/mod.rs::lit_interface.
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(set = 0, binding = 0, std140) uniform Uniforms {
    mat4 ModelViewProjection;
    mat4 Model;
    vec3 light_position;
    float ambient;
    vec3 tint;
};
layout(location = 0) out vec3 world_normal;
layout(location = 1) out vec3 world_position;
void main() {
    world_normal = mat3(Model) * normal;
    world_position = (Model * vec4(position, 1.0)).xyz;
    gl_Position = ModelViewProjection * vec4(position, 1.0);
}
