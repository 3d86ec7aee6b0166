//! The adapter's rules for naga's gaps.

use super::*;

#[test]
fn modf_becomes_a_helper_that_assigns_the_whole_part() {
    let p = gap_pair(
        "void main() { float whole; float f = modf(n.x * 3.0, whole); vec3 w3; vec3 f3 = modf(n, w3); \
         color = vec4(f, whole, f3.x + w3.y, 1.0); }\n",
    );
    let t = &p.fragment.text;
    assert!(
        t.contains(
            "float shadelab_modf(float x, out float i) { i = trunc(x); return x - trunc(x); }"
        ),
        "{t}"
    );
    assert!(t.contains("shadelab_modf(n.x * 3.0, whole)") && t.contains("shadelab_modf(n, w3)"));
    assert!(p
        .fragment
        .renames
        .contains(&("shadelab_modf".into(), "modf".into())));
    both_compile(&p);
}

#[test]
fn matrix_comp_mult_becomes_a_helper() {
    let p = gap_pair("void main() { mat3 m = matrixCompMult(mat3(2.0), mat3(n, n, n)); color = vec4(m[0], 1.0); }\n");
    let t = &p.fragment.text;
    contains(t, "mat3 shadelab_matrixCompMult(mat3 a, mat3 b) { return mat3(a[0] * b[0], a[1] * b[1], a[2] * b[2]); }");
    assert!(t.contains("mat3 m = shadelab_matrixCompMult(mat3(2.0), mat3(n, n, n));"));
    both_compile(&p);
}

#[test]
fn non_constant_global_initialisers_move_to_the_start_of_main() {
    let fs = "#version 150\nuniform vec3 light_direction;\nin vec3 n;\nout vec4 color;\n\
              vec3 L = normalize(light_direction);\nconst float k = 0.5;\nfloat a = 2.0, b = L.x * k;\n\
              void main() {\n  color = vec4(L * a * b, 1.0);\n}\n";
    let p = ok_pair(VS, fs);
    let t = &p.fragment.text;
    contains(t, "vec3 L;\nconst float k = 0.5;\nfloat a = 2.0, b;\n");
    contains(
        t,
        "void main() { L = normalize(light_direction); b = L.x * k;\n",
    );
    // The moved text maps back to where the student wrote it.
    let moved = t.find("normalize").unwrap();
    assert_eq!(
        p.fragment.source_map.to_original(moved),
        fs.find("normalize").unwrap()
    );
    both_compile(&p);
}

#[test]
fn and_and_or_with_a_user_function_on_the_right_short_circuit() {
    let p = gap_pair(
        "float hits = 0.0;\nbool probe(float x) { hits += 1.0; return x > 0.0; }\n\
         void main() { bool a = n.x > 0.5 && probe(n.y); bool b = n.y < 0.0 || !a && probe(n.z);\n\
         bool c = n.x > 0.0 && n.y > 0.0; color = vec4(float(a), float(b), float(c), hits); }\n",
    );
    let t = &p.fragment.text;
    contains(t, "bool a = ((n.x > 0.5) ? (probe(n.y)) : false);");
    contains(
        t,
        "bool b = ((n.y < 0.0) ? true : (((!a) ? (probe(n.z)) : false)));",
    );
    // Built-ins and plain comparisons keep their operators.
    contains(t, "bool c = n.x > 0.0 && n.y > 0.0;");
    both_compile(&p);
}

#[test]
fn and_and_or_with_an_increment_or_assignment_on_the_right_short_circuit() {
    let p = gap_pair(
        "void main() { float x = n.x; float y = 0.0;\n\
         if (x <= 0.5 && ++x > 0.0) x += 0.1;\n\
         bool b = x > 2.0 || (y = 1.0) > 0.0;\n\
         color = vec4(x, y, float(b), 1.0); }\n",
    );
    let t = &p.fragment.text;
    contains(t, "if (((x <= 0.5) ? (++x > 0.0) : false)) x += 0.1;");
    contains(t, "bool b = ((x > 2.0) ? true : ((y = 1.0) > 0.0));");
    both_compile(&p);
}

