//! `.shader_test` text -> [`ShaderTest`]: the sections of piglit's format
//! (`[require]`, `[vertex shader]`, `[vertex shader passthrough]`,
//! `[fragment shader]`, `[vertex data]`, `[test]`), each line kept with its
//! line number. A stage may have several sections: GL links them into one
//! program (one has `main`, others define what it calls), so each is kept.
//!
//! In: a file's bytes and its path. Out: the requirements, the shader texts
//! (padded with blank lines so that a compiler's line number is the line of the
//! `.shader_test` file), the vertex data table and the `[test]` commands.
//! Refuses with a [`ParseError`] naming the file and line: non-UTF-8 text, a
//! file over [`MAX_FILE_BYTES`], an unknown section, a malformed requirement,
//! vertex data row or command. Stages this runner does not draw (geometry, tessellation, compute,
//! ARB programs) are kept by name, for a skip.

use std::path::{Path, PathBuf};

use super::commands::{parse_command, Command};
use super::require::{parse_requirement, Requirement};
use super::vertex_data::VertexData;

/// Larger files are refused before they are read as text.
pub const MAX_FILE_BYTES: u64 = crate::limits::MAX_SHADER_TEST_BYTES;

/// A value with the 1-based line of the file it came from.
#[derive(Debug, Clone, PartialEq)]
pub struct Located<T> {
    pub line: usize,
    pub item: T,
}

/// One shader's text, laid out so that its line N is line N of the file.
#[derive(Debug, Clone, PartialEq)]
pub struct ShaderText {
    /// The line of the section header.
    pub header_line: usize,
    /// The header's lines as blank lines, then the section's own lines.
    pub padded: String,
    /// Whether the text has its own `#version`.
    pub has_version: bool,
}

/// The vertex stage of a file.
#[derive(Debug, Clone, PartialEq)]
pub enum VertexShader {
    /// One or more `[vertex shader]` sections, in file order.
    Source(Vec<ShaderText>),
    /// `[vertex shader passthrough]`: `gl_Position = piglit_vertex`.
    Passthrough,
}

/// A parsed `.shader_test` file.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ShaderTest {
    pub path: PathBuf,
    pub requirements: Vec<Located<Requirement>>,
    /// `None`: fixed-function vertex processing.
    pub vertex: Option<VertexShader>,
    /// The `[fragment shader]` sections, in file order; none: fixed-function
    /// fragment processing.
    pub fragment: Vec<ShaderText>,
    /// Sections naming stages or programs this runner does not draw, or a
    /// passthrough vertex shader with another vertex shader.
    pub unsupported: Vec<Located<String>>,
    pub vertex_data: Option<Located<VertexData>>,
    pub commands: Vec<Located<Command>>,
}

