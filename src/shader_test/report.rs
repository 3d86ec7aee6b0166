//! [`FileResult`]s -> what `shader-test` prints and writes: per file the line
//! piglit's framework reads (`PIGLIT: {"result": "pass"}`), the summary line,
//! the `--json` document and the `--junit` XML.
//!
//! In: results. Out: text. The `--json` shape is a contract, built in one
//! place ([`json`]): `{"results": [{"file", "result", "message", "seconds",
//! "compiler", "fallback_reason"}], "summary": {"pass", "fail", "skip",
//! "drawn": {"naga", "glslang"}}}`. The JUnit report is quick-junit's (one
//! test suite, one test case per file, a failure or skip with its message,
//! the compiler that drew it as a property). A file drawn from glslang's
//! SPIR-V says so in the text too, with the reason.

use std::time::Duration;

use quick_junit::{NonSuccessKind, Report, TestCase, TestCaseStatus, TestSuite};

use super::{FileResult, Verdict};
use crate::compiler::{CompilerKind, DrawnBy};

/// How many files came to each verdict, and whose SPIR-V drew them.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct Summary {
    pub pass: usize,
    pub fail: usize,
    pub skip: usize,
    pub drawn: DrawnBy,
}

impl Summary {
    pub fn of(results: &[FileResult]) -> Summary {
        let count = |v| results.iter().filter(|r| r.result == v).count();
        let mut drawn = DrawnBy::default();
        results.iter().for_each(|r| drawn.count(r.compiler));
        Summary {
            pass: count(Verdict::Pass),
            fail: count(Verdict::Fail),
            skip: count(Verdict::Skip),
            drawn,
        }
    }

    /// The line under the summary: whose SPIR-V drew the files, when any
    /// was drawn.
    pub fn drawn_line(&self) -> Option<String> {
        (self.drawn.naga + self.drawn.glslang > 0).then(|| self.drawn.to_string())
    }
}

impl std::fmt::Display for Summary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} passed, {} failed, {} skipped",
            self.pass, self.fail, self.skip
        )
    }
}

/// One file as printed: its path, piglit's line, and the message indented.
pub fn piglit_lines(r: &FileResult) -> String {
    let mut out = format!(
        "{}\nPIGLIT: {{\"result\": \"{}\"}}\n",
        r.file.display(),
        r.result.name()
    );
    if let Some(m) = &r.message {
        for line in m.lines() {
            out.push_str("  ");
            out.push_str(line);
            out.push('\n');
        }
    }
    if r.compiler == Some(CompilerKind::Glslang) {
        let why = r.fallback_reason.as_deref().unwrap_or("no reason given");
        out.push_str(&format!("  drawn from glslang's SPIR-V: {why}\n"));
    }
    out
}

/// The `--json` document.
pub fn json(results: &[FileResult]) -> serde_json::Value {
    serde_json::json!({
        "results": results,
        "summary": Summary::of(results),
    })
}

/// The `--junit` XML.
pub fn junit(results: &[FileResult]) -> Result<String, String> {
    let mut suite = TestSuite::new("shader-test");
    for r in results {
        let mut status = match r.result {
            Verdict::Pass => TestCaseStatus::success(),
            Verdict::Fail => TestCaseStatus::non_success(NonSuccessKind::Failure),
            Verdict::Skip => TestCaseStatus::skipped(),
        };
        if let Some(m) = &r.message {
            status.set_message(m.lines().next().unwrap_or_default().to_string());
            if r.result == Verdict::Fail {
                status.set_description(m.clone());
            }
        }
        let mut case = TestCase::new(r.file.display().to_string(), status);
        case.set_time(Duration::from_secs_f64(r.seconds.max(0.0)));
        if let Some(k) = r.compiler {
            case.add_property(("compiler", k.name()));
            if let Some(why) = &r.fallback_reason {
                case.add_property(("fallback_reason", why.as_str()));
            }
        }
        suite.add_test_case(case);
    }
    let mut report = Report::new("shadelab shader-test");
    report.add_test_suite(suite);
    report.to_string().map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    fn results() -> Vec<FileResult> {
        let r = |f: &str, result, message: Option<&str>, compiler| FileResult {
            file: PathBuf::from(f),
            result,
            message: message.map(String::from),
            seconds: 0.25,
            compiler,
            fallback_reason: (compiler == Some(CompilerKind::Glslang))
                .then(|| "naga cannot compile this shader".to_string()),
        };
        vec![
            r(
                "a.shader_test",
                Verdict::Pass,
                None,
                Some(CompilerKind::Naga),
            ),
            r(
                "b.shader_test",
                Verdict::Fail,
                Some("line 9: probe at (0, 0): expected 0 1 0 1, observed 1 0 0 1"),
                Some(CompilerKind::Glslang),
            ),
            r(
                "c.shader_test",
                Verdict::Skip,
                Some("requires GL_ARB_foo"),
                None,
            ),
        ]
    }

    #[test]
    fn the_json_contract() {
        let v = json(&results());
        assert_eq!(
            v["summary"],
            serde_json::json!({"pass": 1, "fail": 1, "skip": 1, "drawn": {"naga": 1, "glslang": 1}})
        );
        let b = &v["results"][1];
        assert_eq!(b["file"], "b.shader_test");
        assert_eq!(b["result"], "fail");
        assert!(b["message"].as_str().unwrap().starts_with("line 9"));
        assert_eq!(b["seconds"], 0.25);
        assert_eq!(v["results"][0]["message"], serde_json::Value::Null);
        assert_eq!(v["results"][0]["compiler"], "naga");
        assert_eq!(b["compiler"], "glslang");
        assert_eq!(b["fallback_reason"], "naga cannot compile this shader");
        // Nothing drawn: the fields are there, and null.
        assert_eq!(v["results"][2]["compiler"], serde_json::Value::Null);
        let keys: Vec<_> = b.as_object().unwrap().keys().cloned().collect();
        assert_eq!(keys.len(), 6, "{keys:?}");
    }

    #[test]
    fn piglit_line_and_summary() {
        let text = piglit_lines(&results()[1]);
        assert!(
            text.contains("\nPIGLIT: {\"result\": \"fail\"}\n  line 9"),
            "{text}"
        );
        let piglit_json = text
            .lines()
            .nth(1)
            .unwrap()
            .strip_prefix("PIGLIT: ")
            .unwrap();
        assert!(serde_json::from_str::<serde_json::Value>(piglit_json).is_ok());
        assert!(
            text.ends_with("  drawn from glslang's SPIR-V: naga cannot compile this shader\n"),
            "{text}"
        );
        assert!(!piglit_lines(&results()[0]).contains("drawn from"));
        assert_eq!(
            Summary::of(&results()).drawn_line().unwrap(),
            "drawn from naga's SPIR-V: 1, from glslang's: 1"
        );
        assert_eq!(
            Summary::of(&results()).to_string(),
            "1 passed, 1 failed, 1 skipped"
        );
    }

    #[test]
    fn junit_has_a_case_per_file() {
        let xml = junit(&results()).unwrap();
        assert_eq!(xml.matches("<testcase").count(), 3);
        assert!(
            xml.contains("<failure") && xml.contains("<skipped"),
            "{xml}"
        );
        assert!(
            xml.contains(r#"<property name="compiler" value="naga"/>"#)
                && xml.contains(r#"<property name="compiler" value="glslang"/>"#),
            "{xml}"
        );
    }
}
