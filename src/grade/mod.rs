//! Grading a class: each student's pairs judged by the problem's model, with the
//! student's own constants (docs/grading.md, docs/lighting-math.md).
//!
//! In: submissions ([`submissions::find_submissions`]), the problems to grade and
//! [`GradeOptions`]. Out: a [`ClassReport`], the JSON document of `shadelab grade
//! --json` (its field names are a contract), with the pictures of every view kept
//! beside it for the HTML report. Per problem: `missing` (a file is absent),
//! `error` (it does not compile: the diagnostics as `check` prints them),
//! `timeout` (a draw ran past the limit; the next draw gets a fresh device),
//! `fail` (it draws, but not the problem's model) or `pass`. Refuses: nothing a
//! student wrote; only a machine without Vulkan stops the class ([`GradeError`]).
//!
//! The stages, one module each: `submissions` (what was handed in), `views` (the
//! pictures judged, with their f64 geometry), `fit` (the model family fitted),
//! `judge` (residual, plausibility, findings), `rubric` (tolerances, points),
//! `report` (JUnit, HTML).

pub mod fit;
pub mod judge;
pub mod report;
pub mod rubric;
pub mod submissions;
pub mod toon;
pub mod views;

use crate::compiler::{compile_pair, CompileOptions, Compiled, CompilerKind, DrawnBy};
use crate::gpu::GpuError;
use crate::reference::Problem;
use crate::render::{RenderError, Renderer, RendererOptions};
use judge::{judge_view, ViewVerdict};
use rayon::prelude::*;
use rubric::{Rubric, Tolerance};
use serde::Serialize;
use std::collections::HashMap;
use std::panic::AssertUnwindSafe;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;
use submissions::{HandIn, ProblemKey, Submission};
use views::{views_for, Geometry, View};

/// The status of one problem of one submission.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    Pass,
    Fail,
    Error,
    Timeout,
    Missing,
}

/// A sentence for the student and machine fields.
#[derive(Debug, Clone, Serialize)]
pub struct Finding {
    pub kind: String,
    pub message: String,
    #[serde(flatten)]
    pub fields: serde_json::Map<String, serde_json::Value>,
}

impl Finding {
    /// `[kind] message`, as a report lists a finding under its problem.
    pub fn line(&self) -> String {
        format!("[{}] {}", self.kind, self.message)
    }

    pub fn new(kind: &str, message: String, fields: serde_json::Value) -> Finding {
        Finding {
            kind: kind.to_string(),
            message,
            fields: match fields {
                serde_json::Value::Object(m) => m,
                _ => serde_json::Map::new(),
            },
        }
    }

    /// A finding with no fields, for tests.
    #[cfg(test)]
    pub(crate) fn plain(kind: &str, message: &str) -> Finding {
        Finding::new(kind, message.to_string(), serde_json::json!({}))
    }
}

/// One view of one problem in the JSON document.
#[derive(Debug, Clone, Serialize)]
pub struct ViewReport {
    pub scene: &'static str,
    /// The student's picture, relative to the report folder; `null` (as
    /// the other pictures) where no report was written (`--no-html`).
    pub image: Option<String>,
    /// The largest difference from the fitted model over compared pixels, in 1/255.
    pub residual: f64,
    /// Fraction of compared pixels within the rubric's tolerance.
    pub within: f64,
    pub compared_pixels: usize,
    pub passed: bool,
    pub model_image: Option<String>,
    pub heat_map: Option<String>,
    /// The reference solution's picture of the same view, for a person to
    /// look at (the verdict is the model fit's, not a comparison with it).
    pub reference_image: Option<String>,
    pub fit: Option<judge::FitSummary>,
    #[serde(skip)]
    pub verdict: Option<Arc<ViewVerdict>>,
}

#[derive(Debug, Clone, Serialize)]
pub struct ProblemReport {
    pub problem: &'static str,
    pub status: Status,
    pub points: f64,
    pub max_points: f64,
    pub findings: Vec<Finding>,
    pub views: Vec<ViewReport>,
    /// The compiler's diagnostics on the student's lines (status `error`).
    pub diagnostics: Option<String>,
    /// Whose SPIR-V drew the pictures judged (`null` where the pair did not
    /// compile or is missing).
    pub compiler: Option<CompilerKind>,
    /// Why glslang's SPIR-V was kept instead of naga's.
    pub fallback_reason: Option<String>,
    /// Seconds spent on this problem: its compile, its draws and its
    /// judgement (other problems' work runs beside them).
    pub seconds: f64,
}

