#version 450
// Shows the normal map's texel at the vertex texture coordinate.
layout(location = 0) in vec2 uv;
layout(set = 0, binding = 1) uniform texture2D texNormalMap_texture;
layout(set = 0, binding = 2) uniform sampler texNormalMap_sampler;
layout(location = 0) out vec4 frag_color;
void main() {
    frag_color = texture(sampler2D(texNormalMap_texture, texNormalMap_sampler), uv);
}
