//! The compatibility built-ins of generic GLSL beyond the vertex inputs and
//! matrices: `gl_TexCoord[]` as a varying (redeclared or not), GL state of
//! struct type as constants, sampler array elements, GL's clamp of vertex
//! colours, the header outside a `#ifdef` block, and the limit on call trees.

use super::*;

const PLAIN_VS: &str = "void main() { gl_Position = gl_Vertex; }\n";

#[test]
fn tex_coord_is_one_varying_of_gl_max_texture_coords_whatever_a_stage_redeclares() {
    let vs = "varying vec4 gl_TexCoord[5];\nvoid main() {\n  gl_Position = gl_Vertex;\n  gl_TexCoord[3] = vec4(0.5);\n}\n";
    let fs = "void main() { gl_FragColor = gl_TexCoord[3]; }\n";
    let p = free_pair(vs, fs).unwrap();
    contains(
        &p.vertex.text,
        "layout(location = 0) out vec4 shadelab_TexCoord[8];",
    );
    contains(&p.vertex.text, "shadelab_TexCoord[3] = vec4(0.5);");
    assert!(!p.vertex.text.contains("varying"), "{}", p.vertex.text);
    contains(
        &p.fragment.text,
        "layout(location = 0) in vec4 shadelab_TexCoord[8];",
    );
    contains(&p.fragment.text, "= shadelab_TexCoord[3];");
    assert_eq!(locations(&p.declared.varyings), [("gl_TexCoord", 0)]);
    both_compile(&p);
}

#[test]
fn a_conditional_block_before_the_first_token_is_decided_first() {
    let vs = "#version 110\n#ifdef GL_ES\nprecision mediump float;\n#endif\nvoid main() {\n  gl_Position = gl_Vertex;\n}\n";
    let p = free_pair(vs, "void main() { gl_FragColor = vec4(1.0); }\n").unwrap();
    let t = &p.vertex.text;
    assert!(t.contains("in vec4 shadelab_Vertex;"), "{t}");
    // GL_ES is not defined in desktop GLSL: the block is gone.
    assert!(!t.contains("#ifdef") && !t.contains("precision"), "{t}");
    // The student's lines keep their numbers in messages.
    let at = t.find("gl_Position = shadelab_Vertex").unwrap();
    let map = &p.vertex.source_map;
    assert_eq!(map.original_line_of(map.to_original(at)), 6);
    both_compile(&p);
}

#[test]
fn gl_state_of_struct_type_reads_gl_initial_values() {
    let fs = "uniform int index;\n\
              vec4 mix_lighting(gl_LightSourceParameters l) { return l.constantAttenuation / 2.0 + l.ambient.xwxx; }\n\
              void main() { gl_FragColor = mix_lighting(gl_LightSource[index]) * gl_DepthRange.far; }\n";
    let p = free_pair(PLAIN_VS, fs).unwrap();
    let t = &p.fragment.text;
    contains(t, "struct shadelab_LightSourceParameters { vec4 ambient;");
    contains(t, "const shadelab_LightSourceParameters shadelab_LightSource[8] = shadelab_LightSourceParameters[8](shadelab_LightSourceParameters(vec4(0.0, 0.0, 0.0, 1.0), vec4(1.0),");
    contains(t, "const shadelab_DepthRangeParameters shadelab_DepthRange = shadelab_DepthRangeParameters(0.0, 1.0, 1.0);");
    contains(t, "vec4 mix_lighting(shadelab_LightSourceParameters l)");
    contains(
        t,
        "mix_lighting(shadelab_LightSource[index]) * shadelab_DepthRange.far",
    );
    assert_eq!(
        p.fragment.original_names("shadelab_LightSource"),
        "gl_LightSource"
    );
    both_compile(&p);
}

#[test]
fn light_and_light_model_products_read_gl_initial_values() {
    let vs = "#version 120\nvoid main() {\n    vec3 n = normalize(gl_NormalMatrix * gl_Normal);\n    float d = max(dot(n, vec3(0.0, 0.0, 1.0)), 0.0);\n    gl_FrontColor = gl_FrontLightModelProduct.sceneColor + gl_FrontLightProduct[0].ambient + d * gl_FrontLightProduct[0].diffuse + gl_BackLightProduct[1].specular + gl_BackLightModelProduct.sceneColor;\n    gl_Position = ftransform();\n}\n";
    let p = free_pair(vs, "void main() { gl_FragColor = gl_Color; }\n")
        .unwrap_or_else(|e| panic!("{e:#?}"));
    contains(
        &p.vertex.text,
        "shadelab_LightProducts(vec4(0.0, 0.0, 0.0, 1.0), vec4(0.8, 0.8, 0.8, 1.0)",
    );
    contains(
        &p.vertex.text,
        "shadelab_LightModelProducts(vec4(0.04, 0.04, 0.04, 1.0))",
    );
    both_compile(&p);
}

#[test]
fn the_core_profile_gets_the_depth_range_only() {
    let fs = FS.replace(
        "color = vec4(",
        "float far = gl_DepthRange.far;\n    color = far * vec4(",
    );
    let p = ok_pair(VS, &fs);
    contains(&p.fragment.text, "const shadelab_DepthRangeParameters");
    assert!(!p.fragment.text.contains("LightSource"));
    both_compile(&p);
}