impl ProblemReport {
    /// The finding a report heads a problem that did not pass with: the
    /// first that is not a passing view's `fit`, else the first (JUnit's
    /// failure message, Gradescope's test output).
    pub fn headline(&self) -> Option<&Finding> {
        let failed = self.findings.iter().find(|f| f.kind != "fit");
        failed.or(self.findings.first())
    }

    /// Every finding as `[kind] message`, then the compiler's diagnostics.
    pub fn detail_lines(&self) -> Vec<String> {
        self.findings
            .iter()
            .map(Finding::line)
            .chain(self.diagnostics.clone())
            .collect()
    }
}

#[derive(Debug, Clone, Serialize)]
pub struct SubmissionReport {
    pub name: String,
    /// Its page in the HTML report, `PAGE.html`, with its pictures in `PAGE/`.
    pub page: String,
    pub path: PathBuf,
    pub points: f64,
    pub max_points: f64,
    pub problems: Vec<ProblemReport>,
    /// What concerns the whole submission: a folder with no shader files
    /// gets one finding (`no_shader_files`, with where it was looked for),
    /// and its problems are `missing` without one each.
    pub findings: Vec<Finding>,
}

impl SubmissionReport {
    /// Lets go of the views' pixels (the pictures, the fitted model's, the
    /// residuals): what a report writer does once it has written them, so a
    /// class's memory does not grow with its size. The verdicts, fits and
    /// findings stay.
    pub fn drop_pictures(&mut self) {
        for view in self.problems.iter_mut().flat_map(|p| p.views.iter_mut()) {
            view.verdict = None;
        }
    }

    /// Forgets the paths of the views' pictures, for a grade that writes
    /// no report (`--no-html`): a path in the JSON is a file that exists.
    pub fn forget_picture_paths(&mut self) {
        for view in self.problems.iter_mut().flat_map(|p| p.views.iter_mut()) {
            view.image = None;
            view.model_image = None;
            view.heat_map = None;
            view.reference_image = None;
        }
    }

    /// Whether the folder held no shader files (its one finding says where
    /// they were looked for).
    pub fn without_shaders(&self) -> bool {
        self.findings.iter().any(|f| f.kind == "no_shader_files")
    }
}

#[derive(Debug, Clone, Default, Serialize)]
pub struct Summary {
    pub submissions: usize,
    pub graded: usize,
    pub pass: usize,
    pub fail: usize,
    pub error: usize,
    pub timeout: usize,
    pub missing: usize,
    pub points: f64,
    pub max_points: f64,
    pub seconds: f64,
    /// Problems whose pictures each compiler's SPIR-V drew.
    pub drawn: DrawnBy,
    /// Submissions whose folders hold no shader files.
    pub without_shaders: usize,
}

#[derive(Debug, Clone, Serialize)]
pub struct ClassReport {
    pub submissions: Vec<SubmissionReport>,
    pub summary: Summary,
}

impl ClassReport {
    pub fn all_passed(&self) -> bool {
        self.summary.pass == self.summary.graded
    }
}

/// How a class is graded.
#[derive(Debug, Clone)]
pub struct GradeOptions {
    pub problems: Vec<Problem>,
    pub rubric: Rubric,
    pub compile: CompileOptions,
    pub renderer: RendererOptions,
    /// Threads for compiling and fitting.
    pub jobs: usize,
    /// The course's reference solutions, drawn beside each student's picture
    /// in the report; `None`: the ones built into shadelab.
    pub reference: Option<PathBuf>,
}

