#version 450
layout(location = 0) in vec3 world_normal;
layout(location = 1) in vec3 world_position;
layout(set = 0, binding = 0, std140) uniform Uniforms {
    mat4 ModelViewProjection;
    mat4 Model;
    vec3 light_position;
    float ambient;
    vec3 tint;
};
layout(location = 0) out vec4 frag_color;
void main() {
    vec3 n = normalize(world_normal);
    vec3 l = normalize(light_position - world_position);
    float diffuse = max(dot(n, l), 0.0);
    frag_color = vec4(tint * (ambient + (1.0 - ambient) * diffuse), 1.0);
}
