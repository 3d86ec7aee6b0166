//! Judging a toon-shaded picture: levels, a highlight and a silhouette.
//!
//! In: a view's [`Geometry`], the student's float RGBA pixels and which pixels
//! are compared. Out: a [`ToonFit`]: the piecewise-constant model that explains
//! the picture (the V.N threshold of the black silhouette, the diffuse levels as
//! colours over N.L intervals, the highlight as a colour added above an R.V
//! threshold), its picture, and the findings where the picture is not what the
//! problem asks (three diffuse levels ordered by N.L, two specular levels, black
//! where V.N is under a threshold). The thresholds and colours are the
//! student's: they are read off the picture, not compared with the reference's.
//! Refuses nothing.

use super::views::Geometry;
use super::Finding;
use crate::reference::effects::{normalize, reflect};
use glam::DVec3;
use serde_json::json;

/// A colour channel at or under this is black.
const BLACK: f64 = 3.0 / 255.0;
/// Two colours closer than this (per channel) are one level.
const SAME: f64 = 3.0 / 255.0;
/// A level holds at least this fraction of the diffuse pixels.
const LEVEL_SHARE: f64 = 0.001;
/// The levels together hold at least this fraction of the diffuse pixels.
const QUANTISED_SHARE: f64 = 0.95;
/// More shades than this is smooth shading, not levels.
const MAX_LEVELS: usize = 6;
/// Lit for the silhouette test: N.L above this (an unlit level may be black).
const LIT: f64 = 0.1;

/// One compared pixel's geometry and colour.
#[derive(Debug, Clone, Copy)]
struct Sample {
    pixel: usize,
    nl: f64,
    vn: f64,
    rv: f64,
    y: DVec3,
}

/// A diffuse level: its colour and the N.L where it starts.
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct Level {
    pub from_nl: f64,
    pub rgb: [f64; 3],
}

/// The piecewise-constant model read off a picture.
#[derive(Debug, Clone, Default)]
pub struct ToonFit {
    /// Black where V.N is under this, when there is a silhouette.
    pub silhouette: Option<f64>,
    /// Ordered by N.L.
    pub levels: Vec<Level>,
    /// The R.V cosine above which the highlight colour is added, and the colour.
    pub highlight: Option<(f64, DVec3)>,
    /// Shades outside every level, as a fraction of the diffuse pixels.
    pub unexplained: f64,
    /// The view shows the mirror direction on the lit surface (R.V near 1), so
    /// any highlight level shows.
    pub mirror_visible: bool,
    /// The view shows enough of the lit surface at grazing view (V.N < 0.15)
    /// that a silhouette must show.
    pub grazing_visible: bool,
    /// The view shows N.L from low to high on enough pixels that three levels
    /// must show.
    pub spans_nl: bool,
}

/// One view's part of a joint fit: its geometry, the student's picture and
/// which pixels are compared.
pub struct ToonView<'a> {
    pub geometry: &'a Geometry,
    pub rgba: &'a [f32],
    pub compare: &'a [bool],
}

fn samples(g: &Geometry, rgba: &[f32], compare: &[bool]) -> Vec<Sample> {
    g.covered
        .iter()
        .filter(|c| compare[c.pixel])
        .map(|c| {
            let at = g.at(c);
            let n = normalize(at.normal);
            let l = normalize(g.light - at.position);
            let v = normalize(-at.position);
            let p = &rgba[c.pixel * 4..c.pixel * 4 + 3];
            let y =
                DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64).clamp(DVec3::ZERO, DVec3::ONE);
            Sample {
                pixel: c.pixel,
                nl: n.dot(l),
                vn: v.dot(n),
                rv: reflect(-l, n).dot(v),
                y,
            }
        })
        .collect()
}

/// The threshold on `key` that best separates `inside` (under it) from the
/// rest, and how many samples it misplaces. `None` when putting nothing under
/// a threshold is best.
fn separate<T>(items: &[T], key: impl Fn(&T) -> f64, inside: impl Fn(&T) -> bool) -> Option<f64> {
    let mut sorted: Vec<(f64, bool)> = items.iter().map(|i| (key(i), inside(i))).collect();
    sorted.sort_by(|a, b| a.0.total_cmp(&b.0));
    // Errors with the threshold below sorted[k]: insiders at or above k, outsiders below.
    let total_inside = sorted.iter().filter(|s| s.1).count();
    let (mut best, mut best_k) = (total_inside, 0usize);
    let (mut inside_below, mut outside_below) = (0usize, 0usize);
    for (k, s) in sorted.iter().enumerate() {
        if s.1 {
            inside_below += 1;
        } else {
            outside_below += 1;
        }
        let errors = (total_inside - inside_below) + outside_below;
        if errors < best {
            best = errors;
            best_k = k + 1;
        }
    }
    if best_k == 0 {
        return None;
    }
    let below = sorted[best_k - 1].0;
    let above = sorted.get(best_k).map_or(below + 1e-3, |s| s.0);
    Some((below + above) / 2.0)
}