#[derive(Debug, thiserror::Error)]
pub enum GradeError {
    #[error(transparent)]
    Gpu(#[from] GpuError),
    #[error("building the worker pool: {0}")]
    Pool(String),
}

impl crate::Classify for GradeError {
    fn class(&self) -> crate::ErrorClass {
        match self {
            GradeError::Gpu(e) => e.class(),
            GradeError::Pool(_) => crate::ErrorClass::Internal,
        }
    }
}

/// The report folder's name for a submission's pictures (letters, digits, `-_.`).
pub fn slug(name: &str) -> String {
    let s: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "-_.".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect();
    if s.is_empty() || s.starts_with('.') {
        format!("_{s}")
    } else {
        s
    }
}

enum Compiledness {
    /// Not handed in: why, or `None` where the submission's own finding
    /// says it (a folder with no shader files).
    Missing(Option<String>),
    Failed(String),
    Ready(Box<Compiled>),
}

fn compile_one(sub: &Submission, p: Problem, options: &CompileOptions) -> Compiledness {
    match sub.hand_ins.get(&ProblemKey::of(p)) {
        // The submission's one finding says it: no file at all.
        None if !sub.looked_in.is_empty() => Compiledness::Missing(None),
        None => Compiledness::Missing(Some(format!(
            "the files vs{0}.txt and fs{0}.txt are not in the folder",
            p.name()
        ))),
        Some(HandIn::Partial(why)) => Compiledness::Missing(Some(why.clone())),
        Some(HandIn::Pair(pair)) => {
            match std::panic::catch_unwind(AssertUnwindSafe(|| compile_pair(pair, options))) {
                Ok(Ok(c)) => Compiledness::Ready(Box::new(c)),
                Ok(Err(failure)) => Compiledness::Failed(failure.report()),
                Err(_) => Compiledness::Failed("the compiler crashed on this pair (a bug in the compiler, not in the shader); it was not graded".into()),
            }
        }
    }
}

/// The class grader: one device, the views' geometry and the reference
/// solutions' pictures computed once.
struct Grader<'a> {
    options: &'a GradeOptions,
    renderer: Renderer,
    geometry: HashMap<Problem, Arc<Vec<(View, Geometry)>>>,
    references: HashMap<Problem, Option<Arc<Vec<Vec<u8>>>>>,
}

impl Grader<'_> {
    /// The reference solution's picture of every view of `p` (RGB8), or
    /// `None` when it has none, does not compile or does not draw.
    fn reference(&mut self, p: Problem, views: &[(View, Geometry)]) -> Option<Arc<Vec<Vec<u8>>>> {
        if let Some(r) = self.references.get(&p) {
            return r.clone();
        }
        let pair = match &self.options.reference {
            Some(dir) => crate::compiler::discover::find_pair(dir, p.name()).ok(),
            None => crate::bundled::reference_pair(p.name()),
        };
        let pictures = pair
            .and_then(|pair| compile_pair(&pair, &self.options.compile).ok())
            .and_then(|compiled| self.draw(&compiled, views).ok())
            .map(|all| Arc::new(all.iter().map(|rgba| judge::rgb8(rgba)).collect()));
        self.references.insert(p, pictures.clone());
        pictures
    }

    fn views(&mut self, p: Problem) -> Arc<Vec<(View, Geometry)>> {
        let size = self.options.rubric.size;
        self.geometry
            .entry(p)
            .or_insert_with(|| {
                Arc::new(
                    views_for(p, size)
                        .into_iter()
                        .map(|v| {
                            let g = Geometry::of(&v, p);
                            (v, g)
                        })
                        .collect(),
                )
            })
            .clone()
    }

    /// Draws every view; `Err` is the status and finding that stopped it.
    fn draw(
        &mut self,
        compiled: &Compiled,
        views: &[(View, Geometry)],
    ) -> Result<Vec<Vec<f32>>, (Status, Finding)> {
        let mut out = Vec::new();
        for (view, _) in views {
            match self.renderer.render(
                &compiled.pair,
                &view.mesh,
                view.normal_map.as_ref(),
                &view.settings(),
            ) {
                Ok(r) => out.push(r.rgba),
                Err(e) => return Err(self.draw_failure(e, view.name)),
            }
        }
        Ok(out)
    }

    fn draw_failure(&mut self, e: RenderError, view: &str) -> (Status, Finding) {
        if e.abandons_device() {
            // The device is lost after an abandoned draw: the next one gets a fresh one.
            if let Ok(r) = Renderer::new(self.options.renderer.clone()) {
                self.renderer = r;
            }
            let secs = self.options.renderer.fence_timeout.as_secs_f64();
            return (
                Status::Timeout,
                Finding::new(
                    "timeout",
                    format!("view {view}: the draw ran past {secs} s (an endless loop?)"),
                    serde_json::json!({"view": view, "seconds": secs}),
                ),
            );
        }
        (
            Status::Error,
            Finding::new(
                "draw",
                format!("view {view}: {e}"),
                serde_json::json!({"view": view}),
            ),
        )
    }
}

