//! How the adapter's syntax tree reads a corpus of GLSL files: the function
//! bodies it parses, the ones it cannot (with the file, line and what it
//! expected), and the time to read each file up to its tree (preprocessor,
//! declarations, bodies, scopes), in process.
//!
//! Files are `.vert`, `.frag` (piglit's compiler tests, read as generic
//! files: any names, GLSL 1.10 to 1.50) and `vs*.txt`/`fs*.txt` (course
//! files). A piglit file says what Mesa should do with it in its header
//! (`expect_result: pass`), and the student corpus's `mesa-verdicts.tsv`
//! (beside the folder given) says what Mesa did; unparsed bodies are
//! counted apart for files expected to compile, where each one is a gap of
//! the parser.
//!
//! Usage: cargo run --release --example parse_corpus -- [--dump OUT] DIR...
//! (`tools/parse-corpus` runs it on glsl/, the student corpus and piglit.)
//!
//! `--dump OUT` also writes, for every file the adapter reads up to its
//! tree, the preprocessed text it parses (`OUT/NNNNN.vert` or `.frag`), and
//! `OUT/index.tsv`: the dump's name, the file, `generic` or `course`, the
//! expected verdict (`pass`/`fail`) and the `#version` the preprocessor
//! read (0 where there is no dump), for every file read. That is the
//! input of `tools/measure-glsl-lang`, which reads the same files with
//! glsl-lang.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use shadelab::compiler::adapt::read_syntax;
use shadelab::compiler::preprocess::preprocess;
use shadelab::compiler::{ShaderSource, Stage};

fn files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        eprintln!("parse_corpus: cannot read {}", dir.display());
        return;
    };
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            files(&p, out);
        } else {
            out.push(p);
        }
    }
}

/// The stage and whether the file is generic (piglit's) or a course file.
fn kind(path: &Path) -> Option<(Stage, bool)> {
    let name = path.file_name()?.to_str()?;
    match path.extension()?.to_str()? {
        "vert" => Some((Stage::Vertex, true)),
        "frag" => Some((Stage::Fragment, true)),
        "txt" if name.starts_with("vs") => Some((Stage::Vertex, false)),
        "txt" if name.starts_with("fs") => Some((Stage::Fragment, false)),
        _ => None,
    }
}

fn main() {
    let mut paths = Vec::new();
    let mut mesa_fails = std::collections::HashSet::new();
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let dump = match args.iter().position(|a| a == "--dump") {
        Some(k) if k + 1 < args.len() => {
            let out = PathBuf::from(args.remove(k + 1));
            args.remove(k);
            if let Err(e) = std::fs::create_dir_all(&out) {
                eprintln!("parse_corpus: {}: {e}", out.display());
                std::process::exit(1);
            }
            Some(out)
        }
        Some(_) => {
            eprintln!("parse_corpus: --dump needs a folder");
            std::process::exit(2);
        }
        None => None,
    };
    let mut index = String::new();
    for dir in args {
        let verdicts = Path::new(&dir).join("../mesa-verdicts.tsv");
        for line in std::fs::read_to_string(verdicts)
            .unwrap_or_default()
            .lines()
        {
            if let Some((file, "fail")) = line.split_once('\t') {
                mesa_fails.insert(file.to_string());
            }
        }
        files(Path::new(&dir), &mut paths);
    }
    paths.sort();
    let (mut read, mut refused, mut bodies, mut gaps, mut in_failing) = (0, 0, 0, 0, 0);
    let mut time = Duration::ZERO;
    for path in &paths {
        let Some((stage, generic)) = kind(path) else {
            continue;
        };
        let Ok(bytes) = std::fs::read(path) else {
            continue;
        };
        let name = path.file_name().map(|n| n.to_string_lossy().to_string());
        let expect_fail = String::from_utf8_lossy(&bytes).contains("expect_result: fail")
            || name.is_some_and(|n| mesa_fails.contains(&n));
        let src = ShaderSource::new(path.clone(), bytes, stage);
        let start = Instant::now();
        let report = read_syntax(&src, generic);
        time += start.elapsed();
        if let Some(out) = &dump {
            let ext = if stage == Stage::Vertex {
                "vert"
            } else {
                "frag"
            };
            let name = format!("{:05}.{ext}", index.lines().count());
            // The text the tree was read from, for the files that got there.
            let text = std::str::from_utf8(&src.bytes).ok().map(preprocess);
            let mut version = 0;
            if let (Ok(_), Some(Ok(pre))) = (&report, text) {
                version = pre.version;
                if let Err(e) = std::fs::write(out.join(&name), pre.text) {
                    eprintln!("parse_corpus: {}: {e}", out.join(&name).display());
                    std::process::exit(1);
                }
            }
            let kind = if generic { "generic" } else { "course" };
            let verdict = if expect_fail { "fail" } else { "pass" };
            index += &format!("{name}\t{}\t{kind}\t{verdict}\t{version}\n", path.display());
        }
        let Ok(report) = report else {
            refused += 1;
            continue;
        };
        read += 1;
        bodies += report.parsed;
        for (line, expected) in &report.unparsed {
            if expect_fail {
                in_failing += 1;
            } else {
                gaps += 1;
                println!("{}:{line}: expected {expected}", path.display());
            }
        }
    }
    if let Some(out) = &dump {
        if let Err(e) = std::fs::write(out.join("index.tsv"), index) {
            eprintln!("parse_corpus: {}: {e}", out.join("index.tsv").display());
            std::process::exit(1);
        }
    }
    let files = read + refused;
    println!(
        "{files} files ({refused} refused before the tree), {bodies} bodies parsed; \
         unparsed: {gaps} in files expected to compile, {in_failing} in files expected to fail; \
         {:.1} ms in all, {:.1} us per file",
        time.as_secs_f64() * 1e3,
        time.as_secs_f64() * 1e6 / files.max(1) as f64
    );
}
