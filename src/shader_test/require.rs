//! `[require]` lines -> [`Requirement`]s, and what this runner makes of them:
//! the GLSL version a shader without `#version` gets, the framebuffer size, or
//! the reason the file is skipped.
//!
//! In: one line of `[require]` ([`parse_requirement`]), then all of them
//! ([`check`]). Out: a [`Setup`] or a skip reason. Supported: GLSL 1.10 to
//! 1.50 (as the adapter's free-interface mode takes them), GL up to 3.2 core
//! or compatibility, the limits in [`LIMITS`], `SIZE W H` up to [`MAX_SIZE`]. Anything else (GLSL ES,
//! an extension, an unknown limit) is a skip naming it, never a failure.
//! Refuses as malformed: a version or number that does not parse, an absurd
//! `SIZE`.

/// The largest `SIZE` side accepted.
pub const MAX_SIZE: u32 = 4096;

/// piglit's default window, which `shader_runner -fbo` draws into.
pub const DEFAULT_SIZE: (u32, u32) = (250, 250);

/// The highest GLSL version this runner compiles (`#version 150`).
pub const MAX_GLSL: u32 = 150;
/// The GL version that goes with it.
pub const MAX_GL: u32 = 32;

/// Limits a file may ask for, with the value this runner offers: lavapipe's
/// Vulkan limits where GL's name one (`maxVertexOutputComponents` and
/// `maxFragmentInputComponents` 128, `maxVertexInputAttributes` 32), and for
/// uniforms what llvmpipe's GL reports (4096 components), which the 64 KiB
/// uniform block holds.
pub const LIMITS: &[(&str, f64)] = &[
    ("GL_MAX_VERTEX_OUTPUT_COMPONENTS", 128.0),
    ("GL_MAX_FRAGMENT_INPUT_COMPONENTS", 128.0),
    ("GL_MAX_VARYING_COMPONENTS", 128.0),
    ("GL_MAX_VARYING_FLOATS", 128.0),
    ("GL_MAX_VERTEX_UNIFORM_COMPONENTS", 4096.0),
    ("GL_MAX_FRAGMENT_UNIFORM_COMPONENTS", 4096.0),
    ("GL_MAX_VERTEX_ATTRIBS", 16.0),
];

/// Extensions a file may require, each for what it gives that this runner
/// does: `glProvokingVertex` (the `provoking vertex` command; devices without
/// VK_EXT_provoking_vertex draw every flat value from the first vertex),
/// `layout(location = N)` on 1.30 and 1.40 inputs and outputs, and the red
/// depth texture mode of GL_ARB_texture_rg (its R and RG formats are not in
/// any `texture` command this runner takes).
pub const EXTENSIONS: &[&str] = &[
    "GL_EXT_provoking_vertex",
    "GL_ARB_explicit_attrib_location",
    "GL_ARB_texture_rg",
];

/// How a version or limit is compared.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Cmp {
    Ge,
    Gt,
    Le,
    Lt,
    Eq,
    Ne,
}

impl Cmp {
    fn parse(s: &str) -> Option<Cmp> {
        Some(match s {
            ">=" => Cmp::Ge,
            ">" => Cmp::Gt,
            "<=" => Cmp::Le,
            "<" => Cmp::Lt,
            "=" | "==" => Cmp::Eq,
            "!=" => Cmp::Ne,
            _ => return None,
        })
    }

    fn holds(self, have: f64, want: f64) -> bool {
        match self {
            Cmp::Ge => have >= want,
            Cmp::Gt => have > want,
            Cmp::Le => have <= want,
            Cmp::Lt => have < want,
            Cmp::Eq => have == want,
            Cmp::Ne => have != want,
        }
    }
}

/// One line of `[require]`.
#[derive(Debug, Clone, PartialEq)]
pub enum Requirement {
    /// `GLSL >= 1.30`: the version as 130.
    Glsl { cmp: Cmp, version: u32 },
    /// `GL >= 3.1`, `GL COMPAT >= 3.0`, `GL CORE >= 3.2`: the version as 31.
    Gl { cmp: Cmp, version: u32 },
    /// `GL_ARB_foo` or `!GL_ARB_foo`.
    Extension { name: String, absent: bool },
    /// `GL_MAX_FOO >= N`.
    Limit { name: String, cmp: Cmp, value: f64 },
    /// `SIZE W H`.
    Size(u32, u32),
    /// What this runner cannot give (`GLSL ES >= 3.00`, `SSO ENABLED`).
    Unsupported(String),
    /// Lines with no effect here (`fbsize`).
    Ignored,
}

