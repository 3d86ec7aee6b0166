//! The sections of one stage -> one shader text, as GL links several
//! compilation units of a stage into one program.
//!
//! In: a stage's [`ShaderText`]s in file order and the `#version` a unit
//! without one gets. Out: one text whose line N is line N of the
//! `.shader_test` file (each unit's lines stay where the file has them, the
//! lines between them blank), so every diagnostic names the section and line
//! it is about. The highest `#version` of the units goes on line 1 (each
//! unit's own directive is blanked in place); a global declaration that a
//! later unit repeats word for word (`uniform int i;` in two units) is
//! blanked there, as GL merges the two into one variable; a function
//! prototype may be repeated, and a body in one unit serves the calls of the
//! others. Refuses with a [`LinkError::Gl`], as GL's linker does:
//! `gl_FragCoord` redeclared with different layout qualifiers in two units,
//! or used by a unit that does not redeclare it while another does; with a
//! [`LinkError::Unsupported`] what one text cannot say: a unit calling a
//! function it does not declare while another unit defines one of that name
//! (the caller means the built-in the other unit overrides). What the compiler
//! rejects in the joined text (a function called but defined nowhere, two
//! bodies of one function, two `main`s) fails there, on its own line.

use std::collections::{BTreeSet, HashSet};
use std::ops::Range;

use crate::compiler::adapt::lex::{tokenize, Token, TokenKind};

use super::parse::ShaderText;

/// Why a stage's units give no text.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LinkError {
    /// A program GL's linker refuses.
    #[error("link error: {0}")]
    Gl(String),
    /// Units joined into one text would not mean what they mean apart.
    #[error("{0}")]
    Unsupported(String),
}

/// A `#version` directive line: its number and the rest (`core`).
pub(super) fn version_directive(line: &str) -> Option<(u32, String)> {
    let rest = line.trim().strip_prefix("#version")?;
    let mut words = rest.split_whitespace();
    let number = words.next()?.parse::<u32>().ok()?;
    let profile: Vec<&str> = words.collect();
    Some((number, profile.join(" ")))
}

/// One stage's text from its units; `version` for units without `#version`.
pub fn link_stage(units: &[ShaderText], version: u32) -> Result<String, LinkError> {
    let total = units
        .iter()
        .map(|u| u.padded.lines().count())
        .max()
        .unwrap_or(0)
        .max(1);
    let mut lines = vec![String::new(); total];
    let mut chosen: Option<(u32, String)> = None;
    for u in units {
        let mut own = None;
        for (i, line) in u.padded.lines().enumerate().skip(u.header_line) {
            match version_directive(line) {
                Some(v) if own.is_none() => own = Some(v),
                _ => lines[i] = line.to_string(),
            }
        }
        let v = own.unwrap_or((version, String::new()));
        if chosen.as_ref().is_none_or(|c| v.0 > c.0) {
            chosen = Some(v);
        }
    }
    let (number, profile) = chosen.unwrap_or((version, String::new()));
    lines[0] = match profile.as_str() {
        "" => format!("#version {number}"),
        p => format!("#version {number} {p}"),
    };
    let mut text = lines.join("\n");
    text.push('\n');
    if units.len() > 1 {
        let owner: Vec<Range<usize>> = units
            .iter()
            .map(|u| u.header_line..u.padded.lines().count() + 1)
            .collect();
        merge_globals(&mut text, &owner)?;
    }
    Ok(text)
}

/// A global statement: its tokens' span, its unit, its words.
struct Global {
    span: Range<usize>,
    unit: usize,
    words: Vec<String>,
}

impl Global {
    fn is_prototype(&self) -> bool {
        let Some(open) = self.words.iter().position(|w| w == "(") else {
            return false;
        };
        open > 0 && self.words[open - 1] != "layout" && !self.words[..open].iter().any(|w| w == "=")
    }

    fn redeclares_frag_coord(&self) -> bool {
        self.words.iter().any(|w| w == "gl_FragCoord") && !self.is_prototype()
    }

    /// The layout qualifiers of a `gl_FragCoord` redeclaration.
    fn layout_ids(&self) -> BTreeSet<String> {
        let mut ids = BTreeSet::new();
        let mut inside = false;
        for (i, w) in self.words.iter().enumerate() {
            match w.as_str() {
                "(" if i > 0 && self.words[i - 1] == "layout" => inside = true,
                ")" => inside = false,
                "," => {}
                _ if inside => {
                    ids.insert(w.clone());
                }
                _ => {}
            }
        }
        ids
    }
}