#[test]
fn members_elements_and_components_passed_as_out_arguments_go_through_temporaries() {
    let p = gap_pair(
        "struct S { float v; vec3 w; };\nvoid twice(inout float x) { x *= 2.0; }\n\
         void set(out vec3 y) { y = vec3(1.0); }\nfloat get(out float z) { z = 3.0; return 1.0; }\n\
         float ret(inout float q) { return get(q); }\n\
         void main() { S s; s.v = 1.0; float arr[2]; arr[0] = 0.0; vec3 c = n;\n\
         twice(s.v); set(s.w); twice(c.x); float r = get(arr[1]);\n\
         if (r > 0.0) twice(arr[0]);\n\
         color = vec4(s.v + arr[0] + arr[1] + r, s.w.x, c.x, ret(c.y)); }\n",
    );
    let t = &p.fragment.text;
    contains(
        t,
        "{ float shadelab_tmp0 = s.v; twice(shadelab_tmp0); s.v = shadelab_tmp0; }",
    );
    contains(
        t,
        "{ vec3 shadelab_tmp1 = s.w; set(shadelab_tmp1); s.w = shadelab_tmp1; }",
    );
    assert!(
        t.contains(
            "float shadelab_tmp3 = arr[1]; float r = get(shadelab_tmp3); arr[1] = shadelab_tmp3;"
        ),
        "{t}"
    );
    contains(t, "if (r > 0.0) { float shadelab_tmp4 = arr[0]; twice(shadelab_tmp4); arr[0] = shadelab_tmp4; }");
    // naga's SPIR-V writer panics on the original form; here it writes SPIR-V.
    both_compile(&p);
    let raw = AdaptedStage {
        stage: Stage::Fragment,
        text: "#version 450\nlayout(location = 0) out vec4 color;\nstruct S { float v; };\n\
               void twice(inout float x) { x *= 2.0; }\n\
               void main() { S s; s.v = 1.0; twice(s.v); color = vec4(s.v); }\n"
            .into(),
        source_map: SourceMap::default(),
        renames: Vec::new(),
    };
    let e = naga_accepts(&raw).unwrap_err();
    contains(&e, "panicked");
}

#[test]
fn const_and_precision_qualified_parameters_are_simplified() {
    let p = gap_pair(
        "float f(const in float x, highp float y, in mediump float z) { return x + y + z; }\n\
         void main() { color = vec4(f(n.x, n.y, n.z)); }\n",
    );
    assert!(
        p.fragment
            .text
            .contains("float f(in float x, float y, in float z)"),
        "{}",
        p.fragment.text
    );
    both_compile(&p);
}

#[test]
fn return_int_literal_in_a_float_function_becomes_a_float() {
    let p = gap_pair(
        "float f(float x) { if (x < 0.0) return 0; return -1; }\nint g() { return 2; }\n\
         void main() { color = vec4(f(n.x), float(g()), 0.0, 1.0); }\n",
    );
    let t = &p.fragment.text;
    assert!(
        t.contains("return 0.0;") && t.contains("return -1.0;") && t.contains("return 2;"),
        "{t}"
    );
    both_compile(&p);
}

#[test]
fn identifiers_that_are_keywords_under_450_are_renamed_and_mapped_back() {
    let fs = fs_with(
        "uniform float sample = 1.0;\nfloat filter(float buffer) { return buffer * 2.0; }\n\
         void main() { float texture = filter(sample); vec3 input = n * texture; color = vec4(input, 1.0); }\n",
    );
    let p = ok_pair(VS, &fs);
    let t = &p.fragment.text;
    contains(t, "float sample_;");
    contains(t, "float filter_(float buffer_) { return buffer_ * 2.0; }");
    contains(
        t,
        "float texture_ = filter_(sample_); vec3 input_ = n * texture_;",
    );
    let u = p
        .declared
        .uniforms
        .iter()
        .find(|u| u.name == "sample")
        .unwrap();
    assert_eq!(u.block_name, "sample_");
    assert_eq!(
        p.fragment
            .original_names("no overload of `filter_` for `sample_`"),
        "no overload of `filter` for `sample`"
    );
    both_compile(&p);
}

#[test]
fn an_indexed_out_argument_is_written_back_where_it_was_read() {
    // GL evaluates `v[i]` once, before the call: the copy back goes to the
    // element read, although the call sets `i` to 0.
    let p = gap_pair(
        "void func(inout int i, inout float f) { i = 0; f = 1.0; }\n\
         void main() { vec4 v = vec4(0.0); int i = int(n.x) + 1; func(i, v[i]); \
         float a[2]; a[1] = 0.0; func(i, a[1]); color = v + vec4(a[1]); }\n",
    );
    let t = &p.fragment.text;
    contains(
        t,
        "{ int shadelab_idx1 = int(i); float shadelab_tmp0 = v[shadelab_idx1]; func(i, shadelab_tmp0); \
         v[shadelab_idx1] = shadelab_tmp0; }",
    );
    // A literal index cannot change: no index temporary.
    contains(
        t,
        "{ float shadelab_tmp2 = a[1]; func(i, shadelab_tmp2); a[1] = shadelab_tmp2; }",
    );
    both_compile(&p);
}