/// Groups colours into levels: each colour joins the first level within
/// [`SAME`], the most common colours first.
fn cluster(colours: &[DVec3]) -> Vec<(DVec3, usize)> {
    let mut counts: std::collections::HashMap<[u8; 3], usize> = Default::default();
    for c in colours {
        let q = (*c * 255.0).round().to_array().map(|v| v as u8);
        *counts.entry(q).or_default() += 1;
    }
    let mut distinct: Vec<([u8; 3], usize)> = counts.into_iter().collect();
    distinct.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
    let mut levels: Vec<(DVec3, usize)> = Vec::new();
    for (q, n) in distinct {
        let c = DVec3::from_array(q.map(|v| v as f64 / 255.0));
        match levels
            .iter_mut()
            .find(|(l, _)| (*l - c).abs().max_element() <= SAME)
        {
            Some(level) => level.1 += n,
            None => levels.push((c, n)),
        }
    }
    levels
}

fn nearest(levels: &[(DVec3, usize)], y: DVec3) -> Option<usize> {
    levels
        .iter()
        .position(|(l, _)| (*l - y).abs().max_element() <= SAME)
}

/// The diffuse levels of the pixels that carry no highlight.
fn diffuse_levels(diffuse: &[&Sample]) -> (Vec<Level>, f64) {
    let colours: Vec<DVec3> = diffuse.iter().map(|s| s.y).collect();
    let min = ((diffuse.len() as f64 * LEVEL_SHARE) as usize).max(6);
    let mut found: Vec<(DVec3, usize)> = cluster(&colours)
        .into_iter()
        .filter(|l| l.1 >= min)
        .collect();
    let explained = diffuse
        .iter()
        .filter(|s| nearest(&found, s.y).is_some())
        .count();
    let unexplained = 1.0 - explained as f64 / diffuse.len().max(1) as f64;
    // Order the levels by the median N.L of their pixels.
    let median_nl = |level: usize, found: &[(DVec3, usize)]| {
        let mut nl: Vec<f64> = diffuse
            .iter()
            .filter(|s| nearest(found, s.y) == Some(level))
            .map(|s| s.nl)
            .collect();
        nl.sort_by(f64::total_cmp);
        nl.get(nl.len() / 2).copied().unwrap_or(0.0)
    };
    let mut keyed: Vec<(f64, DVec3)> = (0..found.len())
        .map(|k| (median_nl(k, &found), found[k].0))
        .collect();
    keyed.sort_by(|a, b| a.0.total_cmp(&b.0));
    found = keyed.iter().map(|(_, c)| (*c, 0)).collect();
    let mut levels: Vec<Level> = Vec::new();
    for (k, (_, c)) in keyed.iter().enumerate() {
        let from_nl = if k == 0 {
            -1.0
        } else {
            // The N.L threshold between this level and the one below.
            let pair: Vec<&&Sample> = diffuse
                .iter()
                .filter(|s| matches!(nearest(&found, s.y), Some(j) if j == k || j == k - 1))
                .collect();
            separate(&pair, |s| s.nl, |s| nearest(&found, s.y) == Some(k - 1)).unwrap_or(-1.0)
        };
        levels.push(Level {
            from_nl,
            rgb: c.to_array(),
        });
    }
    (levels, unexplained)
}

fn level_at(levels: &[Level], nl: f64) -> Option<DVec3> {
    levels
        .iter()
        .rev()
        .find(|l| nl >= l.from_nl)
        .or(levels.first())
        .map(|l| DVec3::from_array(l.rgb))
}

/// Whether at least 5 % of the compared pixels have N.L in 0..0.25 and 5 % over
/// 0.8 (levels at the usual thirds or quarters all show).
fn spans_nl(all: &[Sample]) -> bool {
    let share = |f: &dyn Fn(f64) -> bool| all.iter().filter(|s| f(s.nl)).count() * 20 >= all.len();
    !all.is_empty() && share(&|nl| (0.0..0.25).contains(&nl)) && share(&|nl| nl > 0.8)
}