/// What the global scan finds besides the declarations.
#[derive(Default)]
struct Uses {
    /// Units that use `gl_FragCoord` in a function body.
    frag_coord: HashSet<usize>,
    /// (unit, name) of each function a unit defines or declares.
    functions: HashSet<(usize, String)>,
    /// (unit, name, line) of each call in a function body.
    calls: Vec<(usize, String, usize)>,
}

/// The name before the first `(` of a statement's tokens.
fn function_name(toks: &[Token], text: &str) -> Option<String> {
    let open = toks.iter().position(|t| &text[t.span.clone()] == "(")?;
    let before = toks.get(open.checked_sub(1)?)?;
    (before.kind == TokenKind::Ident).then(|| text[before.span.clone()].to_string())
}

/// The global statements (declarations; a function definition's header with
/// its body skipped) of `text`, and what the function bodies use.
fn globals(text: &str, owner: &[Range<usize>]) -> (Vec<Global>, Uses) {
    let toks: Vec<Token> = tokenize(text)
        .into_iter()
        .filter(|t| !t.is_trivia())
        .collect();
    let line_of = |at: usize| text[..at].matches('\n').count() + 1;
    let unit_of = |at: usize| {
        let line = line_of(at);
        owner.iter().position(|r| r.contains(&line)).unwrap_or(0)
    };
    let word = |t: &Token| text[t.span.clone()].to_string();
    let mut out = Vec::new();
    let mut uses = Uses::default();
    let mut depth = 0usize;
    // Braces of a struct or block declaration, inside its statement.
    let mut inner = 0usize;
    let mut start: Option<usize> = None;
    for (i, t) in toks.iter().enumerate() {
        let w = &text[t.span.clone()];
        if depth > 0 {
            match w {
                "{" => depth += 1,
                "}" => depth -= 1,
                "gl_FragCoord" if t.kind == TokenKind::Ident => {
                    uses.frag_coord.insert(unit_of(t.span.start));
                }
                _ if t.kind == TokenKind::Ident
                    && toks
                        .get(i + 1)
                        .is_some_and(|n| &text[n.span.clone()] == "(") =>
                {
                    let at = t.span.start;
                    uses.calls.push((unit_of(at), w.to_string(), line_of(at)));
                }
                _ => {}
            }
            continue;
        }
        let first = *start.get_or_insert(i);
        match w {
            "{" if i > 0 && text[toks[i - 1].span.clone()] == *")" => {
                // A function body: its header is no declaration to merge.
                if let Some(name) = function_name(&toks[first..i], text) {
                    uses.functions
                        .insert((unit_of(toks[first].span.start), name));
                }
                depth = 1;
                start = None;
            }
            "{" => inner += 1,
            "}" => inner = inner.saturating_sub(1),
            ";" if inner == 0 => {
                let span = toks[first].span.start..t.span.end;
                out.push(Global {
                    span,
                    unit: unit_of(toks[first].span.start),
                    words: toks[first..=i].iter().map(word).collect(),
                });
                start = None;
            }
            _ => {}
        }
    }
    (out, uses)
}

/// Blanks what later units repeat and applies GL's `gl_FragCoord` rules.
fn merge_globals(text: &mut String, owner: &[Range<usize>]) -> Result<(), LinkError> {
    let (globals, mut uses) = globals(text, owner);
    for g in globals.iter().filter(|g| g.is_prototype()) {
        let open = g.words.iter().position(|w| w == "(").unwrap_or(0);
        if let Some(name) = open.checked_sub(1).map(|n| g.words[n].clone()) {
            uses.functions.insert((g.unit, name));
        }
    }
    for (unit, name, line) in &uses.calls {
        let declared_here = uses.functions.contains(&(*unit, name.clone()));
        let elsewhere = uses.functions.iter().any(|(u, n)| u != unit && n == name);
        if !declared_here && elsewhere {
            return Err(LinkError::Unsupported(format!(
                "line {line}: `{name}` is called where it is not declared, and another section \
                 of the stage defines a function of that name: one shader text cannot keep \
                 the two apart"
            )));
        }
    }
    let redeclared: Vec<&Global> = globals
        .iter()
        .filter(|g| g.redeclares_frag_coord())
        .collect();
    if let Some(first) = redeclared.first() {
        if redeclared
            .iter()
            .any(|g| g.layout_ids() != first.layout_ids())
        {
            return Err(LinkError::Gl(
                "gl_FragCoord is redeclared with different layout qualifiers in two fragment \
                 shaders"
                    .into(),
            ));
        }
        let redeclaring: HashSet<usize> = redeclared.iter().map(|g| g.unit).collect();
        if let Some(u) = uses.frag_coord.iter().find(|u| !redeclaring.contains(u)) {
            return Err(LinkError::Gl(format!(
                "the fragment shader at line {} uses gl_FragCoord without redeclaring it, and \
                 another redeclares it",
                owner[*u].start
            )));
        }
    }
    let mut seen: HashSet<Vec<String>> = HashSet::new();
    let mut kept_frag_coord = false;
    let mut blank = Vec::new();
    for g in &globals {
        if g.is_prototype() {
            continue;
        }
        let repeated = if g.redeclares_frag_coord() {
            std::mem::replace(&mut kept_frag_coord, true)
        } else {
            seen.iter().any(|s| *s == g.words) && !first_in_unit(&globals, g)
        };
        if repeated {
            blank.push(g.span.clone());
        }
        seen.insert(g.words.clone());
    }
    for span in blank {
        let spaces: String = text[span.clone()]
            .chars()
            .map(|c| if c == '\n' { '\n' } else { ' ' })
            .collect();
        text.replace_range(span, &spaces);
    }
    Ok(())
}

