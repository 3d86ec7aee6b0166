//! `--json`: a command that takes it prints one document on every exit,
//! errors included, with the same top-level fields every time. A success
//! has `"error": null`; a failure (a usage error, a shader that does not
//! compile, a draw past its time limit, no device) has the command's other
//! fields as `null` and `error` with the class, the exit code, the message
//! and, for a shader, its diagnostics. Fields inside a document are present
//! on every run too, `null` where a value is absent.
//!
//! The field lists are here, one per command; `tests/json_documents.rs`
//! checks each against the document a real run prints.

use serde::Serialize;
use shadelab::ErrorClass;

/// Each command's top-level fields, but `error`.
pub const FIELDS: &[(&str, &[&str])] = &[
    (
        "render",
        &[
            "shader",
            "model",
            "output",
            "float",
            "width",
            "height",
            "msaa",
            "device",
            "compiler",
            "fallback_reason",
            "warnings",
            "compile_ms",
            "compile_cached",
            "startup_ms",
            "timings",
            "process_ms",
            "nan_pixels",
            "inf_pixels",
            "first_bad_pixel",
            "bound",
            "validation_messages",
        ],
    ),
    ("check", &["units", "errors", "warnings"]),
    ("compare", &["expected", "actual", "diff", "comparison"]),
    ("devices", &["devices", "picked", "reason"]),
    ("grade", &["submissions", "summary"]),
    ("shader-test", &["results", "summary"]),
    (
        "accuracy",
        &[
            "scene",
            "shader",
            "model",
            "device",
            "width",
            "height",
            "heat_map",
            "compared_pixels",
            "within_1_255",
            "within_4_255",
            "max_abs_error",
            "mean_abs_error",
            "psnr_db",
            "masked_pixels",
            "masked_edge_pixels",
            "masked_discontinuity_pixels",
            "non_finite_pixels",
            "worst_pixel",
            "meets_targets",
            "gpu_nan_pixels",
            "gpu_inf_pixels",
            "effects",
            "bound",
            "constants",
        ],
    ),
];

/// The fields of `command`'s document, when it takes `--json`.
pub fn fields(command: &str) -> Option<&'static [&'static str]> {
    FIELDS.iter().find(|(c, _)| *c == command).map(|(_, f)| *f)
}

/// The command named on a command line that clap refused, when `--json` is
/// on it: its first word that is a command taking `--json`, else the default
/// command (`render`).
pub fn requested_in_args(args: &[String]) -> Option<&'static str> {
    if !args.iter().any(|a| a == "--json") {
        return None;
    }
    let first = args.iter().skip(1).find(|a| !a.starts_with('-'));
    Some(
        first
            .and_then(|w| FIELDS.iter().find(|(c, _)| c == w))
            .map_or("render", |(c, _)| *c),
    )
}

/// A command's successful document as text, with `"error": null`.
pub fn document(document: &impl Serialize) -> anyhow::Result<String> {
    let mut value = serde_json::to_value(document)?;
    if let serde_json::Value::Object(map) = &mut value {
        map.insert("error".into(), serde_json::Value::Null);
    }
    Ok(serde_json::to_string_pretty(&value)?)
}

/// Prints a command's successful document, with `"error": null`.
pub fn print(document: &impl Serialize) -> anyhow::Result<()> {
    outln!("{}", self::document(document)?);
    Ok(())
}

/// What went wrong, as the `error` field says it.
#[derive(Serialize)]
pub struct Failure<'a> {
    pub class: &'static str,
    pub exit_code: u8,
    pub message: &'a str,
    /// A shader's diagnostics, each with its file, line and column; `null`
    /// for any other failure.
    pub diagnostics: Option<&'a [shadelab::compiler::Diagnostic]>,
}

/// The word for a class in `error.class`.
pub fn class_word(class: ErrorClass) -> &'static str {
    match class {
        ErrorClass::Usage => "usage",
        ErrorClass::Input => "input",
        ErrorClass::Shader => "shader",
        ErrorClass::Device => "device",
        ErrorClass::Internal => "internal",
    }
}

/// Prints the failure document of `command`: its fields as `null`, and
/// `error`. Standard output that cannot be written is not reported again
/// (the failure is already on standard error).
pub fn print_failure(command: &str, failure: &Failure) {
    let mut map = serde_json::Map::new();
    for field in fields(command).unwrap_or_default() {
        map.insert((*field).into(), serde_json::Value::Null);
    }
    map.insert(
        "error".into(),
        serde_json::to_value(failure).unwrap_or(serde_json::Value::Null),
    );
    if let Ok(text) = serde_json::to_string_pretty(&serde_json::Value::Object(map)) {
        let _ = super::write_stdout(format_args!("{text}\n"));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_command_of_a_refused_command_line_is_found() {
        let args = |a: &[&str]| a.iter().map(|s| s.to_string()).collect::<Vec<_>>();
        assert_eq!(
            requested_in_args(&args(&["shadelab", "grade", "--json", "--bogus"])),
            Some("grade")
        );
        assert_eq!(
            requested_in_args(&args(&["shadelab", "phong_b", "--json", "--size", "0x0"])),
            Some("render")
        );
        assert_eq!(
            requested_in_args(&args(&["shadelab", "check", "--bogus"])),
            None
        );
    }
}