#[test]
fn do_while_loops_become_for_loops_that_test_the_condition_after_the_first_pass() {
    let p = gap_pair(
        "void main() { int x = 0; int y = 0;\n\
         do { ++x; if (x >= 2) continue; ++y; } while (x < 3);\n\
         int j = -2; do int x = (j++, 0); while (x <= 0 && j < 3);\n\
         color = vec4(float(x), float(y), float(j), 1.0); }\n",
    );
    let t = &p.fragment.text;
    contains(
        t,
        "for (bool shadelab_first0 = true; ; shadelab_first0 = false) { if (!shadelab_first0 && !(x < 3)) break; \
         { ++x; if (x >= 2) continue; ++y; } }",
    );
    // The unbraced body's declaration is inside the loop, the test before it:
    // the condition reads the outer `x`, as GLSL scopes it.
    contains(
        t,
        "for (bool shadelab_first1 = true; ; shadelab_first1 = false) { if (!shadelab_first1 && !(x <= 0 && j < 3)) break; \
         int x = (j++, 0); }",
    );
    both_compile(&p);
}

#[test]
fn unsigned_negation_and_vector_modulo_by_a_scalar_get_operands_of_one_type() {
    let fs = "#version 150\nuniform uvec2 a;\nuniform uint b;\nuniform ivec3 c;\nuniform int d;\nout vec4 color;\n\
              uvec3 f(uvec3 w, uint k) { return -w + (7u % w) + w % k; }\n\
              void main() {\n  uvec2 x = -a; x %= b; ivec3 y = c % d;\n  \
              { uvec2 b = a; x = x % b; }\n  uint z = -(b);\n  \
              color = vec4(vec2(x), float(y.x) + float(f(uvec3(z), z).x), -1.0 + float(-d));\n}\n";
    let vs = "#version 150\nin vec4 p;\nvoid main() { gl_Position = p; }\n";
    let p = free_pair(vs, fs).unwrap();
    let t = &p.fragment.text;
    for expected in [
        "uvec2 x = (uvec2(0u) - a); x %= uvec2(b); ivec3 y = c % ivec3(d);",
        // A local `b` of the vector type: nothing to spread.
        "x = x % b;",
        "uint z = (uint(0u) - (b));",
        "return (uvec3(0u) - w) + (uvec3(7u) % w) + w % uvec3(k);",
        // Signed and float negation stay as written.
        "-1.0 + float(-d)",
    ] {
        contains(t, expected);
    }
    both_compile(&p);
}

#[test]
fn integer_operand_rewrites_compose_with_a_renamed_name() {
    // `sample` is a keyword of Vulkan GLSL and is respelled: the negation and
    // the spread wrap the respelled name.
    let fs = "#version 130\nuniform uint sample;\nuniform uvec3 v;\nout vec4 color;\n\
              void main() { uvec3 r = v % sample; uint m = -sample; color = vec4(vec3(r), float(m)); }\n";
    let vs = "#version 130\nin vec4 p;\nvoid main() { gl_Position = p; }\n";
    let p = free_pair(vs, fs).unwrap();
    let t = &p.fragment.text;
    contains(
        t,
        "uvec3 r = v % uvec3(sample_); uint m = (uint(0u) - sample_);",
    );
    both_compile(&p);
}

#[test]
fn arrays_without_a_size_are_sized_as_glsl_sizes_them() {
    let fs =
        "#version 120\nfloat a[];\nconst vec2 k[] = vec2[](vec2(1.0), vec2(2.0), vec2(3.0));\n\
              float b[];\nuniform int i;\n\
              void main() {\n  float c[];\n  c[2] = 1.0; a[5] = c[2]; a[1] = 0.5; b[i] = 1.0;\n  \
              float d[] = float[](1.0, 2.0);\n  \
              gl_FragColor = vec4(a[5] + a[1], k[2].x, c[2] + d[1], b[0]);\n}\n";
    let vs = "#version 120\nvoid main() { gl_Position = gl_Vertex; }\n";
    let p = free_pair(vs, fs).unwrap();
    let t = &p.fragment.text;
    for expected in [
        // The largest constant index used, plus one.
        "float a[6];",
        "float c[3];",
        // The initialiser's element count, in the declaration and the constructor.
        "const vec2 k[3] = vec2[3](",
        "float d[2] = float[2](1.0, 2.0);",
        // Indexed by a variable: GLSL wants a size there; left as written.
        "float b[];",
    ] {
        contains(t, expected);
    }
}