/// Whether every earlier statement with `g`'s words is in `g`'s own unit (a
/// repeat inside one unit is the compiler's to judge).
fn first_in_unit(globals: &[Global], g: &Global) -> bool {
    globals
        .iter()
        .take_while(|o| o.span.start < g.span.start)
        .filter(|o| o.words == g.words)
        .all(|o| o.unit == g.unit)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit(header_line: usize, body: &str) -> ShaderText {
        ShaderText {
            header_line,
            padded: format!("{}{body}", "\n".repeat(header_line)),
            has_version: body.contains("#version"),
        }
    }

    #[test]
    fn one_unit_gets_its_version_on_line_one() {
        let t = link_stage(&[unit(3, "void main() {}\n")], 120).unwrap();
        assert_eq!(t.lines().next(), Some("#version 120"));
        assert_eq!(t.lines().nth(3), Some("void main() {}"));
        let own = link_stage(
            &[unit(2, "// hi\n#version 150 core\nvoid main() {}\n")],
            110,
        );
        let own = own.unwrap();
        assert_eq!(own.lines().next(), Some("#version 150 core"));
        assert_eq!(own.lines().nth(3), Some(""));
        assert_eq!(own.lines().nth(4), Some("void main() {}"));
    }

    #[test]
    fn units_keep_their_lines_and_shared_globals_are_merged() {
        let a = unit(2, "uniform int i;\nvoid f();\nvoid main() { f(); }\n");
        let b = unit(6, "uniform int i;\nvoid f() { int k = i; }\n");
        let t = link_stage(&[a, b], 110).unwrap();
        let lines: Vec<&str> = t.lines().collect();
        assert_eq!(lines[2], "uniform int i;");
        assert_eq!(lines[6].trim(), "", "the repeat is blanked: {t}");
        assert_eq!(lines[7], "void f() { int k = i; }");
        assert_eq!(lines[5], "", "the header line between the units");
    }

    #[test]
    fn frag_coord_redeclarations_follow_gl() {
        let decl = |q: &str| format!("layout({q}) in vec4 gl_FragCoord;\n");
        let main = "void f();\nvoid main() { gl_FragColor = gl_FragCoord; f(); }\n";
        let user = "void f() { gl_FragColor.a = gl_FragCoord.z; }\n";
        let both = |q1: &str, q2: &str| {
            link_stage(
                &[
                    unit(1, &format!("{}{main}", decl(q1))),
                    unit(5, &format!("{}{user}", decl(q2))),
                ],
                150,
            )
        };
        let same = both(
            "origin_upper_left, pixel_center_integer",
            "pixel_center_integer, origin_upper_left",
        );
        let same = same.unwrap();
        assert_eq!(same.matches("in vec4 gl_FragCoord").count(), 1, "{same}");
        assert!(both("origin_upper_left", "pixel_center_integer").is_err());
        let missing = link_stage(
            &[
                unit(1, &format!("{}{main}", decl("origin_upper_left"))),
                unit(5, user),
            ],
            150,
        );
        assert!(missing.unwrap_err().to_string().contains("line 5"));
    }

    #[test]
    fn a_call_meaning_a_built_in_another_unit_overrides_is_refused() {
        let a = unit(1, "float myfunc(float);\nfloat abs(float f) { return f; }\nvoid main() { myfunc(abs(1.0)); }\n");
        let b = unit(5, "float myfunc(float f) { return abs(f); }\n");
        let e = link_stage(&[a, b], 110).unwrap_err();
        assert!(matches!(e, LinkError::Unsupported(_)), "{e}");
        assert!(e.to_string().starts_with("line 6: `abs`"), "{e}");
    }
}
