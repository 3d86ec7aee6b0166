//! The Debian packages shadelab needs, from `tools/packages.txt` built into the
//! binary: the one list that `tools/setup` installs and `shadelab setup`
//! prints, so a course's CI or a TA's machine can install them without
//! shadelab's source tree.
//!
//! In: the file's lines, `NAME USE  # why`. Out: [`Package`]s, and the apt-get
//! line for those a machine needs to build and run shadelab.

/// What a package is needed for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Use {
    /// Building shadelab (`cargo install`).
    Build,
    /// Checking, rendering and measuring.
    Run,
    /// The viewer's window.
    Viewer,
    /// shadelab's own test suite.
    Test,
    /// `tools/bench-render`.
    Bench,
    /// `tools/conformance` and the piglit sample test (`tools/setup --conformance`).
    Conformance,
}

impl Use {
    fn parse(word: &str) -> Option<Use> {
        Some(match word {
            "build" => Use::Build,
            "run" => Use::Run,
            "viewer" => Use::Viewer,
            "test" => Use::Test,
            "bench" => Use::Bench,
            "conformance" => Use::Conformance,
            _ => return None,
        })
    }
}

/// One line of the list.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Package {
    pub name: &'static str,
    pub used_for: Use,
    /// The line's comment; empty when it has none.
    pub why: &'static str,
}

/// Reads the list: a line is `NAME USE`, then an optional `# comment`; blank
/// and comment-only lines are skipped. The error names the line.
pub fn parse(text: &'static str) -> Result<Vec<Package>, String> {
    let mut packages = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let (fields, why) = line.split_once('#').unwrap_or((line, ""));
        let words: Vec<&'static str> = fields.split_whitespace().collect();
        match words.as_slice() {
            [] => continue,
            [name, used_for] => packages.push(Package {
                name,
                used_for: Use::parse(used_for).ok_or_else(|| {
                    format!(
                        "line {}: `{used_for}` is not build, run, viewer, test, bench or conformance",
                        i + 1
                    )
                })?,
                why: why.trim(),
            }),
            _ => return Err(format!("line {}: expected `NAME USE  # why`", i + 1)),
        }
    }
    Ok(packages)
}

/// Every package of `tools/packages.txt`.
pub fn all() -> Vec<Package> {
    // The built-in file is checked by this module's tests; a line that does
    // not parse cannot reach a release.
    parse(crate::bundled::PACKAGES).expect("tools/packages.txt parses (see the tests)")
}

/// What a machine needs to build shadelab and to check, render and grade with
/// it: the `build` and `run` lines.
pub fn to_build_and_run() -> Vec<Package> {
    all()
        .into_iter()
        .filter(|p| matches!(p.used_for, Use::Build | Use::Run))
        .collect()
}

/// The libraries the viewer's window opens (winit on X11).
pub fn for_the_viewer() -> Vec<Package> {
    all()
        .into_iter()
        .filter(|p| p.used_for == Use::Viewer)
        .collect()
}

/// The apt-get command that installs `packages`, as a script or a CI step runs it.
pub fn apt_line(packages: &[Package]) -> String {
    let names: Vec<&str> = packages.iter().map(|p| p.name).collect();
    format!(
        "apt-get install -y --no-install-recommends {}",
        names.join(" ")
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_built_in_list_parses_and_builds_with_glslang() {
        let all = parse(crate::bundled::PACKAGES).unwrap();
        assert!(all.len() > 10);
        let needed = to_build_and_run();
        let names: Vec<&str> = needed.iter().map(|p| p.name).collect();
        for name in [
            "glslang-dev",
            "glslang-tools",
            "mesa-vulkan-drivers",
            "libvulkan1",
        ] {
            assert!(names.contains(&name), "{names:?}");
        }
        assert!(!names.contains(&"xdotool"), "{names:?}");
        assert!(apt_line(&needed).starts_with(
            "apt-get install -y --no-install-recommends build-essential glslang-dev "
        ));
    }

    #[test]
    fn a_malformed_line_is_named() {
        assert!(parse("a build\n\nb sometimes\n")
            .unwrap_err()
            .starts_with("line 3:"));
        assert!(parse("a b c\n").unwrap_err().starts_with("line 1:"));
        let one = parse("# only a comment\nx run # why\n").unwrap();
        assert_eq!(one[0].why, "why");
    }
}
