//! Judging one view of one problem: the student's picture against the model
//! family fitted to it.
//!
//! In: a [`View`]'s [`Geometry`], the student's float render, the problem and
//! the rubric's tolerances. Out: a [`ViewVerdict`]: passed or not, the residual
//! figures, the fitted constants, the findings (a sentence for the student and a
//! machine kind), and the pictures (student, fitted model, residual heat map) as
//! 8-bit RGB. Pixels next to a change of coverage or of an occluding contour are
//! not compared (the GPU may snap a vertex 1/256 pixel the other way). Refuses
//! nothing: whatever the picture, a verdict comes out.

use super::fit::{fit, Family, Fit, Gate, Model, Prepared};
use super::rubric::Tolerance;
use super::toon::{fit_toon, toon_constants, toon_findings, toon_model, ToonFit, ToonView};
use super::views::{Geometry, View};
use super::Finding;
use crate::reference::Problem;
use glam::DVec3;
use serde_json::json;

/// The verdict on one view.
#[derive(Debug, Clone)]
pub struct ViewVerdict {
    pub view: &'static str,
    pub passed: bool,
    pub findings: Vec<Finding>,
    /// Fraction of compared pixels within the rubric's tolerance.
    pub within: f64,
    pub max_error: f64,
    pub compared: usize,
    pub fit: Option<FitSummary>,
    pub width: u32,
    pub height: u32,
    pub student_rgb8: Vec<u8>,
    pub model_rgb8: Vec<u8>,
    /// The reference solution's picture of the view, when there is one.
    pub reference_rgb8: Option<Vec<u8>>,
    /// Per pixel, the largest channel error (0 where not compared).
    pub errors: Vec<f64>,
    /// The compared pixels counted by their error: bin k holds errors in
    /// [k, k + 1) times [`HISTOGRAM_BIN_255`]/255, the last bin everything beyond.
    pub histogram: Vec<u64>,
}

/// The width of a histogram bin, in 1/255.
pub const HISTOGRAM_BIN_255: f64 = 0.5;
/// The number of bins: 0 to 16/255 in half steps, and one for the rest.
pub const HISTOGRAM_BINS: usize = 33;

/// Adds an error (0..1) to a histogram of [`HISTOGRAM_BINS`] bins.
fn count(histogram: &mut [u64], e: f64) {
    let k = ((e * 255.0 / HISTOGRAM_BIN_255) as usize).min(HISTOGRAM_BINS - 1);
    histogram[k] += 1;
}

/// The fitted constants, for the report.
#[derive(Debug, Clone, serde::Serialize)]
pub struct FitSummary {
    pub model: &'static str,
    pub per_vertex: bool,
    /// Which framework uniform the fitted light is: `light_position` (the
    /// direction to it from each point) or `light_direction`.
    pub light: &'static str,
    pub specular_gate: &'static str,
    /// Per term, the mean weight over the channels, and the RGB weights.
    pub constants: Vec<(String, f64)>,
    pub rgb: Vec<(String, [f64; 3])>,
}

/// The family a problem asks for.
pub fn family_of(problem: Problem) -> Option<Family> {
    let pp = Family::per_pixel;
    Some(match problem {
        Problem::Simple => pp(Model::Unlit),
        Problem::Halflife => pp(Model::HalfLife),
        Problem::PhongA => Family {
            per_vertex: true,
            ..pp(Model::Phong)
        },
        Problem::PhongB => pp(Model::Phong),
        Problem::BlinnPhong => pp(Model::BlinnPhong),
        Problem::Uv => Family {
            normal_map: true,
            ..pp(Model::Phong)
        },
        Problem::Aniso => pp(Model::Aniso),
        Problem::CookTorrance => pp(Model::CookTorrance),
        Problem::Toon => return None,
    })
}

/// The readings of a problem that the handout allows, each graded as right:
/// the problem's family, and for Half-Life the light taken as the
/// framework's `light_direction` ("transform the light direction to camera
/// space") as well as from `light_position`.
fn readings(family: Family) -> Vec<Family> {
    let mut all = vec![family];
    if family.model == Model::HalfLife {
        all.push(Family {
            directional: true,
            ..family
        });
    }
    all
}

