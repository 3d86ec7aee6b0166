//! The adapter's rules for never panics.

use super::*;

/// A small deterministic generator, so failures reproduce.
struct XorShift(u64);

impl XorShift {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
}

fn survive(vs: &[u8], fs: &[u8]) {
    let v = ShaderSource {
        path: "vs.txt".into(),
        bytes: vs.to_vec(),
        stage: Stage::Vertex,
    };
    let f = ShaderSource {
        path: "fs.txt".into(),
        bytes: fs.to_vec(),
        stage: Stage::Fragment,
    };
    for opts in [
        AdaptOptions::default(),
        AdaptOptions {
            free_interface: true,
        },
    ] {
        match adapt_pair(&v, &f, &opts) {
            Ok(p) => {
                for s in [&p.vertex, &p.fragment] {
                    for i in (0..=s.text.len()).step_by(97) {
                        s.source_map.to_original(i);
                    }
                    s.source_map.line_to_original(usize::MAX);
                    s.source_map.line_to_original(0);
                }
            }
            Err(e) => assert!(!e.is_empty()),
        }
        let _ = adapt_stage(&v, &opts);
        let _ = adapt_stage(&f, &opts);
    }
}

#[test]
fn never_panics_on_hostile_input() {
    let v150 = "#version 150\n";
    survive(b"", b"");
    survive(b"#version 150", b"#version 150 core");
    survive(&[0xff, 0xfe, 0x00, 0x80], FS.as_bytes());
    // Names the other stage declares, as the very first token here.
    survive(
        b"#version 150\nuniform sampler2D tex; uniform bool b;\n",
        b"#version 150\ntex b",
    );
    survive(
        b"#version 150\ntex b",
        b"#version 150\nuniform sampler2D tex; uniform bool b;\n",
    );
    survive(
        format!("{v150}uniform float a = 1.0; /* never closed").as_bytes(),
        FS.as_bytes(),
    );
    survive(
        format!("{v150}void main() {{ {{ {{ ((( [[ ").as_bytes(),
        format!("{v150}}}}} ))) ]] ;;").as_bytes(),
    );
    survive(format!("{v150}uniform float a = ((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((1.0;").as_bytes(), FS.as_bytes());
    survive(format!("{v150}in vec3 position, ;\nout vec3 , n;\nuniform ;\nuniform sampler2D;\nvoid f(sampler2D) ; void main() {{ f(x.y, ) && f(; return 0; }}").as_bytes(), FS.as_bytes());
    // Random bytes, and random soups of GLSL tokens (which reach deeper).
    let pieces = [
        "uniform",
        "in",
        "out",
        "varying",
        "attribute",
        "vec3",
        "float",
        "sampler2D",
        "bool",
        "mat3",
        "struct",
        "{",
        "}",
        "(",
        ")",
        "[",
        "]",
        ";",
        ",",
        "=",
        "&&",
        "||",
        "?",
        ":",
        "return",
        "main",
        "void",
        "f",
        "x",
        ".",
        "1",
        "0.5",
        "modf",
        "matrixCompMult",
        "texture2D",
        "sample",
        "gl_FragColor",
        "position",
        "n",
        "#define X\n",
        "/*",
        "*/",
        "//",
        "\n",
        "-",
        "flat",
        "out vec4 c;",
        "layout",
        "if",
        "else",
        "inout",
        "\u{e9}",
    ];
    let mut rng = XorShift(0x9e37_79b9_7f4a_7c15);
    let mut previous = String::from(v150);
    for round in 0..600 {
        let len = (rng.next() % 200) as usize;
        let mut text = String::from(v150);
        let mut bytes = Vec::new();
        for _ in 0..len {
            text.push_str(pieces[(rng.next() % pieces.len() as u64) as usize]);
            text.push(' ');
            bytes.push(rng.next() as u8);
        }
        match round % 3 {
            0 => {
                survive(text.as_bytes(), FS.as_bytes());
                survive(VS.as_bytes(), text.as_bytes());
            }
            1 => survive(&bytes, text.as_bytes()),
            // Two soups: names declared in one stage and used in the other.
            _ => survive(previous.as_bytes(), text.as_bytes()),
        }
        previous = text;
    }
}

