//! glsl-lang 0.8 (and its preprocessor, glsl-lang-pp) on the files that
//! shadelab's own parser is measured on (`tools/parse-corpus`), so that the
//! two can be compared in one run: which files each reads, how long it takes,
//! and where its spans point.
//!
//! In: the folder `parse_corpus --dump DIR` wrote: `index.tsv` (one line per
//! file: the dump's name, the original path, `generic` or `course`,
//! `pass`/`fail`, the verdict Mesa or piglit expects, and the `#version`
//! shadelab's preprocessor read) and, for each file, shadelab's
//! preprocessed text.
//!
//! Two ways of reading each file:
//! - `full`: glsl-lang-pp and the parser on the file as written (what
//!   replacing both of shadelab's stages would give);
//! - `parser`: the parser alone on shadelab's preprocessed text (what
//!   replacing only the syntax tree would give).
//!
//! Span quality: for every identifier in the tree from `full`, whether the
//! bytes its span covers in the original file are the identifier; a name
//! that came from a macro points somewhere else (the definition, or
//! nowhere).
//!
//! Usage: glsl-lang-measure DUMP_DIR [--list]
//!        glsl-lang-measure --spans FILE   (the identifiers of one file
//!        whose spans do not cover their name)

use std::path::Path;
use std::time::{Duration, Instant};

use glsl_lang::ast::{self, TranslationUnit};
use glsl_lang::lexer::min::str::Lexer as MinLexer;
use glsl_lang::parse::{IntoParseBuilderExt, ParseBuilder, ParseOptions};
use glsl_lang::visitor::{Host, Visit, Visitor};

#[derive(Default)]
struct Tally {
    files: usize,
    read: usize,
    refused_expected_pass: usize,
    refused_expected_fail: usize,
    time: Duration,
}

impl Tally {
    fn print(&self, what: &str) {
        println!(
            "{what}: {} files, {} read; refused: {} expected to compile, {} expected to fail; \
             {:.1} ms in all, {:.1} us per file",
            self.files,
            self.read,
            self.refused_expected_pass,
            self.refused_expected_fail,
            self.time.as_secs_f64() * 1e3,
            self.time.as_secs_f64() * 1e6 / self.files.max(1) as f64
        );
    }
}

/// Counts identifiers whose span covers their own name in `text`;
/// `show`: prints each one that does not, with what its span covers.
struct Spans<'a> {
    text: &'a str,
    exact: usize,
    elsewhere: usize,
    none: usize,
    show: bool,
}

impl Visitor for Spans<'_> {
    fn visit_identifier(&mut self, id: &ast::Identifier) -> Visit {
        match id.span {
            None => self.none += 1,
            Some(span) => {
                let r = span.range();
                let (a, b) = (usize::from(r.start()), usize::from(r.end()));
                if self.text.get(a..b) == Some(id.0.as_str()) {
                    self.exact += 1;
                } else {
                    self.elsewhere += 1;
                    if self.show {
                        let line = 1 + self.text[..a.min(self.text.len())].matches('\n').count();
                        let covered = self.text.get(a..b).unwrap_or("(past the end)");
                        println!("`{}`: line {line}, its span covers `{covered}`", id.0);
                    }
                }
            }
        }
        Visit::Children
    }
}

fn opts(generic: bool) -> ParseOptions {
    ParseOptions {
        // A generic file without `#version` is GLSL 1.10; a course file must
        // say 150 (shadelab refuses it otherwise, before any parser).
        default_version: if generic { 110 } else { 150 },
        ..Default::default()
    }
}

fn main() {
    let mut args = std::env::args().skip(1);
    let Some(dir) = args.next() else {
        eprintln!("usage: glsl-lang-measure DUMP_DIR [--list]");
        std::process::exit(2);
    };
    if dir == "--spans" {
        let file = args.next().unwrap_or_default();
        let text = std::fs::read_to_string(&file).unwrap_or_else(|e| {
            eprintln!("glsl-lang-measure: {file}: {e}");
            std::process::exit(1);
        });
        match text.as_str().builder::<TranslationUnit>().opts(&opts(false)).parse() {
            Ok((tu, _, _)) => tu.visit(&mut Spans {
                text: &text,
                exact: 0,
                elsewhere: 0,
                none: 0,
                show: true,
            }),
            Err(e) => println!("{file}: {}", one_line(&e.to_string())),
        }
        return;
    }
    let list = args.next().as_deref() == Some("--list");
    let dir = Path::new(&dir);
    let index = match std::fs::read_to_string(dir.join("index.tsv")) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("glsl-lang-measure: {}: {e}", dir.join("index.tsv").display());
            std::process::exit(1);
        }
    };
    let (mut full, mut parser) = (Tally::default(), Tally::default());
    let mut spans = (0, 0, 0);
    for line in index.lines() {
        let f: Vec<&str> = line.split('\t').collect();
        let [dump, original, kind, expect, version] = f[..] else {
            continue;
        };
        let generic = kind == "generic";
        let expect_pass = expect == "pass";
        let Ok(raw) = std::fs::read(original) else {
            continue;
        };
        let raw = String::from_utf8_lossy(&raw);
        let raw = raw.strip_prefix('\u{feff}').unwrap_or(&raw).to_string();
        let opts = opts(generic);
        // The parser alone does not read `#version` (its lexer knows no
        // directives): it is told the version, or `uint` is not a type.
        let parser_opts = ParseOptions {
            default_version: version.parse().unwrap_or(opts.default_version),
            ..opts
        };

        full.files += 1;
        let start = Instant::now();
        let result = raw
            .as_str()
            .builder::<TranslationUnit>()
            .opts(&opts)
            .parse();
        full.time += start.elapsed();
        match result {
            Ok((tu, _, _)) => {
                full.read += 1;
                let mut s = Spans {
                    text: &raw,
                    exact: 0,
                    elsewhere: 0,
                    none: 0,
                    show: false,
                };
                tu.visit(&mut s);
                spans.0 += s.exact;
                spans.1 += s.elsewhere;
                spans.2 += s.none;
            }
            Err(e) => {
                if expect_pass {
                    full.refused_expected_pass += 1;
                    if list {
                        println!("full\t{original}\t{}", one_line(&e.to_string()));
                    }
                } else {
                    full.refused_expected_fail += 1;
                }
            }
        }

        // shadelab's preprocessed text: absent where shadelab refused the
        // file before its tree (the preprocessor, `#version`, limits).
        let Ok(pre) = std::fs::read_to_string(dir.join(dump)) else {
            continue;
        };
        parser.files += 1;
        let start = Instant::now();
        let result = ParseBuilder::<MinLexer, TranslationUnit>::new(&pre)
            .opts(&parser_opts)
            .parse();
        parser.time += start.elapsed();
        match result {
            Ok(_) => parser.read += 1,
            Err(e) if expect_pass => {
                parser.refused_expected_pass += 1;
                if list {
                    println!("parser\t{original}\t{}", one_line(&e.to_string()));
                }
            }
            Err(_) => parser.refused_expected_fail += 1,
        }
    }
    full.print("glsl-lang-pp + glsl-lang, the files as written");
    parser.print("glsl-lang on shadelab's preprocessed text");
    println!(
        "identifier spans (full): {} cover their name, {} point elsewhere, {} have none",
        spans.0, spans.1, spans.2
    );
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}