/// Other readings of a failed picture, each with the finding it makes.
fn alternatives(family: Family) -> Vec<(Family, &'static str, &'static str)> {
    let mut alt = Vec::new();
    if family.per_vertex {
        alt.push((Family { per_vertex: false, ..family }, "per_pixel",
            "the lighting is evaluated per pixel, but this problem asks for it per vertex (Gouraud)"));
    } else if family.model != Model::Unlit {
        alt.push((Family { per_vertex: true, ..family }, "per_vertex",
            "the lighting is evaluated per vertex and interpolated, but this problem asks for it per pixel"));
        alt.push((Family { renormalised: false, ..family }, "not_normalized",
            "the interpolated normal is not normalised again in the fragment shader (a coarse mesh shows it)"));
    }
    match family.model {
        Model::Phong => alt.push((
            Family {
                model: Model::BlinnPhong,
                ..family
            },
            "wrong_model",
            "the highlight follows Blinn-Phong's half vector N.H, not Phong's reflection R.V",
        )),
        Model::BlinnPhong => alt.push((
            Family {
                model: Model::Phong,
                ..family
            },
            "wrong_model",
            "the highlight follows Phong's reflection R.V, not Blinn-Phong's half vector N.H",
        )),
        Model::Aniso => alt.push((
            Family {
                model: Model::Phong,
                ..family
            },
            "isotropic",
            "the highlight is round (isotropic Phong), not stretched across the brushing \
             direction as Heidrich-Seidel's is",
        )),
        Model::CookTorrance => alt.push((
            Family {
                model: Model::BlinnPhong,
                ..family
            },
            "wrong_model",
            "the highlight is a power of N.H (Blinn-Phong), not Cook-Torrance's microfacet terms",
        )),
        _ => {}
    }
    if family.normal_map {
        alt.push((
            Family {
                normal_map: false,
                ..family
            },
            "no_normal_map",
            "the normal map is not applied: the picture is smooth Phong on the torus",
        ));
    }
    alt
}

fn clamp01(x: f64) -> f64 {
    if x.is_nan() {
        0.0
    } else {
        x.clamp(0.0, 1.0)
    }
}

fn to_u8(x: f64) -> u8 {
    (clamp01(x) * 255.0).round() as u8
}

/// The first non-finite pixel of the picture, if any.
fn non_finite(rgba: &[f32], width: u32) -> Option<(u32, u32, usize)> {
    let bad: Vec<usize> = rgba
        .chunks_exact(4)
        .enumerate()
        .filter(|(_, p)| p[..3].iter().any(|v| !v.is_finite()))
        .map(|(i, _)| i)
        .collect();
    bad.first()
        .map(|&i| ((i as u32) % width, (i as u32) / width, bad.len()))
}

/// The residual figures of a fit over the compared pixels.
struct Residual {
    within: f64,
    max: f64,
    errors: Vec<f64>,
    histogram: Vec<u64>,
}

/// The residual figures of a fit: `model` is each compared pixel with the
/// model's colour there (clamped to 0..1 as the picture is).
fn residual(
    model: impl Iterator<Item = (usize, DVec3)>,
    rgba: &[f32],
    n: usize,
    tol: &Tolerance,
) -> Residual {
    let mut errors = vec![0.0; n];
    let mut histogram = vec![0; HISTOGRAM_BINS];
    let (mut within, mut max, mut compared) = (0usize, 0.0f64, 0usize);
    for (px, m) in model {
        let s = &rgba[px * 4..px * 4 + 3];
        let e = (0..3)
            .map(|c| (clamp01(s[c] as f64) - clamp01(m[c])).abs())
            .fold(0.0, f64::max);
        errors[px] = e;
        count(&mut histogram, e);
        max = max.max(e);
        compared += 1;
        if e <= tol.within_255 / 255.0 {
            within += 1;
        }
    }
    Residual {
        within: within as f64 / compared.max(1) as f64,
        max,
        errors,
        histogram,
    }
}

/// A fit's compared pixels with the fitted colour at each.
fn fitted_pixels<'a>(f: &'a Fit, p: &'a Prepared) -> impl Iterator<Item = (usize, DVec3)> + 'a {
    p.pixels.iter().copied().zip(f.model.iter().copied())
}