#[test]
fn a_prototype_after_its_function_goes() {
    let fs =
        "#version 120\nfloat f(vec4 v);\nfloat f(vec4 v) { return v.x; }\nfloat g(float x[2]);\n\
              float f(vec4 v);\nfloat f(float x);\nfloat f(float x) { return x; }\n\
              void main() { gl_FragColor = vec4(f(vec4(0.5)), f(0.25), 0.0, 1.0); }\n";
    let vs = "#version 120\nvoid main() { gl_Position = gl_Vertex; }\n";
    let p = free_pair(vs, fs).unwrap();
    let t = &p.fragment.text;
    // The first prototype declares f(vec4) and stays, as do the ones of
    // other signatures; the one after f(vec4)'s body goes.
    assert_eq!(t.matches("float f(vec4 v);").count(), 1, "{t}");
    contains(t, "float f(float x);");
    contains(t, "float g(float x[2]);");
    both_compile(&p);
}

#[test]
fn helpers_after_main_are_declared_callees_first() {
    // Prototypes at the top in the order a student thinks of them: `shade`
    // calls `lambert`, declared after it, and `lambert` calls `clamp01`,
    // which has no prototype and is defined last.
    let fs = "#version 150\nin vec3 n;\nout vec4 color;\n\
              float shade(vec3 N);\nfloat lambert(vec3 N);\n\
              void main() { color = vec4(vec3(shade(n)), 1.0); }\n\
              float shade(vec3 N) { return lambert(N) * 0.8; }\n\
              float lambert(vec3 N) { return clamp01(dot(normalize(N), vec3(0.0, 0.0, 1.0))); }\n\
              float clamp01(float x) { return clamp(x, 0.0, 1.0); }\n";
    let p = ok_pair(VS, fs);
    let t = &p.fragment.text;
    // Before `shade` is first declared: `clamp01`, then `lambert`; the
    // prototype of `lambert` further down goes.
    let at = |s: &str| t.find(s).unwrap_or_else(|| panic!("{s} in {t}"));
    assert!(
        at("float clamp01(float x);") < at("float lambert(vec3 N);"),
        "{t}"
    );
    assert!(
        at("float lambert(vec3 N);") < at("float shade(vec3 N);"),
        "{t}"
    );
    assert_eq!(t.matches("float lambert(vec3 N);").count(), 1, "{t}");
    both_compile(&p);
    // The prototypes are on the line of the first one: `main` stays where
    // the student wrote it.
    let main = t.find("void main()").unwrap();
    let student = fs.find("void main()").unwrap();
    assert_eq!(p.fragment.source_map.to_original(main), student);
    assert_eq!(
        t[..main].matches('\n').count(),
        fs[..student].matches('\n').count()
    );
}

#[test]
fn a_callee_whose_header_needs_a_later_declaration_is_left_where_it_is() {
    // `g`'s header names `S` and `N`, declared after `f`'s prototype: a
    // prototype of `g` above `f` would not compile, so none is written (and
    // glslang's SPIR-V is kept, as before).
    for (decl, header) in [
        ("struct S { float a; };", "float g(S s)"),
        ("const int N = 2;", "float g(float v[N])"),
    ] {
        let fs = format!(
            "#version 150\nout vec4 c;\nfloat f(float x);\n{decl}\n{header};\n\
             void main() {{ c = vec4(f(1.0)); }}\nfloat f(float x) {{ return x; }}\n{header} {{ return 1.0; }}\n"
        );
        let vs = "#version 150\nin vec4 p;\nvoid main() { gl_Position = p; }\n";
        let p = free_pair(vs, &fs).unwrap();
        let t = &p.fragment.text;
        assert_eq!(t.matches(&format!("{header};")).count(), 1, "{t}");
        assert!(t.find(&format!("{header};")) > t.find(decl), "{t}");
        if let Some(Err(e)) = glslang_accepts(&p.fragment) {
            panic!("{e}");
        }
    }
    // An implicit size past GLSL's `int` is left to glslang's own sizing.
    let fs = "#version 120\nfloat a[];\nvoid main() { a[2147483647] = 1.0; gl_FragColor = vec4(a[2147483647]); }\n";
    let vs = "#version 120\nvoid main() { gl_Position = gl_Vertex; }\n";
    let p = free_pair(vs, fs).unwrap();
    contains(&p.fragment.text, "float a[];");
}