/// A file that is not a well-formed `.shader_test`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}:{line}: {message}", path.display())]
pub struct ParseError {
    pub path: PathBuf,
    /// 1-based; 0 for the whole file.
    pub line: usize,
    pub message: String,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Section {
    Require,
    Vertex,
    Passthrough,
    Fragment,
    VertexData,
    Test,
    /// Kept by name for the skip; its lines are not read.
    Unsupported,
}

fn section_of(name: &str) -> Option<Section> {
    Some(match name {
        "require" => Section::Require,
        "vertex shader" => Section::Vertex,
        "vertex shader passthrough" => Section::Passthrough,
        "fragment shader" => Section::Fragment,
        "vertex data" => Section::VertexData,
        "test" => Section::Test,
        "geometry shader"
        | "geometry shader passthrough"
        | "tessellation control shader"
        | "tessellation evaluation shader"
        | "compute shader"
        | "vertex program"
        | "fragment program"
        | "vertex shader spirv"
        | "fragment shader spirv"
        | "vertex shader specialization constants"
        | "fragment shader specialization constants" => Section::Unsupported,
        _ => return None,
    })
}

/// Reads and parses one file.
pub fn read(path: &Path) -> Result<ShaderTest, ParseError> {
    let whole = |message: String| ParseError {
        path: path.to_path_buf(),
        line: 0,
        message,
    };
    let bytes = crate::input::read(path, crate::input::Kind::ShaderTest)
        .map_err(|e| whole(format!("cannot read: {e}")))?;
    parse(path, &bytes)
}

/// Parses a file's bytes.
pub fn parse(path: &Path, bytes: &[u8]) -> Result<ShaderTest, ParseError> {
    let err = |line: usize, message: String| ParseError {
        path: path.to_path_buf(),
        line,
        message,
    };
    let text = std::str::from_utf8(bytes).map_err(|e| {
        let line = 1 + bytes[..e.valid_up_to()]
            .iter()
            .filter(|b| **b == b'\n')
            .count();
        err(line, "not UTF-8 text".into())
    })?;
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut test = ShaderTest {
        path: path.to_path_buf(),
        ..ShaderTest::default()
    };
    let mut current: Option<(Section, usize)> = None;
    let mut body: Vec<&str> = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line_no = i + 1;
        let trimmed = raw.trim();
        let in_shader = matches!(
            current,
            Some((
                Section::Vertex | Section::Fragment | Section::Unsupported,
                _
            ))
        );
        if let Some(name) = trimmed.strip_prefix('[').filter(|t| !t.ends_with(']')) {
            // `[` opens an array only in GLSL; a section's name is never GLSL.
            if !in_shader || section_of(name.trim()).is_some() {
                return Err(err(
                    line_no,
                    format!("`{trimmed}`: a section header without its `]`"),
                ));
            }
        }
        if let Some(name) = trimmed.strip_prefix('[').and_then(|t| t.strip_suffix(']')) {
            if let Some(section) = section_of(name) {
                if let Some((s, start)) = current.take() {
                    finish_section(&mut test, s, start, &body).map_err(|(l, m)| err(l, m))?;
                }
                body.clear();
                if section == Section::Unsupported {
                    push_unsupported(&mut test, line_no, format!("[{name}]"));
                }
                current = Some((section, line_no));
                continue;
            }
            // Inside a shader, `[` starts GLSL (an array) only after code; a
            // bracketed line of words elsewhere is a section this runner lacks.
            if !in_shader {
                return Err(err(line_no, format!("unknown section [{name}]")));
            }
        }
        // Text before the first section is a comment, as shader_runner reads it.
        if current.is_some() {
            body.push(raw);
        }
    }
    if let Some((s, start)) = current {
        finish_section(&mut test, s, start, &body).map_err(|(l, m)| err(l, m))?;
    }
    // A file that would pass or skip without checking anything.
    let nothing = test.vertex.is_none()
        && test.fragment.is_empty()
        && test.unsupported.is_empty()
        && test.commands.is_empty();
    if nothing {
        return Err(err(
            1,
            "nothing to check: no shader section and no [test] commands".into(),
        ));
    }
    Ok(test)
}

fn push_unsupported(test: &mut ShaderTest, line: usize, what: String) {
    test.unsupported.push(Located { line, item: what });
}

/// The lines of one section, after its header at `start`, into `test`.
fn finish_section(
    test: &mut ShaderTest,
    section: Section,
    start: usize,
    body: &[&str],
) -> Result<(), (usize, String)> {
    let lines = uncommented(start, body);
    match section {
        Section::Require => {
            for (n, l) in lines {
                if let Some(r) = parse_requirement(&l).map_err(|m| (n, m))? {
                    test.requirements.push(Located { line: n, item: r });
                }
            }
        }
        Section::Vertex | Section::Passthrough => match (&mut test.vertex, section) {
            (None, Section::Passthrough) => test.vertex = Some(VertexShader::Passthrough),
            (None, _) => test.vertex = Some(VertexShader::Source(vec![shader_text(start, body)])),
            (Some(VertexShader::Source(units)), Section::Vertex) => {
                units.push(shader_text(start, body))
            }
            (Some(_), _) => push_unsupported(
                test,
                start,
                "a passthrough vertex shader with another vertex shader".into(),
            ),
        },
        Section::Fragment => test.fragment.push(shader_text(start, body)),
        Section::VertexData => {
            if test.vertex_data.is_some() {
                return Err((start, "a second [vertex data] section".into()));
            }
            let rows: Vec<(usize, &str)> = lines.iter().map(|(n, l)| (*n, l.as_str())).collect();
            let data = VertexData::parse(&rows)?;
            test.vertex_data = Some(Located {
                line: start,
                item: data,
            });
        }
        Section::Test => {
            for (n, l) in lines {
                if l.is_empty() {
                    continue;
                }
                let command = parse_command(&l).map_err(|m| (n, m))?;
                test.commands.push(Located {
                    line: n,
                    item: command,
                });
            }
        }
        Section::Unsupported => {}
    }
    Ok(())
}