/// Draws the model's colours into the verdict's model picture and takes the
/// residual's figures.
fn record(verdict: &mut ViewVerdict, model: impl Iterator<Item = (usize, DVec3)>, r: Residual) {
    let mut compared = 0;
    for (px, m) in model {
        verdict.model_rgb8[px * 3..px * 3 + 3].copy_from_slice(&[
            to_u8(m.x),
            to_u8(m.y),
            to_u8(m.z),
        ]);
        compared += 1;
    }
    verdict.compared = compared;
    verdict.within = r.within;
    verdict.max_error = r.max;
    verdict.errors = r.errors;
    verdict.histogram = r.histogram;
}

fn passes(r: &Residual, tol: &Tolerance) -> bool {
    r.within >= tol.fraction && r.max <= tol.max_255 / 255.0
}

/// The weight under which a term the problem asks for counts as absent.
const ABSENT: f64 = 0.02;

/// Fitted weights that no student would choose (negative, a term the problem
/// asks for absent, or an exponent at the end of the search range). A picture
/// that is only the vertex colour (a starting pair, unsolved) fits the model
/// with every lit term at zero: it does not solve the problem.
fn implausible(f: &Fit) -> Option<String> {
    let terms = f.family.model.terms();
    for (name, w) in terms.iter().zip(&f.weights) {
        if w.min_element() < -ABSENT {
            return Some(format!(
                "the fitted {name} weight is negative ({})",
                three_places(w.min_element())
            ));
        }
        let optional = matches!(*name, "ambient" | "specular_grazing");
        if !optional && w.max_element() < ABSENT {
            return Some(format!(
                "the picture has no {name} term (its fitted weight is {}): the problem asks for it",
                three_places(w.max_element())
            ));
        }
    }
    if let (Some(theta), Some((name, lo, hi))) = (f.theta, f.family.model.nonlinear()) {
        let spec = f.weights.get(2).map_or(0.0, |w| w.max_element());
        if spec > 0.02 && (theta < lo * 1.05 || theta > hi / 1.05) {
            return Some(format!(
                "the fitted {name} ({}) is at the end of the plausible range",
                three_places(theta)
            ));
        }
    }
    None
}

/// The constants of a fit, named.
pub fn summary(f: &Fit) -> FitSummary {
    let terms = f.family.model.terms();
    let mut constants: Vec<(String, f64)> = terms
        .iter()
        .zip(&f.weights)
        .map(|(t, w)| (t.to_string(), (w.x + w.y + w.z) / 3.0))
        .collect();
    if let (Some(theta), Some((name, ..))) = (f.theta, f.family.model.nonlinear()) {
        constants.push((name.to_string(), theta));
    }
    FitSummary {
        model: f.family.model.name(),
        per_vertex: f.family.per_vertex,
        light: if f.family.directional {
            "light_direction"
        } else {
            "light_position"
        },
        specular_gate: match f.gate {
            Gate::Gated => "zero where N.L <= 0",
            Gate::Ungated => "not gated",
            Gate::TimesNl => "times N.L",
        },
        constants,
        rgb: terms
            .iter()
            .zip(&f.weights)
            .map(|(t, w)| (t.to_string(), w.to_array()))
            .collect(),
    }
}

/// A number to three places, "0.000" for what rounds to zero either way.
fn three_places(v: f64) -> String {
    let text = format!("{v:.3}");
    match text.as_str() {
        "-0.000" => "0.000".to_string(),
        _ => text,
    }
}

fn describe(s: &FitSummary) -> String {
    let parts: Vec<String> = s
        .constants
        .iter()
        .map(|(n, v)| {
            // The exponent is searched in a positive range; a weight may
            // round to zero from below, which prints without its sign.
            if n == "exponent" {
                format!("{n} about {v:.0}")
            } else {
                format!("{n} {}", three_places(*v))
            }
        })
        .collect();
    format!(
        "{}{}{}: {}",
        s.model,
        if s.per_vertex { " per vertex" } else { "" },
        if s.light == "light_direction" {
            " (the light as light_direction)"
        } else {
            ""
        },
        parts.join(", ")
    )
}

