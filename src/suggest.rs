//! "Did you mean ...?": the one rule every command uses to suggest the closest
//! known name (a shader pair, a scene, a user parameter, a built-in model) for
//! one that matches nothing.

/// The candidate closest to `wanted`, compared without case (so a name typed
/// in the wrong case suggests its right spelling), when it is close
/// enough to be what was meant: a Jaro-Winkler similarity of at least 0.8 (a
/// shared start, a letter or two off) or at most two edits on a name longer
/// than that (`ambiant` for `ambient`, `buny` for `bunny`).
pub fn closest<'a, I>(wanted: &str, candidates: I) -> Option<&'a str>
where
    I: IntoIterator<Item = &'a str>,
{
    let wanted = wanted.to_lowercase();
    candidates
        .into_iter()
        .filter_map(|c| {
            let lower = c.to_lowercase();
            let similarity = strsim::jaro_winkler(&wanted, &lower);
            let edits = strsim::levenshtein(&wanted, &lower);
            (similarity >= 0.8 || (edits <= 2 && edits < lower.len())).then_some((
                edits,
                std::cmp::Reverse(ordered(similarity)),
                c,
            ))
        })
        .min()
        .map(|(_, _, c)| c)
}

/// A similarity in [0, 1] as an integer that sorts like it.
fn ordered(similarity: f64) -> u64 {
    (similarity * 1e9) as u64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn close_names_are_suggested_and_far_ones_are_not() {
        let names = ["Phong_a", "Phong_b", "BlinnPhong", "Toon"];
        assert_eq!(closest("phong_c", names), Some("Phong_a"));
        assert_eq!(closest("PHONG_B ", names), Some("Phong_b"));
        assert_eq!(closest("blinphong", names), Some("BlinnPhong"));
        assert_eq!(closest("cooktorrance", names), None);
        assert_eq!(closest("ambiant", ["ambient", "diffuse"]), Some("ambient"));
        assert_eq!(closest("buny", ["bunny", "teapot", "cube"]), Some("bunny"));
        assert_eq!(closest("x", ["cube", "plane"]), None);
    }
}