#[test]
fn sampler_array_elements_are_samplers_of_their_own() {
    let fs = "varying vec4 uv;\nuniform sampler2D tex[2];\n\
              vec4 fetch(sampler2D s) { return texture2D(s, uv.xy); }\n\
              void main() { gl_FragColor = texture2D(tex[1], uv.xy) + fetch(tex[0]); }\n";
    let vs = "varying vec4 uv;\nvoid main() { gl_Position = gl_Vertex; uv = gl_Vertex; }\n";
    let p = free_pair(vs, fs).unwrap();
    assert_eq!(texture_names(&p), ["tex[0]", "tex[1]"]);
    let t = &p.fragment.text;
    contains(
        t,
        "uniform texture2D tex_1; layout(set = 0, binding = 4) uniform sampler tex_1_sampler;",
    );
    contains(t, "texture(sampler2D(tex_1, tex_1_sampler), uv.xy)");
    contains(t, "fetch(tex_0, tex_0_sampler)");
    both_compile(&p);
}

#[test]
fn a_sampler_array_stays_refused_by_the_framework_interface() {
    let fs = FS.replace(
        "uniform vec3 light_direction;",
        "uniform vec3 light_direction;\nuniform sampler2D maps[2];",
    );
    let e = errors(VS, &fs);
    assert!(
        e.iter().any(|d| d.message.contains("`maps` is an array")),
        "{e:#?}"
    );
}

#[test]
fn vertex_colours_are_clamped_wherever_main_ends() {
    let vs = "uniform int early;\nvoid main() {\n  gl_Position = gl_Vertex;\n  gl_FrontColor = vec4(-2.0);\n  if (early == 1) return;\n  gl_FrontSecondaryColor = vec4(3.0);\n}\n";
    let fs = "void main() { gl_FragColor = gl_Color + gl_SecondaryColor; }\n";
    let p = free_pair(vs, fs).unwrap();
    let t = &p.vertex.text;
    let clamps = " shadelab_FrontColor = clamp(shadelab_FrontColor, 0.0, 1.0); shadelab_FrontSecondaryColor = clamp(shadelab_FrontSecondaryColor, 0.0, 1.0);";
    contains(t, &format!("if (early == 1) {{{clamps} return; }}"));
    contains(t, &format!("= vec4(3.0);\n{clamps} }}"));
    assert!(!p.fragment.text.contains("clamp"), "{}", p.fragment.text);
    both_compile(&p);
}

#[test]
fn a_call_tree_that_doubles_at_each_level_is_refused_at_main() {
    let mut fs = String::from("void f40() { gl_FragColor = exp(gl_FragColor); }\n");
    for k in (0..40).rev() {
        fs.push_str(&format!("void f{k}() {{ f{}(); f{}(); }}\n", k + 1, k + 1));
    }
    fs.push_str("void main() { f0(); }\n");
    let e = free_pair(PLAIN_VS, &fs).unwrap_err();
    assert!(
        e.iter()
            .any(|d| d.message.contains("once every call is inlined")),
        "{e:#?}"
    );
    // Ten levels inline to about ten thousand tokens: well within.
    let shallow = fs.replace("void main() { f0(); }", "void main() { f30(); }");
    free_pair(PLAIN_VS, &shallow).unwrap();
}

#[test]
fn the_rest_of_glsl_120s_compatibility_state_and_varyings() {
    let vs = "#version 120\nvarying float d;\nvoid main() {\n    vec4 eye = gl_ModelViewMatrix * gl_Vertex;\n    gl_ClipVertex = eye;\n    gl_FogFragCoord = abs(eye.z) * gl_FogCoord;\n    gl_BackColor = gl_Color;\n    d = dot(gl_EyePlaneS[0], eye) + gl_ObjectPlaneT[1].y + gl_Point.size + gl_NormalScale + gl_ClipPlane[0].x + gl_TextureEnvColor[2].w;\n    gl_TexCoord[0] = gl_TextureMatrix[0] * gl_TextureMatrixInverse[1] * gl_MultiTexCoord5;\n    gl_Position = gl_ProjectionMatrix * gl_ModelViewMatrixInverseTranspose * gl_ModelViewProjectionMatrixInverse * eye;\n}\n";
    let fs = "#version 120\nvarying float d;\nvoid main() { gl_FragColor = vec4(d, gl_FogFragCoord, gl_TexCoord[0].x, 1.0); }\n";
    let p = free_pair(vs, fs).unwrap_or_else(|e| panic!("{e:#?}"));
    let t = &p.vertex.text;
    contains(
        t,
        "const vec4 shadelab_EyePlaneS[8] = vec4[8](vec4(1.0, 0.0, 0.0, 0.0),",
    );
    contains(
        t,
        "const shadelab_PointParameters shadelab_Point = shadelab_PointParameters(1.0, 0.0, 255.0,",
    );
    let scale = p
        .declared
        .uniforms
        .iter()
        .find(|u| u.name == "gl_NormalScale")
        .unwrap();
    assert_eq!(scale.default, Some(vec![1.0]));
    let names: Vec<&str> = p
        .declared
        .varyings
        .iter()
        .map(|v| v.name.as_str())
        .collect();
    assert!(
        names.contains(&"gl_FogFragCoord") && names.contains(&"gl_ClipVertex"),
        "{names:?}"
    );
    assert!(warnings_of(&p).is_empty(), "{:?}", warnings_of(&p));
    both_compile(&p);
}
