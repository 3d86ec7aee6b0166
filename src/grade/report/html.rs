//! The HTML report: `DIR/index.html` (submissions by problems, coloured by
//! status, with points) and `DIR/SUBMISSION.html` per submission (per problem and
//! view the student's picture, the fitted model's and the residual heat map, the
//! fitted constants, the findings, the compiler's diagnostics). Static: it opens
//! from disk, needs no network and no scripts.
//!
//! The folder is built beside its destination and renamed into place, so a
//! reader never sees half a report. An existing destination is replaced only
//! when it holds [`MARKER`], the file every report folder gets; any other
//! existing folder is refused, so nothing the user had is lost.

use super::histogram::{has_histogram, problem_histogram};
use crate::grade::rubric::Tolerance;
use crate::grade::{ClassReport, ProblemReport, Status, SubmissionReport, ViewReport};
use crate::output::{save, save_bytes, OutputError, Picture};
use rayon::prelude::*;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The file that marks a folder as a report `grade` wrote.
pub const MARKER: &str = ".shadelab-grade-report";

#[derive(Debug, thiserror::Error)]
pub enum HtmlError {
    #[error("{}: exists and is not a report shadelab grade wrote (no {MARKER} in it); choose another --out or remove it", .0.display())]
    NotOurs(PathBuf),
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error(transparent)]
    Output(#[from] OutputError),
}

impl crate::Classify for HtmlError {
    fn class(&self) -> crate::ErrorClass {
        match self {
            HtmlError::NotOurs(_) => crate::ErrorClass::Usage,
            HtmlError::Io { .. } => crate::ErrorClass::Input,
            HtmlError::Output(e) => e.class(),
        }
    }
}