/// A float RGBA picture as the RGB8 bytes the report shows.
pub fn rgb8(rgba: &[f32]) -> Vec<u8> {
    rgba.chunks_exact(4)
        .flat_map(|p| [0, 1, 2].map(|c| to_u8(p[c] as f64)))
        .collect()
}

/// The pixels of a view that are compared: covered, and not in the view's
/// edge band ([`Geometry::band`]).
pub fn compare_mask(g: &Geometry) -> Vec<bool> {
    (0..g.band.len())
        .map(|i| !g.band[i] && g.triangles[i].is_some())
        .collect()
}

/// NaN or infinite pixels, with the first one and the usual causes.
fn non_finite_finding(view: &str, rgba: &[f32], width: u32) -> Option<Finding> {
    let (x, y, count) = non_finite(rgba, width)?;
    Some(Finding::new(
        "non_finite",
        format!(
            "view {view}: {count} pixels are NaN or infinite, the first at ({x}, {y}); usual causes: \
             pow of a negative base, acos outside [-1, 1], normalize of a zero vector, \
             a division by a dot product that reaches 0"
        ),
        json!({"view": view, "pixel": [x, y], "count": count}),
    ))
}

/// Drawn pixels well outside the model (more than 2 % of the compared ones).
fn stray_finding(view: &str, g: &Geometry, compare: &[bool], rgba: &[f32]) -> Option<Finding> {
    let stray = (0..g.band.len())
        .filter(|&i| !g.band[i] && g.triangles[i].is_none())
        .filter(|&i| rgba[i * 4..i * 4 + 3].iter().any(|v| *v > 0.5 / 255.0))
        .count();
    let covered = compare.iter().filter(|c| **c).count();
    (stray * 50 > covered).then(|| {
        Finding::new(
            "geometry",
            format!(
                "view {view}: {stray} pixels outside the model are drawn: the object is not where \
                 ModelViewProjection puts it (a position left in the wrong space?)"
            ),
            json!({"view": view, "stray_pixels": stray}),
        )
    })
}