/// `1.30` -> 130, `3.2` -> 32 (digits after the point kept as written).
fn version(text: &str, digits: usize) -> Option<u32> {
    let (major, minor) = text.split_once('.')?;
    let major: u32 = major.parse().ok()?;
    let minor = format!("{minor:0<digits$}");
    if minor.len() != digits || !minor.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    Some(major * 10u32.pow(digits as u32) + minor.parse::<u32>().ok()?)
}

/// One line (comment already stripped); `Ok(None)` for a blank line.
pub fn parse_requirement(line: &str) -> Result<Option<Requirement>, String> {
    let words: Vec<&str> = line.split_whitespace().collect();
    let bad = || format!("malformed requirement `{line}`");
    let r = match words.as_slice() {
        [] => return Ok(None),
        ["GLSL", "ES", ..] | ["GL", "ES", ..] => Requirement::Unsupported(line.to_string()),
        ["GLSL", op, v] => Requirement::Glsl {
            cmp: Cmp::parse(op).ok_or_else(bad)?,
            version: version(v, 2).ok_or_else(bad)?,
        },
        ["GL", op, v] | ["GL", "COMPAT" | "CORE", op, v] => Requirement::Gl {
            cmp: Cmp::parse(op).ok_or_else(bad)?,
            version: version(v, 1).ok_or_else(bad)?,
        },
        ["SIZE", w, h] => {
            let side = |s: &str| s.parse::<u32>().ok().filter(|n| (1..=MAX_SIZE).contains(n));
            match (side(w), side(h)) {
                (Some(w), Some(h)) => Requirement::Size(w, h),
                _ => return Err(format!("`{line}`: each side must be 1..={MAX_SIZE} pixels")),
            }
        }
        // A memory limit on the process is what such a file tests (a
        // compiler that must not blow up); shader-test sets none, so passing
        // it would claim what was not checked.
        ["rlimit", ..] => Requirement::Unsupported(line.trim().to_string()),
        ["fbsize", ..] => Requirement::Ignored,
        [name, op, value] if name.starts_with("GL_") => Requirement::Limit {
            name: name.to_string(),
            cmp: Cmp::parse(op).ok_or_else(bad)?,
            value: value.parse().map_err(|_| bad())?,
        },
        [name] if name.starts_with("GL_") || name.starts_with("!GL_") => Requirement::Extension {
            name: name.trim_start_matches('!').to_string(),
            absent: name.starts_with('!'),
        },
        _ => Requirement::Unsupported(line.to_string()),
    };
    Ok(Some(r))
}

/// What the requirements leave this runner to do.
#[derive(Debug, Clone, PartialEq)]
pub struct Setup {
    /// The `#version` a shader without one gets (the lowest the file allows).
    pub glsl_version: u32,
    pub size: (u32, u32),
}

