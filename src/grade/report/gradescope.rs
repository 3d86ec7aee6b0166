//! Gradescope's autograder results (`results.json`) for one submission: its
//! score, and a test per problem with its points, status and findings, in the
//! format Gradescope's autograder reads (`score`, `execution_time`,
//! `output`, `tests[]` with `name`, `number`, `score`, `max_score`,
//! `status`, `output`, `visibility`). `assets/gradescope/run_autograder`
//! writes it where Gradescope looks (docs/grading.md, "Gradescope").

use crate::grade::{ClassReport, Finding, Status, SubmissionReport};
use serde::Serialize;

#[derive(Serialize)]
struct Results<'a> {
    score: f64,
    execution_time: f64,
    output: String,
    visibility: &'static str,
    stdout_visibility: &'static str,
    tests: Vec<Test<'a>>,
}

#[derive(Serialize)]
struct Test<'a> {
    name: &'a str,
    number: String,
    score: f64,
    max_score: f64,
    status: &'static str,
    output: String,
    visibility: &'static str,
}

/// Students see each test and its findings as soon as the results are in.
const VISIBLE: &str = "visible";

/// The results of the class's one submission, as JSON text; `None` when
/// the class does not hold exactly one (a Gradescope run grades one).
pub fn gradescope_json(class: &ClassReport) -> Option<String> {
    let [sub] = &class.submissions[..] else {
        return None;
    };
    let results = Results {
        score: sub.points,
        execution_time: class.summary.seconds,
        output: summary_line(sub),
        visibility: VISIBLE,
        // shadelab's own output is for the staff.
        stdout_visibility: "hidden",
        tests: tests(sub),
    };
    serde_json::to_string_pretty(&results).ok()
}

fn summary_line(sub: &SubmissionReport) -> String {
    let count = |s: Status| sub.problems.iter().filter(|p| p.status == s).count();
    format!(
        "{:.1} / {:.1} points: {} pass, {} fail, {} error, {} timeout, {} missing",
        sub.points,
        sub.max_points,
        count(Status::Pass),
        count(Status::Fail),
        count(Status::Error),
        count(Status::Timeout),
        count(Status::Missing)
    )
}

fn tests(sub: &SubmissionReport) -> Vec<Test<'_>> {
    if sub.without_shaders() {
        // One test saying where the files were looked for, not one
        // `missing` per problem.
        let output = sub.findings.iter().map(|f| f.message.as_str());
        return vec![Test {
            name: "shader files",
            number: "1".into(),
            score: 0.0,
            max_score: sub.max_points,
            status: "failed",
            output: output.collect::<Vec<_>>().join("\n"),
            visibility: VISIBLE,
        }];
    }
    sub.problems
        .iter()
        .enumerate()
        .map(|(k, p)| {
            let verdict = format!("{:?}", p.status).to_lowercase();
            // The verdict, the finding that decided it, then the other
            // findings and the compiler's messages.
            let headline = (p.status != Status::Pass).then(|| p.headline()).flatten();
            let others = p
                .findings
                .iter()
                .filter(|f| !headline.is_some_and(|h| std::ptr::eq(*f, h)));
            let output: Vec<String> = std::iter::once(verdict)
                .chain(headline.map(|f| f.message.clone()))
                .chain(others.map(Finding::line))
                .chain(p.diagnostics.clone())
                .collect();
            Test {
                name: p.problem,
                number: (k + 1).to_string(),
                score: p.points,
                max_score: p.max_points,
                status: if p.status == Status::Pass {
                    "passed"
                } else {
                    "failed"
                },
                output: output.join("\n"),
                visibility: VISIBLE,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grade::{Finding, ProblemReport, Summary};

    fn problem(
        name: &'static str,
        status: Status,
        points: f64,
        findings: Vec<Finding>,
    ) -> ProblemReport {
        ProblemReport {
            problem: name,
            status,
            points,
            max_points: 1.0,
            findings,
            views: Vec::new(),
            diagnostics: None,
            compiler: None,
            fallback_reason: None,
            seconds: 0.5,
        }
    }

    fn class(subs: Vec<SubmissionReport>) -> ClassReport {
        ClassReport {
            submissions: subs,
            summary: Summary::default(),
        }
    }

    fn submission(problems: Vec<ProblemReport>) -> SubmissionReport {
        SubmissionReport {
            name: "amy".into(),
            page: "amy".into(),
            path: "amy".into(),
            points: problems.iter().map(|p| p.points).sum(),
            max_points: problems.iter().map(|p| p.max_points).sum(),
            problems,
            findings: Vec::new(),
        }
    }

    #[test]
    fn one_test_per_problem_with_the_finding_that_failed_first() {
        let fit = Finding::new(
            "fit",
            "view default: Phong per vertex".into(),
            serde_json::json!({}),
        );
        let residual = Finding::new(
            "residual",
            "view coarse: the picture is not the Phong model".into(),
            serde_json::json!({}),
        );
        let sub = submission(vec![
            problem("Simple", Status::Pass, 1.0, vec![fit.clone()]),
            problem("Phong_a", Status::Fail, 0.0, vec![fit, residual]),
        ]);
        let json: serde_json::Value =
            serde_json::from_str(&gradescope_json(&class(vec![sub])).unwrap()).unwrap();
        assert_eq!(json["score"], 1.0);
        let tests = json["tests"].as_array().unwrap();
        assert_eq!(tests.len(), 2);
        assert_eq!(tests[1]["name"], "Phong_a");
        assert_eq!(
            (tests[1]["score"].as_f64(), tests[1]["max_score"].as_f64()),
            (Some(0.0), Some(1.0))
        );
        assert_eq!(tests[1]["status"], "failed");
        let output = tests[1]["output"].as_str().unwrap();
        assert_eq!(
            output,
            "fail\nview coarse: the picture is not the Phong model\n\
             [fit] view default: Phong per vertex"
        );
        assert!(tests.iter().all(|t| t["visibility"] == "visible"));
    }

    #[test]
    fn a_class_of_two_is_not_one_submission() {
        let two = class(vec![submission(Vec::new()), submission(Vec::new())]);
        assert!(gradescope_json(&two).is_none());
        assert!(gradescope_json(&class(Vec::new())).is_none());
    }
}
