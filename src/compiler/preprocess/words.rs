//! Words that later GLSL versions reserve and an older file may use as names.
//!
//! The adapted text is GLSL 4.40, where `smooth`, `flat`, `layout`, ... are
//! keywords; a GLSL 1.10 or 1.20 file may name a uniform `smooth`. Such a
//! name is spelled `smooth_` (or another name the file does not use) in the
//! preprocessed text, and compiler messages put the student's spelling back.

/// (word, the first version that reserves it).
const LATER_KEYWORDS: [(&str, u32); 11] = [
    ("centroid", 120),
    ("invariant", 120),
    ("smooth", 130),
    ("flat", 130),
    ("noperspective", 130),
    ("uint", 130),
    ("uvec2", 130),
    ("uvec3", 130),
    ("uvec4", 130),
    ("case", 130),
    // A keyword from 1.30 on, and before that with an extension that brings
    // it (`GL_ARB_explicit_attrib_location`): `layout (` stays a qualifier.
    ("layout", 130),
];

/// Whether `word` is a name, not a keyword, in `version` but a keyword in 4.40.
pub fn is_free_in(word: &str, version: u32) -> bool {
    LATER_KEYWORDS
        .iter()
        .any(|&(w, since)| w == word && version < since)
}

/// A name for `word` that no token of the file spells.
pub fn fresh(word: &str, taken: &dyn Fn(&str) -> bool) -> String {
    let mut name = format!("{word}_");
    let mut k = 1;
    while taken(&name) {
        name = format!("{word}_{k}");
        k += 1;
    }
    name
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn words_are_free_only_before_the_version_that_reserves_them() {
        assert!(is_free_in("smooth", 110));
        assert!(is_free_in("smooth", 120));
        assert!(!is_free_in("smooth", 130));
        assert!(is_free_in("layout", 120));
        assert!(!is_free_in("layout", 130));
        assert!(!is_free_in("centroid", 120));
        assert!(!is_free_in("float", 110));
    }

    #[test]
    fn a_fresh_name_avoids_the_files_own() {
        assert_eq!(fresh("flat", &|n| n == "flat_"), "flat_1");
    }
}