/// Judges the student's picture `rgba` of `view`. For Toon, `toon` is the
/// model fitted to all of the problem's views at once ([`fit_toon`]); without
/// it the view is fitted alone. Also gives the view's prepared points where
/// its model was fitted (not Toon's), for [`rejudge_jointly`].
pub fn judge_view(
    view: &View,
    g: &Geometry,
    problem: Problem,
    rgba: &[f32],
    tol: &Tolerance,
    toon: Option<&ToonFit>,
) -> (ViewVerdict, Option<Prepared>) {
    let n = (g.width * g.height) as usize;
    let student_rgb8 = rgb8(rgba);
    let mut verdict = ViewVerdict {
        view: view.name,
        passed: false,
        findings: Vec::new(),
        within: 0.0,
        max_error: f64::INFINITY,
        compared: 0,
        fit: None,
        width: g.width,
        height: g.height,
        student_rgb8,
        model_rgb8: vec![0; n * 3],
        reference_rgb8: None,
        errors: vec![0.0; n],
        histogram: vec![0; HISTOGRAM_BINS],
    };
    if let Some(f) = non_finite_finding(view.name, rgba, g.width) {
        verdict.findings.push(f);
        return (verdict, None);
    }
    let compare = compare_mask(g);
    verdict
        .findings
        .extend(stray_finding(view.name, g, &compare, rgba));
    let Some(family) = family_of(problem) else {
        judge_toon(&mut verdict, view, g, rgba, &compare, tol, toon);
        return (verdict, None);
    };
    let nm = view.frame().normal_matrix();
    let map = view.normal_map.as_ref();
    // Every reading of the problem the handout allows is fitted; the one
    // that explains the picture best is judged.
    let (prepared, fitted, r) = readings(family)
        .into_iter()
        .map(|family| {
            let prepared = Prepared::new(g, family, rgba, &compare, map, nm);
            let fitted = fit(&prepared);
            let r = residual(fitted_pixels(&fitted, &prepared), rgba, n, tol);
            (prepared, fitted, r)
        })
        .min_by(|a, b| {
            let rank = |(_, f, r): &(Prepared, Fit, Residual)| {
                (!(passes(r, tol) && implausible(f).is_none()), f.rms)
            };
            let (x, y) = (rank(a), rank(b));
            x.0.cmp(&y.0).then(x.1.total_cmp(&y.1))
        })
        .expect("at least the problem's own reading");
    let s = summary(&fitted);
    let close = passes(&r, tol);
    let (within, max) = (r.within, r.max);
    record(&mut verdict, fitted_pixels(&fitted, &prepared), r);
    let constants: serde_json::Map<String, serde_json::Value> = s
        .constants
        .iter()
        .map(|(k, v)| (k.clone(), json!(v)))
        .collect();
    let fields = json!({"view": view.name, "within": within, "max_error_255": max * 255.0,
        "constants": constants});
    let ok = close && verdict.findings.is_empty();
    match (ok, implausible(&fitted)) {
        (true, None) => {
            verdict.findings.push(Finding::new(
                "fit",
                format!("view {}: {}", view.name, describe(&s)),
                fields,
            ));
            verdict.passed = true;
        }
        (true, Some(why)) => verdict.findings.push(Finding::new(
            "implausible_constants",
            format!("view {}: {why} ({})", view.name, describe(&s)),
            fields,
        )),
        // The picture is the model, and what is wrong is already said (stray
        // pixels outside the model): no residual finding that its own
        // numbers would contradict.
        (false, _) if close => {}
        (false, _) => {
            // Say what missed: the share of close pixels, the largest
            // difference, or both; never a share that passes as the reason.
            let share = within >= tol.fraction;
            let largest = max * 255.0 <= tol.max_255;
            let why =
                match (share, largest) {
                    (false, false) => {
                        format!(
                    "{:.1} % of pixels within {}/255 of the best fit (needs {:.0} %), and the \
                     largest difference {:.0}/255 (at most {:.0}/255)",
                    within * 100.0, tol.within_255, tol.fraction * 100.0, max * 255.0, tol.max_255
                )
                    }
                    (false, true) => format!(
                        "{:.1} % of pixels within {}/255 of the best fit (needs {:.0} %)",
                        within * 100.0,
                        tol.within_255,
                        tol.fraction * 100.0
                    ),
                    _ => format!(
                    "the largest difference from the best fit is {:.0}/255 (at most {:.0}/255), \
                     though {:.1} % of pixels are within {}/255",
                    max * 255.0, tol.max_255, within * 100.0, tol.within_255
                ),
                };
            verdict.findings.push(Finding::new(
                "residual",
                format!(
                    "view {}: the picture is not the {} model: {why} (best fit {})",
                    view.name,
                    family.model.name(),
                    describe(&s)
                ),
                fields,
            ));
            if let Some(d) = diagnose(g, family, rgba, &compare, map, nm, tol, n) {
                verdict.findings.push(d);
            }
        }
    }
    verdict.fit = Some(s);
    (verdict, Some(prepared))
}

/// The views whose own fit matches the picture but with implausible
/// constants (a term the view cannot show, fitted as absent or negative),
/// judged again against the constants fitted over all the views of the
/// problem at once: a view within tolerance of those, when they are
/// plausible, passes. `views`: each view's verdict, picture and prepared
/// points.
pub fn rejudge_jointly(
    views: &mut [(&mut ViewVerdict, &[f32], Option<&Prepared>)],
    tol: &Tolerance,
) {
    let unobserved =
        |v: &ViewVerdict| v.findings.len() == 1 && v.findings[0].kind == "implausible_constants";
    let Some(family) = views
        .iter()
        .find(|(v, _, p)| unobserved(v) && p.is_some())
        .and_then(|(_, _, p)| p.map(|p| p.family))
    else {
        return;
    };
    let same: Vec<usize> = (0..views.len())
        .filter(|&k| views[k].2.is_some_and(|p| p.family == family))
        .collect();
    if same.len() < 2 {
        return;
    }
    let prepared: Vec<&Prepared> = same.iter().filter_map(|&k| views[k].2).collect();
    let joint = super::fit::fit_joint(&prepared);
    if implausible(&joint[0]).is_some() {
        return;
    }
    for (&k, fitted) in same.iter().zip(&joint) {
        let (verdict, rgba, Some(p)) = &mut views[k] else {
            continue;
        };
        if !unobserved(verdict) {
            continue;
        }
        let n = verdict.errors.len();
        let r = residual(fitted_pixels(fitted, p), rgba, n, tol);
        if !passes(&r, tol) {
            continue;
        }
        let s = summary(fitted);
        let fields = json!({"view": verdict.view, "within": r.within,
            "max_error_255": r.max * 255.0, "joint": true});
        record(verdict, fitted_pixels(fitted, p), r);
        verdict.findings = vec![Finding::new(
            "fit",
            format!(
                "view {}: {} (the constants fitted over all the views: this view alone \
                 cannot show every term)",
                verdict.view,
                describe(&s)
            ),
            fields,
        )];
        verdict.fit = Some(s);
        verdict.passed = true;
    }
}

