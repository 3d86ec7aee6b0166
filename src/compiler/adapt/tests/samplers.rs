//! The adapter's rules for samplers.

use super::*;

#[test]
fn samplers_become_texture_and_sampler_pairs_with_every_use_rewritten() {
    let fs = "#version 150\nuniform sampler2D texNormalMap;\nuniform sampler2D albedo;\nin vec3 n;\nout vec4 color;\n\
              vec3 fetch(sampler2D s, vec2 uv) { return texture(s, uv).rgb; }\n\
              void main() {\n  vec3 a = texture2D(albedo, n.xy).rgb;\n  vec3 b = fetch(texNormalMap, n.xy);\n\
              ivec2 size = textureSize(albedo, 0);\n  color = vec4(a + b + vec3(size, 0), 1.0);\n}\n";
    let p = ok_pair(VS, fs);
    let t = &p.fragment.text;
    contains(t, "layout(set = 0, binding = 1) uniform texture2D texNormalMap; layout(set = 0, binding = 2) uniform sampler texNormalMap_sampler;");
    contains(t, "layout(set = 0, binding = 3) uniform texture2D albedo;");
    contains(t, "texture(sampler2D(albedo, albedo_sampler), n.xy)");
    contains(t, "fetch(texNormalMap, texNormalMap_sampler, n.xy)");
    contains(t, "vec3 fetch(texture2D s, sampler s_sampler, vec2 uv) { return texture(sampler2D(s, s_sampler), uv).rgb; }");
    contains(t, "textureSize(sampler2D(albedo, albedo_sampler), 0)");
    assert_eq!(p.declared.textures.len(), 2);
    assert_eq!(
        (
            p.declared.textures[1].texture_binding,
            p.declared.textures[1].sampler_binding
        ),
        (3, 4)
    );
    assert!(warned(&p, "`texture2D` is deprecated"));
    both_compile(&p);
}

#[test]
fn samplers_of_both_stages_share_bindings() {
    let vs = VS.replace("uniform mat3 NormalMatrix;", "uniform mat3 NormalMatrix;\nuniform sampler2D height;")
        .replace("gl_Position = ModelViewProjection * vec4(position, 1.0);", "gl_Position = ModelViewProjection * vec4(position + texture(height, position.xy).r, 1.0);");
    let fs = FS
        .replace(
            "uniform vec3 light_direction;",
            "uniform sampler2D albedo;\nuniform sampler2D height;\nuniform vec3 light_direction;",
        )
        .replace(
            "1.0);\n}",
            "1.0) * texture(albedo, n.xy) * texture(height, n.xy);\n}",
        );
    let p = ok_pair(&vs, &fs);
    let names: Vec<(&str, u32)> = p
        .declared
        .textures
        .iter()
        .map(|t| (t.name.as_str(), t.texture_binding))
        .collect();
    assert_eq!(names, [("height", 1), ("albedo", 3)]);
    assert!(p
        .vertex
        .text
        .contains("binding = 3) uniform texture2D albedo;"));
    assert!(p
        .fragment
        .text
        .contains("binding = 1) uniform texture2D height;"));
    both_compile(&p);
}

#[test]
fn a_uniform_of_the_other_stage_does_not_clash_with_a_global_here() {
    // The fragment uniform `tint` shares its name with a vertex global: the
    // vertex stage's copy of the block gives that member a private name.
    let vs = VS
        .replace("out vec3 n;", "out vec3 n;\nvec3 tint = vec3(1.0);")
        .replace(
            "n = NormalMatrix * normal;",
            "n = NormalMatrix * normal * tint;",
        );
    let fs = FS
        .replace(
            "uniform float shininess = 32.0;",
            "uniform vec3 tint = vec3(0.5);",
        )
        .replace("light_direction), 0.0)", "light_direction), 0.0) * tint");
    let p = ok_pair(&vs, &fs);
    assert!(
        block_line(&p.vertex.text).contains("vec3 shadelab_unused_tint;"),
        "{}",
        p.vertex.text
    );
    assert!(block_line(&p.fragment.text).contains("vec3 tint;"));
    both_compile(&p);
}

#[test]
fn cube_and_shadow_samplers_are_split_too() {
    let fs = fs_with(
        "uniform samplerCube sky;\nuniform sampler2DShadow shadow;\n\
         void main() { color = texture(sky, n) * texture(shadow, vec3(n.xy, 0.5)); }\n",
    );
    let p = ok_pair(VS, &fs);
    assert!(p.fragment.text.contains("uniform textureCube sky;"));
    assert!(p
        .fragment
        .text
        .contains("uniform samplerShadow shadow_sampler;"));
    assert!(p
        .fragment
        .text
        .contains("texture(sampler2DShadow(shadow, shadow_sampler), vec3(n.xy, 0.5))"));
    both_compile(&p);
}
