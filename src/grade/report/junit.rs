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
            suite.add_test_case(case);
            report.add_test_suite(suite);
            continue;
        }
        for p in &sub.problems {
            let text: Vec<String> = p
                .findings
                .iter()
                .map(|f| format!("[{}] {}", f.kind, f.message))
                .chain(p.diagnostics.clone())
                .collect();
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
                    s.set_message(
                        p.findings
                            .first()
                            .map(|f| f.message.clone())
                            .unwrap_or_default(),
                    );
                    s.set_description(text.join("\n"));
                    s
                }
            };
            let mut case = TestCase::new(p.problem, status);
            case.set_classname(sub.name.as_str());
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