/// Whether `dir` may be written as a report folder (absent, or ours).
pub fn check_destination(dir: &Path) -> Result<(), HtmlError> {
    if dir.exists() && !(dir.is_dir() && dir.join(MARKER).is_file()) {
        return Err(HtmlError::NotOurs(dir.to_path_buf()));
    }
    Ok(())
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> HtmlError + '_ {
    move |source| HtmlError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// A report folder being written: built in a hidden folder beside `dir`,
/// one submission at a time as each is graded ([`HtmlReport::add`], so the
/// class's pictures are never all in memory at once), and renamed into place
/// by [`HtmlReport::finish`] with the index.
pub struct HtmlReport {
    tmp: tempfile::TempDir,
    dir: PathBuf,
    tol: Tolerance,
    _tracked: crate::interrupt::Tracked,
}

impl HtmlReport {
    /// Starts the report folder `dir` (absent, or a report grade wrote).
    pub fn begin(dir: &Path, tol: &Tolerance) -> Result<HtmlReport, HtmlError> {
        check_destination(dir)?;
        let parent = crate::output::folder_of(dir).to_path_buf();
        std::fs::create_dir_all(&parent).map_err(io(&parent))?;
        let tmp = tempfile::Builder::new()
            .prefix(".grade-report-")
            .tempdir_in(&parent)
            .map_err(io(&parent))?;
        let tracked = crate::interrupt::track(tmp.path());
        save_bytes(
            &tmp.path().join(MARKER),
            b"written by shadelab grade; the folder is replaced by the next run\n",
        )?;
        Ok(HtmlReport {
            tmp,
            dir: dir.to_path_buf(),
            tol: *tol,
            _tracked: tracked,
        })
    }

    /// Writes one submission's page, pictures and histograms.
    pub fn add(&self, sub: &SubmissionReport) -> Result<(), HtmlError> {
        write_submission(self.tmp.path(), sub, &self.tol)
    }

    /// Writes the index and puts the folder in place of `dir`.
    pub fn finish(self, class: &ClassReport) -> Result<(), HtmlError> {
        save_bytes(&self.tmp.path().join("index.html"), index(class).as_bytes())?;
        let dir = &self.dir;
        if dir.exists() {
            std::fs::remove_dir_all(dir).map_err(io(dir))?;
        }
        let kept = self.tmp.keep();
        std::fs::rename(&kept, dir).map_err(io(dir))?;
        Ok(())
    }
}

/// Writes the report folder `dir` for a class graded with its pictures kept.
pub fn write_html(class: &ClassReport, tol: &Tolerance, dir: &Path) -> Result<(), HtmlError> {
    let report = HtmlReport::begin(dir, tol)?;
    class
        .submissions
        .par_iter()
        .try_for_each(|sub| report.add(sub))?;
    report.finish(class)
}

/// One submission's page, pictures and histograms.
fn write_submission(root: &Path, sub: &SubmissionReport, tol: &Tolerance) -> Result<(), HtmlError> {
    let pictures = root.join(&sub.page);
    std::fs::create_dir_all(&pictures).map_err(io(&pictures))?;
    // The pictures are encoded in parallel: most of the report's time.
    let views: Vec<&ViewReport> = sub.problems.iter().flat_map(|p| &p.views).collect();
    views
        .par_iter()
        .try_for_each(|view| write_pictures(root, view))?;
    sub.problems
        .par_iter()
        .try_for_each(|p| write_histogram(root, &sub.page, p, tol))?;
    save_bytes(
        &root.join(format!("{}.html", sub.page)),
        page(sub).as_bytes(),
    )?;
    Ok(())
}

/// Where a problem's histogram goes, relative to the report folder.
fn histogram_path(page: &str, p: &ProblemReport) -> String {
    format!("{page}/{}-histogram.png", p.problem)
}

fn write_histogram(
    root: &Path,
    page: &str,
    p: &ProblemReport,
    tol: &Tolerance,
) -> Result<(), HtmlError> {
    let path = root.join(histogram_path(page, p));
    let plot = problem_histogram(p, tol).map_err(|reason| HtmlError::Io {
        path: path.clone(),
        source: std::io::Error::other(reason),
    })?;
    if let Some(plot) = plot {
        save(
            &path,
            &Picture::rgb8(plot.width(), plot.height(), plot.as_raw()),
        )?;
    }
    Ok(())
}

fn write_pictures(root: &Path, view: &ViewReport) -> Result<(), HtmlError> {
    let Some(v) = &view.verdict else {
        return Ok(());
    };
    let (w, h) = (v.width, v.height);
    let pictures = [
        (&view.image, Some(&v.student_rgb8)),
        (&view.model_image, Some(&v.model_rgb8)),
        (&view.reference_image, v.reference_rgb8.as_ref()),
    ];
    for (path, rgb) in pictures {
        if let (Some(path), Some(rgb)) = (path, rgb) {
            save(&root.join(path), &Picture::rgb8(w, h, rgb))?;
        }
    }
    if let Some(path) = &view.heat_map {
        // The one scale of `accuracy`'s heat map; the page gives its legend
        // beside the picture (`heat_legend`).
        let rgb: Vec<u8> = v
            .errors
            .iter()
            .flat_map(|e| crate::heat::colour(*e))
            .collect();
        save(&root.join(path), &Picture::rgb8(w, h, &rgb))?;
    }
    Ok(())
}

/// The heat maps' legend: the one scale of [`crate::heat`], as a bar with
/// its stops named.
fn heat_legend() -> String {
    let (gradient, named) = crate::heat::css_legend();
    let ticks: String = named
        .iter()
        .map(|(at, name)| format!("<span style=\"left:{at:.1}%\">{name}</span>"))
        .collect();
    format!(
        "<figure class=\"legend\"><div class=\"bar\" style=\"background:{gradient}\"></div>\
         <div class=\"ticks\">{ticks}</div><figcaption>difference from the model, in 1/255: \
         black exact, yellow 8 and beyond, white not finite</figcaption></figure>"
    )
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

const STYLE: &str = "body{font-family:sans-serif;margin:1.5em}table{border-collapse:collapse}\
td,th{border:1px solid #999;padding:4px 8px;text-align:center}\
.pass{background:#b7e4b0}.fail{background:#f4b6b0}.error{background:#f7d28c}\
.timeout{background:#d8b4f0}.missing{background:#ddd}img{image-rendering:pixelated;width:192px;margin:2px}img.plot{image-rendering:auto;width:560px}\
figure.legend{width:192px;vertical-align:top}.legend .bar{height:14px;border:1px solid #555}\
.legend .ticks{position:relative;height:14px;font-size:11px}.legend .ticks span{position:absolute;transform:translateX(-50%)}.legend .ticks span:first-child{transform:none}\
pre{background:#f4f4f4;padding:8px;overflow-x:auto}figure{display:inline-block;margin:4px}\
td a{color:inherit;text-decoration:none;display:block}summary{font-size:1.4em;font-weight:bold;margin:.5em 0;cursor:pointer}";

fn status_word(s: Status) -> &'static str {
    match s {
        Status::Pass => "pass",
        Status::Fail => "fail",
        Status::Error => "error",
        Status::Timeout => "timeout",
        Status::Missing => "missing",
    }
}

fn index(class: &ClassReport) -> String {
    let mut h = format!("<!DOCTYPE html><html><head><meta charset=\"utf-8\"><title>shadelab grade</title><style>{STYLE}</style></head><body><h1>Grades</h1>");
    let s = &class.summary;
    let _ = write!(h, "<p>{} submissions, {} problems graded: {} pass, {} fail, {} error, {} timeout, {} missing; {:.1} of {:.1} points; {:.1} s.</p>",
        s.submissions, s.graded, s.pass, s.fail, s.error, s.timeout, s.missing, s.points, s.max_points, s.seconds);
    h.push_str("<table><tr><th>submission</th>");
    let problems: Vec<&str> = class
        .submissions
        .first()
        .map(|s| s.problems.iter().map(|p| p.problem).collect())
        .unwrap_or_default();
    for p in &problems {
        let _ = write!(h, "<th>{p}</th>");
    }
    h.push_str("<th>points</th></tr>");
    for sub in &class.submissions {
        let _ = write!(
            h,
            "<tr><td><a href=\"{}.html\">{}</a></td>",
            esc(&sub.page),
            esc(&sub.name)
        );
        if sub.without_shaders() {
            let _ = write!(
                h,
                "<td class=\"missing\" colspan=\"{}\">no shader files</td>",
                sub.problems.len()
            );
        } else {
            for p in &sub.problems {
                let w = status_word(p.status);
                let _ = write!(
                    h,
                    "<td class=\"{w}\"><a href=\"{}.html#{}\">{w}</a></td>",
                    esc(&sub.page),
                    p.problem
                );
            }
        }
        let _ = write!(h, "<td>{:.1} / {:.1}</td></tr>", sub.points, sub.max_points);
    }
    h.push_str("</table></body></html>\n");
    h
}

fn problem_section(h: &mut String, page: &str, p: &ProblemReport) {
    let w = status_word(p.status);
    // A pass is folded under a summary of its own (`page`), its heading.
    if p.status != Status::Pass {
        let _ = write!(
            h,
            "<h2 id=\"{0}\">{0} <span class=\"{w}\">{w}</span> {1:.1} / {2:.1}</h2>",
            p.problem, p.points, p.max_points
        );
    }
    h.push_str("<ul>");
    for f in &p.findings {
        let _ = write!(h, "<li><b>{}</b>: {}</li>", esc(&f.kind), esc(&f.message));
    }
    h.push_str("</ul>");
    if let Some(k) = p.compiler {
        let why = p
            .fallback_reason
            .as_deref()
            .map(|r| format!(" ({})", esc(r)))
            .unwrap_or_default();
        let _ = write!(
            h,
            "<p class=\"compiler\">drawn from {}'s SPIR-V{why}</p>",
            k.name()
        );
    }
    if let Some(d) = &p.diagnostics {
        let _ = write!(h, "<pre>{}</pre>", esc(d));
    }
    if has_histogram(p) {
        let _ = write!(
            h,
            "<figure><img class=\"plot\" src=\"{}\" alt=\"error histogram\"><figcaption>how far the pixels are from the fitted model</figcaption></figure>",
            esc(&histogram_path(page, p))
        );
    }
    for v in &p.views {
        let _ = write!(
            h,
            "<h3>view {} — {:.1} % within tolerance, largest difference {:.1}/255</h3>",
            v.scene,
            v.within * 100.0,
            v.residual
        );
        let figures = [
            (&v.image, "your picture"),
            (&v.reference_image, "the reference solution"),
            (&v.model_image, "the fitted model"),
            (&v.heat_map, "difference from the model"),
        ];
        let figures = figures
            .into_iter()
            .filter_map(|(src, c)| Some((src.as_ref()?, c)));
        for (src, caption) in figures {
            let _ = write!(h, "<figure><img src=\"{}\" alt=\"{caption}\"><figcaption>{caption}</figcaption></figure>", esc(src));
        }
        if v.heat_map.is_some() {
            h.push_str(&heat_legend());
        }
        if let Some(fit) = &v.fit {
            let c: Vec<String> = fit
                .constants
                .iter()
                .map(|(n, x)| format!("{n} = {x:.3}"))
                .collect();
            let specular = fit.constants.iter().any(|(n, _)| n.starts_with("specular"));
            let _ = write!(
                h,
                "<p>{}{}: {}{}</p>",
                fit.model,
                if fit.per_vertex { " per vertex" } else { "" },
                esc(&c.join(", ")),
                if specular {
                    format!("; specular {}", fit.specular_gate)
                } else {
                    String::new()
                }
            );
        }
    }
}

fn page(sub: &SubmissionReport) -> String {
    let mut h = format!("<!DOCTYPE html><html><head><meta charset=\"utf-8\"><title>{0}</title><style>{STYLE}</style></head><body><p><a href=\"index.html\">all submissions</a></p><h1>{0}: {1:.1} / {2:.1}</h1>",
        esc(&sub.name), sub.points, sub.max_points);
    if !sub.findings.is_empty() {
        h.push_str("<ul>");
        for f in &sub.findings {
            let _ = write!(h, "<li><b>{}</b>: {}</li>", esc(&f.kind), esc(&f.message));
        }
        h.push_str("</ul>");
    }
    // What did not pass first, open; the passes after it, folded.
    let (passed, not_passed): (Vec<_>, Vec<_>) =
        sub.problems.iter().partition(|p| p.status == Status::Pass);
    for p in not_passed {
        problem_section(&mut h, &sub.page, p);
    }
    for p in passed {
        let _ = write!(
            h,
            "<details><summary>{0} <span class=\"pass\">pass</span> {1:.1} / {2:.1}</summary><div id=\"{0}\">",
            p.problem, p.points, p.max_points
        );
        // The anchor inside the fold: a link to it opens the fold.
        problem_section(&mut h, &sub.page, p);
        h.push_str("</div></details>");
    }
    h.push_str("</body></html>\n");
    h
}