/// Toon's verdict: the levels, highlight and silhouette read off the picture,
/// and the picture against that piecewise-constant model.
fn judge_toon(
    verdict: &mut ViewVerdict,
    view: &View,
    g: &Geometry,
    rgba: &[f32],
    compare: &[bool],
    tol: &Tolerance,
    joint: Option<&ToonFit>,
) {
    let this = ToonView {
        geometry: g,
        rgba,
        compare,
    };
    let alone;
    let fit = match joint {
        Some(fit) => fit,
        None => {
            alone = fit_toon(std::slice::from_ref(&this));
            &alone
        }
    };
    let model = toon_model(fit, &this);
    let r = residual(model.iter().copied(), rgba, verdict.errors.len(), tol);
    record(verdict, model.iter().copied(), r);
    let summary = FitSummary {
        model: "toon",
        per_vertex: false,
        light: "light_position",
        specular_gate: "zero where N.L <= 0",
        constants: toon_constants(fit),
        rgb: fit
            .levels
            .iter()
            .enumerate()
            .map(|(k, l)| (format!("level_{k}"), l.rgb))
            .chain(
                fit.highlight
                    .map(|(_, c)| ("highlight".to_string(), c.to_array())),
            )
            .collect(),
    };
    let described = describe(&summary);
    // A joint fit's findings are the problem's: said once, with the default view.
    let mut findings = match joint {
        Some(_) if view.name != "default" => Vec::new(),
        Some(_) => toon_findings(fit, "all"),
        None => toon_findings(fit, view.name),
    };
    if findings.is_empty() && verdict.within < tol.steps_fraction {
        findings.push(Finding::new(
            "residual",
            format!(
                "view {}: the picture is not toon shading by N.L, R.V and V.N: {:.1} % of pixels \
                 within {}/255 of the best fit (needs {:.0} %; best fit {described})",
                view.name,
                verdict.within * 100.0,
                tol.within_255,
                tol.steps_fraction * 100.0
            ),
            json!({"view": view.name, "within": verdict.within}),
        ));
    }
    verdict.passed = findings.is_empty() && verdict.findings.is_empty();
    if verdict.passed {
        let constants: serde_json::Map<String, serde_json::Value> = summary
            .constants
            .iter()
            .map(|(k, v)| (k.clone(), json!(v)))
            .collect();
        findings.push(Finding::new(
            "fit",
            format!("view {}: {described}", view.name),
            json!({"view": view.name, "within": verdict.within, "constants": constants}),
        ));
    }
    verdict.findings.extend(findings);
    verdict.fit = Some(summary);
}

/// The first alternative reading that explains the picture, as a finding.
#[allow(clippy::too_many_arguments)]
fn diagnose(
    g: &Geometry,
    family: Family,
    rgba: &[f32],
    compare: &[bool],
    map: Option<&crate::normal_map::NormalMap>,
    nm: glam::DMat3,
    tol: &Tolerance,
    n: usize,
) -> Option<Finding> {
    let _ = DVec3::ZERO;
    alternatives(family)
        .into_iter()
        .find_map(|(alt, kind, message)| {
            let p = Prepared::new(g, alt, rgba, compare, map, nm);
            let f = fit(&p);
            let r = residual(fitted_pixels(&f, &p), rgba, n, tol);
            (passes(&r, tol) && implausible(&f).is_none()).then(|| {
                Finding::new(
                    kind,
                    message.to_string(),
                    json!({"fits": describe(&summary(&f))}),
                )
            })
        })
}
