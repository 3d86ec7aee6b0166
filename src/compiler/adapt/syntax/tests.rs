use super::resolve::Scope;
use super::*;
use crate::compiler::adapt::declarations::Tokens;
use crate::compiler::adapt::lex::tokenize;

/// The bindings of every token spelled `word`, in order.
fn bindings_of(src: &str, word: &str) -> Vec<Binding> {
    let all = tokenize(src);
    let t = Tokens::new(src, &all);
    let items = super::parse_unit(&t);
    let (_, names) = resolve(&t, &items);
    assert!(names.unparsed.is_empty(), "{:?}", names.unparsed);
    (0..t.toks.len())
        .filter(|&k| t.s(k) == word)
        .map(|k| names.get(k))
        .collect()
}

/// Whether every use of `word` is local (L), global (G) or a declaration
/// (D): one letter per occurrence.
fn kinds(src: &str, word: &str) -> String {
    bindings_of(src, word)
        .iter()
        .map(|b| match b {
            Binding::Declares(Scope::Global) => 'd',
            Binding::Declares(_) => 'D',
            Binding::Local(_) => 'L',
            Binding::Global => 'G',
            Binding::Member => 'M',
            Binding::Type => 'T',
            Binding::Unresolved => '?',
        })
        .collect()
}

#[test]
fn a_for_header_scopes_its_declaration_to_the_loop() {
    let src = "uniform bool flip;\nvoid main() { for (bool flip = true; flip; flip = false) { flip; } flip; }";
    assert_eq!(kinds(src, "flip"), "dDLLLG");
}

#[test]
fn an_initialiser_reads_the_outer_name() {
    let src = "uniform float x;\nvoid main() { float x = x + 1.0; x; }";
    assert_eq!(kinds(src, "x"), "dDGL");
}

#[test]
fn several_declarators_each_declare() {
    let src = "uniform float a;\nvoid main() { float b = 1.0, a = b; a; { a; } }";
    assert_eq!(kinds(src, "a"), "dDLL");
    assert_eq!(kinds(src, "b"), "DL");
}

#[test]
fn parameters_hide_globals_and_blocks_end_their_locals() {
    let src = "uniform sampler2D tex;\nvec4 f(vec2 tex) { return vec4(tex, 0.0, 1.0); }\nvoid main() { { vec4 tex = vec4(1.0); tex; } tex; }";
    assert_eq!(kinds(src, "tex"), "dDLDLG");
}

#[test]
fn struct_types_members_and_swizzles() {
    let src = "struct S { float flip; };\nuniform bool flip;\nvoid main() { S s = S(1.0); s.flip; flip; vec3 v; v.xy; }";
    assert_eq!(kinds(src, "S"), "TTT");
    assert_eq!(kinds(src, "flip"), "MdMG");
    assert_eq!(kinds(src, "xy"), "M");
    // A struct defined in a body is a type from there on.
    let src = "void main() { struct L { vec3 p; } l; L m = L(vec3(0.0)); m.p; }";
    assert_eq!(kinds(src, "L"), "TTT");
}

#[test]
fn while_conditions_switches_and_every_statement_parse() {
    let src = "uniform int k;\nvoid main() {\n\
        while (bool go = k > 0) { go; }\n\
        do { int k = 1; k++; } while (k < 2);\n\
        switch (k) { case 1: break; default: { int k = 2; } }\n\
        if (k == 0) discard; else if (k == 1) return; else { }\n\
        int a[2] = int[2](1, 2), n = a.length();\n\
        precision highp float; ;\n\
        k > 0 ? k : -k;\n\
        }";
    assert_eq!(kinds(src, "k"), "dGDLGGDGGGGG");
    assert_eq!(kinds(src, "go"), "DL");
}

#[test]
fn a_syntax_error_leaves_the_body_unresolved() {
    let src = "uniform bool flip;\nvoid main() { float flip = ; flip; }\nvoid g() { flip; }";
    let all = tokenize(src);
    let t = Tokens::new(src, &all);
    let items = super::parse_unit(&t);
    let (_, names) = resolve(&t, &items);
    assert_eq!(names.unparsed.len(), 1);
    assert_eq!(t.s(names.unparsed[0].at), ";");
    let uses: Vec<Binding> = (0..t.toks.len())
        .filter(|&k| t.s(k) == "flip")
        .map(|k| names.get(k))
        .collect();
    assert_eq!(
        uses,
        [
            Binding::Declares(Scope::Global),
            Binding::Unresolved,
            Binding::Unresolved,
            Binding::Global
        ]
    );
}

#[test]
fn nesting_past_the_limit_is_refused_not_a_stack_overflow() {
    let deep = |n: usize| {
        format!(
            "void main() {{ float x = {}1.0{}; }}",
            "(".repeat(n),
            ")".repeat(n)
        )
    };
    let long = |n: usize| format!("void main() {{ float x = 1.0{}; }}", " + 1.0".repeat(n));
    let blocks = |n: usize| format!("void main() {}{}", "{".repeat(n), "}".repeat(n));
    for (src, fits) in [
        (deep(50), true),
        (deep(190), true),
        (deep(100_000), false),
        (long(1000), true),
        (long(100_000), false),
        (blocks(100), true),
        (blocks(199), true),
        (blocks(100_000), false),
    ] {
        let all = tokenize(&src);
        let t = Tokens::new(&src, &all);
        let items = super::parse_unit(&t);
        let (_, names) = resolve(&t, &items);
        assert_eq!(names.unparsed.is_empty(), fits, "{}", &src[..40]);
    }
}

#[test]
fn expressions_keep_precedence() {
    let src = "void main() { a = b + c * d, e; }";
    let all = tokenize(src);
    let t = Tokens::new(src, &all);
    let body = parse_body(&t, 4, t.toks.len() - 1, &mut Default::default()).unwrap();
    let Stmt::Expr { expr, .. } = &body.stmts[0] else {
        panic!("{body:?}")
    };
    // ((a = (b + (c * d))) , e)
    let Expr::Binary { lhs, op, .. } = expr else {
        panic!()
    };
    assert_eq!(t.s(*op), ",");
    let Expr::Binary { op, rhs, .. } = &**lhs else {
        panic!()
    };
    assert_eq!(t.s(*op), "=");
    let Expr::Binary { op, rhs, .. } = &**rhs else {
        panic!()
    };
    assert_eq!(t.s(*op), "+");
    assert!(matches!(&**rhs, Expr::Binary { op, .. } if t.s(*op) == "*"));
    assert_eq!(expr.tokens(), (5, t.toks.len() - 3));
}

#[test]
fn a_variable_hides_a_struct_name_until_its_scope_ends() {
    // piglit's glsl-1.20/compiler/scoping-struct-vs-variable.vert, and after.
    let src = "struct Name { float a; };\nvoid main() { { vec4 Name = vec4(1.0); gl_Position = Name; } Name n = Name(1.0); }";
    assert_eq!(kinds(src, "Name"), "TDLTT");
}
