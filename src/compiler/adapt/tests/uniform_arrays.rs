//! Uniform arrays under the free interface: std140 arrays in the shared block,
//! array initialisers as defaults, bool arrays read back element by element
//! (the framework interface still refuses arrays: `uniforms.rs`).

use super::*;

const VS: &str = "#version 120\nuniform vec4 offsets[2];\nvoid main() { gl_Position = gl_Vertex + offsets[1]; }\n";

#[test]
fn free_interface_arrays_are_block_members() {
    let fs = "#version 120\nuniform float a[3] = float[](0.5, 1, 2.0);\nuniform mat2 m[2];\n\
              uniform bool on[2];\nuniform int k;\n\
              void main() { float x = on[k] ? a[k] : m[1][0][1]; gl_FragColor = vec4(x); }\n";
    let p = free_pair(VS, fs).unwrap();
    let u = |name: &str| p.declared.uniforms.iter().find(|u| u.name == name).unwrap();
    assert_eq!(
        (u("offsets").ty, u("offsets").array),
        (GlslType::Vec4, Some(2))
    );
    assert_eq!(u("a").array, Some(3));
    assert_eq!(u("a").default, Some(vec![0.5, 1.0, 2.0]));
    assert_eq!((u("m").ty, u("m").array), (GlslType::Mat2, Some(2)));
    let header = block_line(&p.fragment.text);
    contains(header, "vec4 offsets[2];");
    contains(header, "float a[3];");
    // mat2 travels as mat2x4 (the same std140 bytes), read back per element.
    contains(header, "mat2x4 m_u[2];");
    contains(&p.fragment.text, "mat2(m_u[1])");
    contains(header, "uint on_u[2];");
    // A bool element is read back from its uint: `on[k]` is `bool(on_u[k])`.
    contains(&p.fragment.text, "bool(on_u[k])");
    both_compile(&p);
}

#[test]
fn array_sizes_must_be_known_and_agree() {
    let fs = "#version 120\nuniform float a[] = float[](1.0, 2.0);\nvoid main() { gl_FragColor = vec4(a[1]); }\n";
    let p = free_pair(VS, fs).unwrap();
    assert_eq!(p.declared.uniforms[1].array, Some(2));
    contains(block_line(&p.fragment.text), "float a[2];");
    both_compile(&p);
    let fs = "#version 120\nuniform float a[3] = float[](1.0, 2.0);\nvoid main() { gl_FragColor = vec4(a[1]); }\n";
    let e = free_pair(VS, fs).unwrap_err();
    assert!(e[0].message.contains("initialiser of uniform `a`"), "{e:?}");
    // The two stages must declare the same length.
    let fs = "#version 120\nuniform vec4 offsets[3];\nvoid main() { gl_FragColor = offsets[2]; }\n";
    let e = free_pair(VS, fs).unwrap_err();
    assert!(e[0].message.contains("vec4[3]"), "{e:?}");
}

#[test]
fn array_sizes_may_be_macros_and_constants() {
    let fs = "#version 110\n#define SIZE 4\nconst int HALF = SIZE / 2;\n\
              uniform vec2 o[SIZE];\nuniform float c[HALF + 1];\n\
              void main() { gl_FragColor = vec4(o[3], c[2], 1.0); }\n";
    let p = free_pair(VS, fs).unwrap();
    let u = |name: &str| p.declared.uniforms.iter().find(|u| u.name == name).unwrap();
    assert_eq!((u("o").array, u("c").array), (Some(4), Some(3)));
    let header = block_line(&p.fragment.text);
    contains(header, "vec2 o[4];");
    contains(header, "float c[3];");
    both_compile(&p);
    // A size that is not an integer constant is named as such.
    let fs = "#version 110\nuniform float k;\nuniform vec2 o[SIZE];\nvoid main() { gl_FragColor = vec4(o[0], k, 1.0); }\n";
    let e = free_pair(VS, fs).unwrap_err();
    assert!(
        e[0].message.contains("size the adapter cannot read"),
        "{e:?}"
    );
}

#[test]
fn an_array_type_sizes_its_declarators() {
    let fs = "#version 120\nuniform vec2[2] c = vec2[2](vec2(0.0, 1.0), vec2(0.5));\n\
              void main() { gl_FragData[0] = vec4(c[0], c[1]); }\n";
    let p = free_pair(VS, fs).unwrap();
    let c = &p.declared.uniforms[1];
    assert_eq!(
        (c.array, c.default.clone()),
        (Some(2), Some(vec![0.0, 1.0, 0.5, 0.5]))
    );
    contains(block_line(&p.fragment.text), "vec2 c[2];");
    // `gl_FragData[0]` is the one colour output, as `gl_FragColor` would be.
    contains(&p.fragment.text, "shadelab_FragColor = vec4(c[0], c[1]);");
    both_compile(&p);
}

#[test]
fn gl_vertex_id_is_vulkans_vertex_index() {
    let vs = "#version 130\nflat out int id;\nvoid main() { id = gl_VertexID + gl_InstanceID; gl_Position = gl_Vertex; }\n";
    let fs = "#version 130\nflat in int id;\nvoid main() { gl_FragColor = vec4(float(id)); }\n";
    let p = free_pair(vs, fs).unwrap();
    contains(
        &p.vertex.text,
        "id = int(gl_VertexIndex) + int(gl_InstanceIndex);",
    );
    assert_eq!(p.vertex.original_names("gl_VertexIndex"), "gl_VertexID");
    both_compile(&p);
}

#[test]
fn a_uniform_larger_than_the_block_is_refused_at_its_declaration() {
    let fs = "#version 110\n#define N 100000000\nuniform float a[N];\nuniform vec4 fits[4096];\nvoid main() { gl_FragColor = vec4(a[0]) + fits[1]; }\n";
    let e = free_pair(VS, fs).unwrap_err();
    assert_eq!(e.len(), 1, "{e:?}");
    assert!(
        e[0].message.contains("uniform `a` takes 1600000000 bytes"),
        "{}",
        e[0].message
    );
    assert_eq!((e[0].line, e[0].column), (Some(3), Some(15)));
    // 4096 vec4s are exactly 64 KiB: accepted.
    let fs = "#version 110\nuniform vec4 fits[4096];\nvoid main() { gl_FragColor = fits[1]; }\n";
    free_pair(VS, fs).unwrap();
}