/// A view's report; its pictures go in the submission's folder `page`.
fn view_report(page: &str, problem: Problem, v: ViewVerdict) -> ViewReport {
    let base = format!("{page}/{}-{}", problem.name(), v.view);
    let reference_image = v
        .reference_rgb8
        .as_ref()
        .map(|_| format!("{base}-reference.png"));
    ViewReport {
        scene: v.view,
        image: Some(format!("{base}.png")),
        residual: if v.max_error.is_finite() {
            v.max_error * 255.0
        } else {
            f64::INFINITY.min(1e9)
        },
        within: v.within,
        compared_pixels: v.compared,
        passed: v.passed,
        model_image: Some(format!("{base}-model.png")),
        heat_map: Some(format!("{base}-residual.png")),
        reference_image,
        fit: v.fit.clone(),
        verdict: Some(Arc::new(v)),
    }
}

/// A problem after the device's part: its report so far, and the pictures
/// still to judge.
struct Drawn {
    report: ProblemReport,
    pictures: Option<Pictures>,
}

struct Pictures {
    views: Arc<Vec<(View, Geometry)>>,
    rgba: Vec<Vec<f32>>,
    reference: Option<Arc<Vec<Vec<u8>>>>,
}

/// The device's part of grading a problem (one at a time: one device): the
/// compile's outcome, then every view drawn.
fn draw_problem(g: &mut Grader, p: Problem, c: Compiledness) -> Drawn {
    let mut report = ProblemReport {
        problem: p.name(),
        status: Status::Pass,
        points: 0.0,
        max_points: g.options.rubric.points(p),
        findings: Vec::new(),
        views: Vec::new(),
        diagnostics: None,
        compiler: None,
        fallback_reason: None,
        seconds: 0.0,
    };
    let compiled = match c {
        Compiledness::Missing(why) => {
            report.status = Status::Missing;
            if let Some(why) = why {
                report
                    .findings
                    .push(Finding::new("missing", why, serde_json::json!({})));
            }
            return Drawn {
                report,
                pictures: None,
            };
        }
        Compiledness::Failed(text) => {
            report.status = Status::Error;
            report.findings.push(Finding::new(
                "compile",
                "the pair does not compile; the diagnostics are on your lines".into(),
                serde_json::json!({}),
            ));
            report.diagnostics = Some(text);
            return Drawn {
                report,
                pictures: None,
            };
        }
        Compiledness::Ready(c) => c,
    };
    report.compiler = Some(compiled.pair.interface.compiler);
    report.fallback_reason = compiled.pair.interface.fallback_reason.clone();
    let views = g.views(p);
    match g.draw(&compiled, &views) {
        Ok(rgba) => {
            let reference = g.reference(p, &views);
            Drawn {
                report,
                pictures: Some(Pictures {
                    views,
                    rgba,
                    reference,
                }),
            }
        }
        Err((status, finding)) => {
            report.status = status;
            report.findings.push(finding);
            Drawn {
                report,
                pictures: None,
            }
        }
    }
}