/// The lines of a non-shader section with their numbers, without `#` comments,
/// `/* ... */` comments (which may span lines) and surrounding blanks.
fn uncommented(start: usize, body: &[&str]) -> Vec<(usize, String)> {
    let mut in_block = false;
    let mut out = Vec::with_capacity(body.len());
    for (i, line) in body.iter().enumerate() {
        let mut kept = String::new();
        let mut rest = *line;
        loop {
            if in_block {
                match rest.split_once("*/") {
                    Some((_, after)) => {
                        in_block = false;
                        rest = after;
                    }
                    None => break,
                }
            } else {
                match rest.split_once("/*") {
                    Some((before, after)) => {
                        kept.push_str(before);
                        kept.push(' ');
                        in_block = true;
                        rest = after;
                    }
                    None => {
                        kept.push_str(rest);
                        break;
                    }
                }
            }
        }
        let kept = kept
            .split_once('#')
            .map_or(kept.as_str(), |(l, _)| l)
            .trim();
        out.push((start + 1 + i, kept.to_string()));
    }
    out
}

fn shader_text(header_line: usize, body: &[&str]) -> ShaderText {
    let mut padded = "\n".repeat(header_line);
    for l in body {
        padded.push_str(l);
        padded.push('\n');
    }
    let has_version = body.iter().any(|l| l.trim_start().starts_with("#version"));
    ShaderText {
        header_line,
        padded,
        has_version,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse_str(text: &str) -> Result<ShaderTest, ParseError> {
        parse(Path::new("t.shader_test"), text.as_bytes())
    }

    #[test]
    fn shader_lines_keep_the_line_numbers_of_the_file() {
        let t = parse_str(
            "[require]\nGLSL >= 1.30\n\n[fragment shader]\nvoid main()\n{ bad; }\n[test]\nclear\n",
        )
        .unwrap();
        let fs = &t.fragment[0];
        assert_eq!(fs.header_line, 4);
        assert_eq!(fs.padded.lines().nth(5), Some("{ bad; }"));
        assert!(!fs.has_version);
        assert_eq!(t.commands.len(), 1);
        assert_eq!(t.commands[0].line, 8);
    }

    #[test]
    fn a_bad_file_names_its_line() {
        let e = parse_str("[require]\nGLSL >= 1.10\n[frobnicate]\n").unwrap_err();
        assert_eq!(e.line, 3);
        assert!(
            e.to_string()
                .starts_with("t.shader_test:3: unknown section [frobnicate]"),
            "{e}"
        );
        // Text before the first section is a comment, as shader_runner reads it.
        assert_eq!(
            parse_str("/* about this test */\n[test]\nclear\n")
                .unwrap()
                .commands
                .len(),
            1
        );
        let e = parse(Path::new("t"), b"[test]\n\xff\xfe\n").unwrap_err();
        assert_eq!((e.line, e.message.as_str()), (2, "not UTF-8 text"));
        let e = parse_str("[test]\nprobe rgba 1\n").unwrap_err();
        assert_eq!(e.line, 2);
    }

    #[test]
    fn stages_the_runner_lacks_are_kept_for_a_skip() {
        let t = parse_str(
            "[require]\n[geometry shader]\nvoid main() {}\n[vertex shader passthrough]\n[vertex shader]\n",
        )
        .unwrap();
        let what: Vec<_> = t.unsupported.iter().map(|u| u.item.as_str()).collect();
        assert_eq!(
            what,
            [
                "[geometry shader]",
                "a passthrough vertex shader with another vertex shader"
            ]
        );
    }

    #[test]
    fn a_stage_keeps_each_of_its_sections() {
        let t =
            parse_str("[fragment shader]\nvoid f();\n[fragment shader]\nvoid f() {}\n").unwrap();
        assert_eq!(t.fragment.len(), 2);
        assert_eq!(t.fragment[1].header_line, 3);
        assert!(t.unsupported.is_empty());
    }

    #[test]
    fn comments_in_require_and_test_are_skipped() {
        let t = parse_str(
            "[require]\n/* a comment\n * GL_ARB_foo\n */\nGLSL >= 1.10 # why\n[test]\nclear /* now */\n",
        )
        .unwrap();
        assert_eq!(t.requirements.len(), 1);
        assert_eq!(t.requirements[0].line, 5);
        assert_eq!(t.commands[0].item, Command::Clear);
    }

    #[test]
    fn a_bracketed_line_inside_a_shader_is_glsl() {
        let t = parse_str("[fragment shader]\nfloat a[2];\n[foo]\n").unwrap();
        assert!(t.fragment[0].padded.contains("[foo]"));
    }
}
