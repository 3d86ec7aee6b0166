//! `flow`: recursion, a vertex stage without `gl_Position`, endless loops.

use super::*;

/// The fragment shader FS with `code` before `main` and `body` at the start
/// of `main`.
fn fs_with(code: &str, body: &str) -> String {
    FS.replace(
        "void main() {\n",
        &format!("{code}\nvoid main() {{\n{body}\n"),
    )
}

fn warnings(vs: &str, fs: &str) -> Vec<String> {
    ok_pair(vs, fs)
        .warnings
        .iter()
        .map(|d| d.message.clone())
        .collect()
}

#[test]
fn recursion_is_an_error_at_the_call_that_closes_the_cycle() {
    let fs = fs_with(
        "float f(float x);\nfloat g(float x) { return x > 1.0 ? f(x - 1.0) : x; }\nfloat f(float x) { return g(x * 0.5); }",
        "float k = f(2.0);",
    );
    let e = errors(VS, &fs);
    assert_eq!(e.len(), 1, "{e:#?}");
    assert!(
        e[0].message
            .starts_with("`f` calls itself (f -> g -> f); GLSL does not allow recursion"),
        "{}",
        e[0].message
    );
    // The `f` called in g's body, on line 7 of the file.
    assert_eq!((e[0].line, e[0].column), (Some(7), Some(37)), "{e:#?}");
    // A function calling itself directly.
    let fs = fs_with("float h(float x) { return x < 1.0 ? x : h(x - 1.0); }", "");
    let e = errors(VS, &fs);
    assert!(
        e[0].message.starts_with("`h` calls itself (h -> h)"),
        "{e:#?}"
    );
}

#[test]
fn overloads_calling_each_other_are_no_recursion() {
    let fs = fs_with(
        "float f(float x) { return x * 2.0; }\nvec2 f(vec2 v) { return vec2(f(v.x), f(v.y)); }",
        "vec2 k = f(vec2(1.0));",
    );
    ok_pair(VS, &fs);
}

#[test]
fn a_vertex_stage_that_never_writes_gl_position_is_an_error() {
    let vs = VS.replace(
        "gl_Position = ModelViewProjection * vec4(position, 1.0);\n",
        "",
    );
    assert_ne!(vs, VS);
    let e = errors(&vs, FS);
    assert!(
        e[0].message.contains("never writes `gl_Position`"),
        "{e:#?}"
    );
    // Written in a helper, through a swizzle, or by a macro: a write.
    for write in [
        "void put() { gl_Position = vec4(0.0); }\nvoid main() {\n    put();\n",
        "void main() {\n    gl_Position.xyzw = vec4(0.0);\n",
        "#define OUT gl_Position\nvoid main() {\n    OUT = vec4(0.0);\n",
    ] {
        let vs = vs.replace("void main() {\n", write);
        ok_pair(&vs, FS);
    }
}

#[test]
fn a_loop_that_cannot_end_is_a_warning_naming_why() {
    let fs = fs_with(
        "",
        "float k = 0.0; int n = 0;\n\
         while (true) { k += 0.1; }\n\
         while (n < 4) { k += 0.1; }\n\
         for (;;) { k += 1.0; }\n\
         do { k *= 0.5; } while (shininess > 0.0);",
    );
    let w = warnings(VS, &fs);
    let endless: Vec<&String> = w.iter().filter(|m| m.contains("never ends")).collect();
    assert_eq!(endless.len(), 4, "{w:#?}");
    assert!(endless[0].contains("its condition is always true"));
    assert!(endless[1].contains("reads only `n`, which the loop never changes"));
    assert!(endless[2].contains("it has no condition"));
    assert!(endless[3].contains("reads only `shininess`"));
}

#[test]
fn loops_that_end_are_no_warning() {
    let fs = fs_with(
        "float step_k(inout float k) { k += 1.0; return k; }",
        "float k = 0.0; int n = 0;\n\
         for (int i = 0; i < 8; i++) { k += 0.01; }\n\
         while (n < 4) { n++; }\n\
         while (true) { k += 0.1; if (k > 1.0) break; }\n\
         while (true) { if (k > 2.0) return; k += 1.0; }\n\
         while (k < 5.0) { step_k(k); }\n\
         float whole = 0.0; while (whole < 3.0) { k += modf(k + 1.5, whole); }\n\
         while (true) { for (int j = 0; j < 2; j++) { if (j > 0) break; } discard; }\n\
         while (false) { }",
    );
    let w = warnings(VS, &fs);
    assert!(!w.iter().any(|m| m.contains("never ends")), "{w:#?}");
    // A break inside an inner loop leaves only that loop.
    let fs = fs_with(
        "",
        "float k = 0.0;\nwhile (true) { for (int j = 0; j < 2; j++) { break; } k += 1.0; }",
    );
    let w = warnings(VS, &fs);
    assert_eq!(
        w.iter().filter(|m| m.contains("never ends")).count(),
        1,
        "{w:#?}"
    );
}