/// The host's part: every view judged against the problem's model (the views
/// in parallel; problems may be judged in parallel too).
fn judge_problem(drawn: Drawn, page: &str, p: Problem, tol: &Tolerance) -> ProblemReport {
    let Drawn {
        mut report,
        pictures,
    } = drawn;
    let Some(pictures) = pictures else {
        return report;
    };
    // Toon's levels and thresholds are read off all its views at once.
    let toon = (p == Problem::Toon).then(|| {
        let masks: Vec<Vec<bool>> = pictures
            .views
            .par_iter()
            .map(|(_, geo)| judge::compare_mask(geo))
            .collect();
        let inputs: Vec<toon::ToonView> = pictures
            .views
            .iter()
            .zip(&pictures.rgba)
            .zip(&masks)
            .map(|(((_, geometry), rgba), compare)| toon::ToonView {
                geometry,
                rgba,
                compare,
            })
            .collect();
        toon::fit_toon(&inputs)
    });
    let (mut verdicts, prepared): (Vec<ViewVerdict>, Vec<_>) = pictures
        .views
        .par_iter()
        .zip(pictures.rgba.par_iter())
        .map(|((view, geo), rgba)| judge_view(view, geo, p, rgba, tol, toon.as_ref()))
        .unzip();
    // A view that cannot show a term is judged by the constants all the
    // views share.
    let mut views: Vec<_> = verdicts
        .iter_mut()
        .zip(&pictures.rgba)
        .zip(&prepared)
        .map(|((v, rgba), p)| (v, rgba.as_slice(), p.as_ref()))
        .collect();
    judge::rejudge_jointly(&mut views, tol);
    drop(views);
    drop(prepared);
    if let Some(reference) = &pictures.reference {
        for (v, r) in verdicts.iter_mut().zip(reference.iter()) {
            v.reference_rgb8 = Some(r.clone());
        }
    }
    let passed = verdicts.iter().all(|v| v.passed);
    let findings: Vec<Finding> = verdicts
        .iter()
        .flat_map(|v| v.findings.iter().cloned())
        .collect();
    report.findings.extend(merge_views(findings));
    for v in verdicts {
        report.views.push(view_report(page, p, v));
    }
    report.status = if passed { Status::Pass } else { Status::Fail };
    report.points = if passed { report.max_points } else { 0.0 };
    report
}

/// The findings of a problem's views with the ones that say the same of
/// several views said once (`views default, moved: ...`), in the order they
/// first appear; a `fit` finding, whose constants are each view's own, stays
/// per view.
fn merge_views(findings: Vec<Finding>) -> Vec<Finding> {
    let mut out: Vec<(Finding, Vec<String>, String)> = Vec::new();
    for f in findings {
        let split = f
            .message
            .strip_prefix("view ")
            .and_then(|rest| rest.split_once(": "))
            .map(|(view, text)| (view.to_string(), text.to_string()));
        match split {
            Some((view, text)) if f.kind != "fit" => {
                match out
                    .iter_mut()
                    .find(|(g, _, t)| g.kind == f.kind && *t == text)
                {
                    Some((_, views, _)) => views.push(view),
                    None => out.push((f, vec![view], text)),
                }
            }
            // The same sentence without a view (a reading `diagnose` found
            // in each failing view): once.
            _ if out
                .iter()
                .any(|(g, _, _)| g.kind == f.kind && g.message == f.message) => {}
            _ => out.push((f, Vec::new(), String::new())),
        }
    }
    out.into_iter()
        .map(|(mut f, views, text)| {
            if views.len() > 1 {
                f.message = format!("views {}: {text}", views.join(", "));
                f.fields.insert("views".into(), serde_json::json!(views));
            }
            f
        })
        .collect()
}

/// The finding of a submission whose folder holds no shader files: where
/// they were looked for.
fn no_shader_files(sub: &Submission) -> Option<Finding> {
    if sub.looked_in.is_empty() {
        return None;
    }
    let places: Vec<String> = sub
        .looked_in
        .iter()
        .map(|p| format!("{}/", p.display()))
        .collect();
    Some(Finding::new(
        "no_shader_files",
        format!(
            "no shader files (vsNAME.txt and fsNAME.txt) were found; looked in {}",
            places.join(", ")
        ),
        serde_json::json!({ "looked_in": places }),
    ))
}