#[test]
fn adapts_a_four_megabyte_file() {
    let mut fs =
        String::from("#version 150\nin vec3 n;\nout vec4 color;\nuniform float sample = 1.0;\n");
    let mut i = 0;
    while fs.len() < 4 << 20 {
        fs.push_str(&format!(
            "float f{i}(float x) {{ return x * sample + 0; }} // filler\n"
        ));
        i += 1;
    }
    fs.push_str("void main() { color = vec4(f0(n.x)); }\n");
    let p = ok_pair(VS, &fs);
    assert_eq!(p.fragment.text.lines().count(), fs.lines().count());
    let last = p.fragment.text.rfind("void main").unwrap();
    assert_eq!(
        p.fragment.source_map.to_original(last),
        fs.rfind("void main").unwrap()
    );
}

#[test]
fn non_utf8_input_is_a_diagnostic_with_the_offset() {
    let mut bytes = FS.as_bytes().to_vec();
    bytes[20] = 0xff;
    let f = ShaderSource {
        path: "fsBad.txt".into(),
        bytes,
        stage: Stage::Fragment,
    };
    let e = adapt_pair(&source(Stage::Vertex, VS), &f, &AdaptOptions::default()).unwrap_err();
    assert_eq!(e.len(), 1);
    assert!(
        e[0].message.contains("not UTF-8") && e[0].message.contains("offset 20"),
        "{}",
        e[0].message
    );
    assert_eq!(e[0].file, PathBuf::from("fsBad.txt"));
    assert_eq!(e[0].line, Some(2));
}

#[test]
fn unterminated_comment_is_reported_where_it_opens() {
    let e = errors(VS, &format!("{FS}/* open"));
    assert!(e[0].message.contains("unterminated block comment"));
    assert_eq!(e[0].line, Some(FS.lines().count() + 1));
}

#[test]
fn deep_nesting_and_huge_declaration_lists_stay_bounded() {
    // A long `&&` chain of user calls, a deep unary chain, deep braces.
    let calls = vec!["probe(n.x)"; 5000].join(" && ");
    let fs = fs_with(&format!(
        "bool probe(float x) {{ return x > 0.0; }}\nuniform float k = {}1.0;\n\
         void main() {{ bool b = n.y > 0.0 && {calls}; {}{} color = vec4(float(b)); }}\n",
        "-".repeat(100_000),
        "{".repeat(20_000),
        "}".repeat(20_000),
    ));
    survive(VS.as_bytes(), fs.as_bytes());
    // Calls nested 5 000 deep with a component as the `out` argument, and a
    // 5 000-long chain: bounded scans, no recursion without limit.
    let nested = format!("{}s.x{}", "g(".repeat(5_000), ")".repeat(5_000));
    let chain = vec!["probe(n.x)"; 5_000].join(" || ");
    let fs = fs_with(&format!(
        "bool probe(float x) {{ return x > 0.0; }}\nfloat g(inout float x) {{ return x; }}\n\
         void main() {{ vec3 s = n; float r = {nested}; bool b = {chain}; color = vec4(r, float(b), 0.0, 1.0); }}\n"
    ));
    survive(VS.as_bytes(), fs.as_bytes());
    // Many uniforms, samplers and varyings: each is looked up, not searched for.
    let mut vs = String::from("#version 150\nin vec3 position;\n");
    let mut fs = String::from("#version 150\nout vec4 color;\n");
    for i in 0..5_000 {
        vs.push_str(&format!(
            "uniform bool b{i}; uniform sampler2D s{i}; out vec3 v{i};\n"
        ));
        fs.push_str(&format!(
            "uniform bool b{i}; uniform sampler2D s{i}; in vec3 v{i};\n"
        ));
    }
    vs.push_str("void main() { gl_Position = vec4(position, 1.0); }\n");
    fs.push_str("void main() { color = vec4(v0, float(b0)) * texture(s0, v0.xy); }\n");
    let p = ok_pair(&vs, &fs);
    assert_eq!(p.declared.uniforms.len(), 5_000);
    assert_eq!(p.declared.textures.len(), 5_000);
    assert_eq!(p.declared.varyings.len(), 5_000);
    let count = |what: &str| {
        p.warnings
            .iter()
            .filter(|w| w.message.contains(what))
            .count()
    };
    assert_eq!(
        count("no initialiser"),
        5_000,
        "one no-initialiser warning per uniform"
    );
    assert_eq!(
        count("not the framework's"),
        5_000,
        "one warning per sampler, not per stage"
    );
}