/// The colour a highlight adds: per channel, the most common amount (to
/// 1/255) that the pixels over the threshold add to their level, counting only
/// pixels where the channel did not clamp at 1 (a clamped one shows less than
/// was added); where every one clamps, 1, which clamps everywhere.
fn highlight_colour(over: &[&(&Sample, DVec3)]) -> DVec3 {
    let channel = |c: usize| {
        let mut counts: std::collections::HashMap<i64, usize> = Default::default();
        for (s, e) in over {
            if s.y[c] < 0.999 {
                *counts.entry((e[c] * 255.0).round() as i64).or_default() += 1;
            }
        }
        let mode = counts
            .into_iter()
            .max_by_key(|(v, n)| (*n, -*v))
            .map(|(v, _)| v);
        mode.map_or(1.0, |v| v as f64 / 255.0)
    };
    DVec3::new(channel(0), channel(1), channel(2))
}

/// Reads the toon model off the student's pictures of every view at once: the
/// thresholds and colours are the student's constants, the same in each view,
/// and a level one view shows only under the highlight is seen in another.
pub fn fit_toon(views: &[ToonView]) -> ToonFit {
    // The silhouette is a band a pixel or two wide at the contour, where the
    // compared pixels stop: it is read on every covered pixel (`rim`), the
    // levels and the highlight on the compared ones (`all`).
    let (mut all, mut rim) = (Vec::new(), Vec::new());
    for v in views {
        let covered: Vec<bool> = v.geometry.triangles.iter().map(Option::is_some).collect();
        let at_view = samples(v.geometry, v.rgba, &covered);
        all.extend(at_view.iter().filter(|s| v.compare[s.pixel]).copied());
        rim.extend(at_view);
    }
    let black = |s: &Sample| s.y.max_element() <= BLACK;
    let lit: Vec<&Sample> = rim.iter().filter(|s| s.nl > LIT).collect();
    let grazing = lit.iter().filter(|s| s.vn < 0.15).count();
    let silhouette = separate(&lit, |s| s.vn, |s| black(s)).filter(|t| {
        let under = lit.iter().filter(|s| s.vn < *t).count();
        under >= 10 && under * 1000 >= lit.len()
    });
    let outline = |s: &Sample| silhouette.is_some_and(|t| s.vn < t);
    let mut highlight_from = 0.8;
    let mut fit = ToonFit::default();
    // The first pass leaves out of the diffuse levels every pixel that could
    // be highlight (R.V >= 0.8) and finds the highlight's own R.V threshold;
    // the next ones leave out only what is under that threshold, so that a
    // level showing mostly near the highlight is found, until it settles.
    for _ in 0..3 {
        let diffuse: Vec<&Sample> = all
            .iter()
            .filter(|s| !outline(s) && (s.rv < highlight_from || s.nl <= 0.0))
            .collect();
        let (levels, unexplained) = diffuse_levels(&diffuse);
        let extra: Vec<(&Sample, DVec3)> = all
            .iter()
            .filter(|s| !outline(s) && s.nl > 0.0)
            .filter_map(|s| Some((s, s.y - level_at(&levels, s.nl)?)))
            .collect();
        let bright = |e: &DVec3| (e.x + e.y + e.z) / 3.0 > SAME;
        let highlight = if extra.iter().filter(|(_, e)| bright(e)).count() >= 3 {
            separate(&extra, |(s, _)| s.rv, |(_, e)| !bright(e)).map(|t| {
                let over: Vec<&(&Sample, DVec3)> =
                    extra.iter().filter(|(s, _)| s.rv >= t).collect();
                (t, highlight_colour(&over))
            })
        } else {
            None
        };
        fit = ToonFit {
            silhouette,
            levels,
            highlight,
            unexplained,
            mirror_visible: lit.iter().any(|s| s.rv > 0.999),
            grazing_visible: grazing >= 20 && grazing * 200 >= lit.len(),
            spans_nl: spans_nl(&all),
        };
        match highlight {
            Some((t, _)) if (t - 0.02 - highlight_from).abs() > 1e-3 => highlight_from = t - 0.02,
            _ => break,
        }
    }
    fit
}