/// Grades every submission; `progress` is called after each one, with the
/// report it may take from ([`SubmissionReport::drop_pictures`]).
pub fn grade(
    subs: &[Submission],
    options: &GradeOptions,
    progress: &mut dyn FnMut(&mut SubmissionReport),
) -> Result<ClassReport, GradeError> {
    let start = Instant::now();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(options.jobs.max(1))
        .build()
        .map_err(|e| GradeError::Pool(e.to_string()))?;
    let mut grader = Grader {
        options,
        renderer: Renderer::new(options.renderer.clone())?,
        geometry: HashMap::new(),
        references: HashMap::new(),
    };
    let mut reports = Vec::new();
    let compile = |sub: &Submission| -> Vec<(Compiledness, f64)> {
        pool.install(|| {
            options
                .problems
                .par_iter()
                .map(|p| {
                    let start = Instant::now();
                    let c = compile_one(sub, *p, &options.compile);
                    (c, start.elapsed().as_secs_f64())
                })
                .collect()
        })
    };
    let tol = options.rubric.tolerance;
    std::thread::scope(|scope| {
        // The next submissions compile while this one is drawn and judged.
        let (send, compiled) = std::sync::mpsc::sync_channel(2);
        scope.spawn(move || {
            for sub in subs {
                if send.send(compile(sub)).is_err() {
                    return;
                }
            }
        });
        for (sub, compiled) in subs.iter().zip(compiled) {
            let drawn: Vec<Drawn> = options
                .problems
                .iter()
                .zip(compiled)
                .map(|(p, (c, compile_s))| {
                    let start = Instant::now();
                    let mut d = draw_problem(&mut grader, *p, c);
                    d.report.seconds = compile_s + start.elapsed().as_secs_f64();
                    d
                })
                .collect();
            let problems: Vec<ProblemReport> = pool.install(|| {
                drawn
                    .into_par_iter()
                    .zip(options.problems.par_iter())
                    .map(|(d, p)| {
                        let start = Instant::now();
                        let mut r = judge_problem(d, &sub.page, *p, &tol);
                        r.seconds += start.elapsed().as_secs_f64();
                        r
                    })
                    .collect()
            });
            let mut report = SubmissionReport {
                name: sub.name.clone(),
                page: sub.page.clone(),
                path: sub.path.clone(),
                points: problems.iter().map(|p| p.points).sum(),
                max_points: problems.iter().map(|p| p.max_points).sum(),
                problems,
                findings: no_shader_files(sub).into_iter().collect(),
            };
            // The caller sees each submission as soon as it is graded, and
            // may take what it needs (the HTML report writes its pictures
            // and drops them): the class report keeps what is left.
            progress(&mut report);
            reports.push(report);
        }
    });
    let mut summary = Summary {
        submissions: reports.len(),
        seconds: start.elapsed().as_secs_f64(),
        ..Summary::default()
    };
    summary.without_shaders = reports.iter().filter(|s| s.without_shaders()).count();
    for p in reports.iter().flat_map(|s| &s.problems) {
        summary.drawn.count(p.compiler);
        summary.graded += 1;
        summary.points += p.points;
        summary.max_points += p.max_points;
        match p.status {
            Status::Pass => summary.pass += 1,
            Status::Fail => summary.fail += 1,
            Status::Error => summary.error += 1,
            Status::Timeout => summary.timeout += 1,
            Status::Missing => summary.missing += 1,
        }
    }
    Ok(ClassReport {
        submissions: reports,
        summary,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn what_several_views_say_alike_is_said_once() {
        let merged = merge_views(vec![
            Finding::plain("fit", "view default: Phong: ambient 0.100"),
            Finding::plain(
                "not_normalized",
                "view coarse: the normal is not normalised",
            ),
            Finding::plain("fit", "view moved: Phong: ambient 0.100"),
            Finding::plain("not_normalized", "view moved: the normal is not normalised"),
            Finding::plain("residual", "view grazing: 90.0 % within"),
            Finding::plain("per_vertex", "the lighting is evaluated per vertex"),
            Finding::plain("per_vertex", "the lighting is evaluated per vertex"),
            Finding::plain("compile", "the pair does not compile"),
        ]);
        let messages: Vec<&str> = merged.iter().map(|f| f.message.as_str()).collect();
        assert_eq!(
            messages,
            [
                "view default: Phong: ambient 0.100",
                "views coarse, moved: the normal is not normalised",
                "view moved: Phong: ambient 0.100",
                "view grazing: 90.0 % within",
                "the lighting is evaluated per vertex",
                "the pair does not compile",
            ]
        );
        assert_eq!(
            merged[1].fields["views"],
            serde_json::json!(["coarse", "moved"])
        );
    }
}