/// The setup, or why the file is skipped.
pub fn check(requirements: &[Requirement]) -> Result<Setup, String> {
    let mut setup = Setup {
        glsl_version: 110,
        size: DEFAULT_SIZE,
    };
    for r in requirements {
        match r {
            Requirement::Glsl { cmp, version } => {
                if !cmp.holds(MAX_GLSL as f64, *version as f64) {
                    return Err(format!(
                        "requires GLSL {} {}; shader-test runs GLSL 1.10 to 1.50",
                        cmp_text(*cmp),
                        dotted(*version, 100)
                    ));
                }
                if matches!(cmp, Cmp::Ge | Cmp::Eq | Cmp::Gt) {
                    setup.glsl_version = setup.glsl_version.max(*version);
                }
            }
            Requirement::Gl { cmp, version } => {
                if !cmp.holds(MAX_GL as f64, *version as f64) {
                    return Err(format!(
                        "requires GL {} {}; shader-test offers GL 3.2",
                        cmp_text(*cmp),
                        dotted(*version, 10)
                    ));
                }
            }
            Requirement::Extension { name, absent } => {
                let offered = EXTENSIONS.contains(&name.as_str());
                if !absent && !offered {
                    return Err(format!("requires {name}, which shader-test does not offer"));
                }
                if *absent && offered {
                    return Err(format!(
                        "requires {name} to be missing; shader-test offers it"
                    ));
                }
            }
            Requirement::Limit { name, cmp, value } => {
                let have = LIMITS.iter().find(|(n, _)| n == name).map(|(_, v)| *v);
                match have {
                    Some(have) if cmp.holds(have, *value) => {}
                    Some(have) => {
                        return Err(format!(
                            "requires {name} {} {value}; shader-test guarantees {have}",
                            cmp_text(*cmp)
                        ))
                    }
                    None => {
                        return Err(format!(
                            "requires {name}, a limit shader-test does not know"
                        ))
                    }
                }
            }
            Requirement::Size(w, h) => setup.size = (*w, *h),
            Requirement::Unsupported(what) => {
                return Err(format!(
                    "requires `{what}`, which shader-test does not offer"
                ))
            }
            Requirement::Ignored => {}
        }
    }
    Ok(setup)
}

fn cmp_text(c: Cmp) -> &'static str {
    match c {
        Cmp::Ge => ">=",
        Cmp::Gt => ">",
        Cmp::Le => "<=",
        Cmp::Lt => "<",
        Cmp::Eq => "=",
        Cmp::Ne => "!=",
    }
}

fn dotted(v: u32, scale: u32) -> String {
    let digits = if scale == 100 { 2 } else { 1 };
    format!("{}.{:0digits$}", v / scale, v % scale)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn reqs(lines: &[&str]) -> Vec<Requirement> {
        lines
            .iter()
            .filter_map(|l| parse_requirement(l).unwrap())
            .collect()
    }

    #[test]
    fn glsl_versions_set_the_default_version_and_newer_ones_skip() {
        let s = check(&reqs(&["GLSL >= 1.30", "GL >= 3.0"])).unwrap();
        assert_eq!((s.glsl_version, s.size), (130, (250, 250)));
        assert_eq!(check(&reqs(&[])).unwrap().glsl_version, 110);
        let skip = check(&reqs(&["GLSL >= 4.00"])).unwrap_err();
        assert!(skip.contains("GLSL >= 4.00"), "{skip}");
        assert!(check(&reqs(&["GL >= 3.3"])).is_err());
        assert!(check(&reqs(&["GLSL ES >= 3.00"])).is_err());
    }

    #[test]
    fn extensions_and_unknown_limits_skip_and_known_limits_pass() {
        let skip = check(&reqs(&["GL_ARB_texture_float"])).unwrap_err();
        assert!(skip.contains("GL_ARB_texture_float"), "{skip}");
        assert!(check(&reqs(&["!GL_ARB_texture_float"])).is_ok());
        assert!(check(&reqs(&["GL_EXT_provoking_vertex"])).is_ok());
        assert!(check(&reqs(&["!GL_EXT_provoking_vertex"])).is_err());
        let skip = check(&reqs(&["rlimit 268435456"])).unwrap_err();
        assert!(skip.contains("rlimit 268435456"), "{skip}");
        assert!(check(&reqs(&["GL_MAX_VERTEX_OUTPUT_COMPONENTS >= 64"])).is_ok());
        assert!(check(&reqs(&["GL_MAX_VERTEX_OUTPUT_COMPONENTS >= 256"])).is_err());
        assert!(check(&reqs(&["GL_MAX_TEXTURE_SIZE >= 1"])).is_err());
        assert_eq!(check(&reqs(&["SIZE 20 10"])).unwrap().size, (20, 10));
    }

    #[test]
    fn malformed_lines_are_errors() {
        assert!(parse_requirement("GLSL >= one").is_err());
        assert!(parse_requirement("GLSL => 1.10").is_err());
        assert!(parse_requirement("SIZE 0 10").is_err());
        assert!(parse_requirement("SIZE 100000 10").is_err());
        assert_eq!(parse_requirement("  ").unwrap(), None);
    }
}
