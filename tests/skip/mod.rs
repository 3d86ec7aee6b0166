//! A test that needs a tool this machine lacks says so in its output instead of
//! passing in silence; under CI (`CI=true`, which `.ci/run` runs with), where
//! `tools/setup` has installed every such tool, a missing one is a failure.

/// Reports that `what` is missing (`hint` says what installs it) and returns
/// `false`, or panics under CI.
pub fn missing(what: &str, hint: &str) -> bool {
    if std::env::var("CI").is_ok_and(|v| v == "true") {
        panic!("{what} is missing under CI, where {hint}");
    }
    eprintln!("SKIPPED: {what} is missing ({hint})");
    false
}
