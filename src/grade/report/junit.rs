//! JUnit XML: one testsuite per submission, one testcase per problem, failures
//! carrying the findings, so GitHub, GitLab and Jenkins show them. Written with
//! `quick-junit` (the writer nextest uses), which escapes the students' text.

use crate::grade::{ClassReport, Status};
use quick_junit::{NonSuccessKind, Report, TestCase, TestCaseStatus, TestSuite};

/// The class as JUnit XML text.
pub fn junit_xml(class: &ClassReport) -> String {
    let mut report = Report::new("shadelab grade");
    for sub in &class.submissions {
        let mut suite = TestSuite::new(sub.name.as_str());
        if sub.without_shaders() {
            // One failure saying where the files were looked for, not one
            // `missing` per problem.
            let message = sub
                .findings
                .iter()
                .map(|f| f.message.clone())
                .collect::<Vec<_>>();
            let mut s = TestCaseStatus::non_success(NonSuccessKind::Failure);
            s.set_type("missing");
            s.set_message(message.join("; "));
            let mut case = TestCase::new("shader files", s);
            case.set_classname(sub.name.as_str());
            case.set_time(std::time::Duration::ZERO);
            suite.add_test_case(case);
            report.add_test_suite(suite);
            continue;
        }
        for p in &sub.problems {
            let status = match p.status {
                Status::Pass => TestCaseStatus::success(),
                other => {
                    let kind = if matches!(other, Status::Fail | Status::Missing) {
                        NonSuccessKind::Failure
                    } else {
                        NonSuccessKind::Error
                    };
                    let mut s = TestCaseStatus::non_success(kind);
                    s.set_type(format!("{other:?}").to_lowercase());
                    // The finding that failed, not a passing view's `fit`.
                    s.set_message(p.headline().map(|f| f.message.clone()).unwrap_or_default());
                    s.set_description(p.detail_lines().join("\n"));
                    s
                }
            };
            let mut case = TestCase::new(p.problem, status);
            case.set_classname(sub.name.as_str());
            case.set_time(std::time::Duration::from_secs_f64(p.seconds.max(0.0)));
            if let Some(k) = p.compiler {
                case.add_property(("compiler", k.name()));
                if let Some(why) = &p.fallback_reason {
                    case.add_property(("fallback_reason", why.as_str()));
                }
            }
            suite.add_test_case(case);
        }
        report.add_test_suite(suite);
    }
    report
        .to_string()
        .unwrap_or_else(|e| format!("<!-- {e} -->"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grade::{Finding, ProblemReport, Status, SubmissionReport, Summary};

    #[test]
    fn a_failure_is_headed_by_the_finding_that_failed_and_every_case_has_its_time() {
        let problem = ProblemReport {
            problem: "Phong_a",
            status: Status::Fail,
            points: 0.0,
            max_points: 1.0,
            // A passing view's fit comes first, the failing view's after it.
            findings: vec![
                Finding::plain("fit", "view default: Phong per vertex"),
                Finding::plain(
                    "residual",
                    "view coarse: the picture is not the Phong model",
                ),
            ],
            views: Vec::new(),
            diagnostics: None,
            compiler: None,
            fallback_reason: None,
            seconds: 1.25,
        };
        let class = ClassReport {
            submissions: vec![SubmissionReport {
                name: "amy".into(),
                page: "amy".into(),
                path: "amy".into(),
                points: 0.0,
                max_points: 1.0,
                problems: vec![problem],
                findings: Vec::new(),
            }],
            summary: Summary::default(),
        };
        let xml = junit_xml(&class);
        assert!(
            xml.contains(r#"message="view coarse: the picture is not the Phong model""#),
            "{xml}"
        );
        assert!(xml.contains(r#"time="1.250""#), "{xml}");
    }
}