/// The fitted model's colour at each compared pixel of one view, with the
/// pixel's index.
pub fn toon_model(fit: &ToonFit, view: &ToonView) -> Vec<(usize, DVec3)> {
    samples(view.geometry, view.rgba, view.compare)
        .iter()
        .map(|s| {
            let m = if fit.silhouette.is_some_and(|t| s.vn < t) {
                DVec3::ZERO
            } else {
                let base = level_at(&fit.levels, s.nl).unwrap_or(DVec3::ZERO);
                match fit.highlight {
                    Some((t, c)) if s.nl > 0.0 && s.rv >= t => (base + c).min(DVec3::ONE),
                    _ => base,
                }
            };
            (s.pixel, m)
        })
        .collect()
}

/// What the problem asks that the fitted model lacks, as findings; `view`
/// names the view.
pub fn toon_findings(fit: &ToonFit, view: &str) -> Vec<Finding> {
    let mut out = Vec::new();
    let f = |kind: &str, message: String, fields: serde_json::Value| {
        Finding::new(kind, format!("view {view}: {message}"), fields)
    };
    if fit.unexplained > 1.0 - QUANTISED_SHARE || fit.levels.len() > MAX_LEVELS {
        out.push(f(
            "not_quantised",
            format!(
                "the diffuse shading is not quantised: {} shades, and {:.0} % of the pixels in \
                 none of them (the problem asks for three levels of N.L)",
                fit.levels.len(),
                fit.unexplained * 100.0
            ),
            json!({"view": view, "unexplained": fit.unexplained, "shades": fit.levels.len()}),
        ));
        return out;
    }
    // A lowest level that covers only N.L <= 0 (the unlit side) is the extra
    // level of the assignment's own example; it is not counted.
    let unlit_only = fit.levels.len() > 1 && fit.levels[1].from_nl <= 0.02;
    let lit_levels = fit.levels.len() - usize::from(unlit_only);
    if lit_levels > 3 || (fit.spans_nl && lit_levels != 3) {
        out.push(f(
            "diffuse_levels",
            format!(
                "the diffuse intensity has {lit_levels} level{}; the problem asks for three",
                if lit_levels == 1 { "" } else { "s" }
            ),
            json!({"view": view, "levels": lit_levels}),
        ));
    }
    let ordered = fit.levels.windows(2).all(|w| {
        let sum = |c: [f64; 3]| c[0] + c[1] + c[2];
        sum(w[1].rgb) > sum(w[0].rgb)
    });
    if !ordered {
        out.push(f(
            "levels_order",
            "the diffuse levels do not grow brighter with N.L".into(),
            json!({"view": view}),
        ));
    }
    if fit.highlight.is_none() && fit.mirror_visible {
        out.push(f(
            "no_highlight",
            "no specular level: the highlight (the second specular level) is missing".into(),
            json!({"view": view}),
        ));
    }
    if fit.silhouette.is_none() && fit.grazing_visible {
        out.push(f(
            "no_silhouette",
            "no black silhouette where V.N is small (the problem's second part)".into(),
            json!({"view": view}),
        ));
    }
    out
}

/// The fitted constants, named, for the report.
pub fn toon_constants(fit: &ToonFit) -> Vec<(String, f64)> {
    let mut c = vec![("diffuse_levels".to_string(), fit.levels.len() as f64)];
    for (k, l) in fit.levels.iter().enumerate().skip(1) {
        c.push((format!("level_{k}_from_nl"), l.from_nl));
    }
    if let Some((t, colour)) = fit.highlight {
        c.push(("highlight_from_rv".into(), t));
        c.push(("highlight".into(), (colour.x + colour.y + colour.z) / 3.0));
    }
    if let Some(t) = fit.silhouette {
        c.push(("silhouette_vn".into(), t));
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn separate_finds_the_threshold_between_two_groups() {
        let items: Vec<f64> = (0..100).map(|i| i as f64 / 100.0).collect();
        let t = separate(&items, |x| *x, |x| *x < 0.3).unwrap();
        assert!((t - 0.295).abs() < 0.01, "{t}");
        assert_eq!(separate(&items, |x| *x, |_| false), None);
    }

    #[test]
    fn cluster_merges_close_colours_only() {
        let c = |v: f64| DVec3::splat(v);
        let levels = cluster(&[c(0.5), c(0.5), c(0.5 + 1.0 / 255.0), c(0.9)]);
        assert_eq!(levels.len(), 2);
        assert_eq!(levels[0].1, 3);
    }
}
