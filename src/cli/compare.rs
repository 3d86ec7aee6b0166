//! `shadelab compare EXPECTED ACTUAL`: the flags, and the verdict as an exit code
//! (0 within tolerance, 1 outside, 2 for unreadable or mismatched images).

use anyhow::Context;
use clap::Args;
use shadelab::compare::{compare_images, difference_image, Image, Tolerance};
use shadelab::output::{check_outputs, Format, Output};
use shadelab::{exit, UsageError};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Args, Debug)]
pub struct CompareArgs {
    /// The reference image (PNG or EXR).
    expected: PathBuf,
    /// The image to check against it (PNG or EXR, the same size).
    actual: PathBuf,
    /// Write a difference image here (PNG): over-tolerance pixels in red to white,
    /// the rest the expected image in dim grey.
    #[arg(long, value_name = "PNG")]
    diff: Option<PathBuf>,
    /// The largest per-channel difference that counts as equal, in [0, 1] units or
    /// as N/255.
    #[arg(long, value_name = "T", default_value = "2/255", value_parser = parse_tolerance)]
    tolerance: f32,
    /// The fraction of pixels (0 to 1) allowed over the tolerance.
    #[arg(long = "max-fraction", value_name = "F", default_value = "0", value_parser = parse_fraction)]
    max_fraction: f32,
    /// Judge alpha too. By default only colour counts: the f64 reference
    /// writes coverage in alpha and a render writes 1.
    #[arg(long)]
    alpha: bool,
    /// Print the numbers as JSON on stdout.
    #[arg(long)]
    pub json: bool,
}

/// `0.01`, or `2/255` for two 8-bit steps.
fn parse_tolerance(text: &str) -> Result<f32, String> {
    let value = match text.split_once('/') {
        Some((n, d)) => {
            let n: f32 = n
                .trim()
                .parse()
                .map_err(|_| format!("`{n}` is not a number"))?;
            let d: f32 = d
                .trim()
                .parse()
                .map_err(|_| format!("`{d}` is not a number"))?;
            if d == 0.0 {
                return Err("division by zero".to_string());
            }
            n / d
        }
        None => text
            .trim()
            .parse()
            .map_err(|_| format!("`{text}` is not a number (write e.g. 0.01 or 2/255)"))?,
    };
    if value.is_finite() && (0.0..=1.0).contains(&value) {
        Ok(value)
    } else {
        Err(format!("{value} is outside 0..=1"))
    }
}

fn parse_fraction(text: &str) -> Result<f32, String> {
    let value: f32 = text
        .trim()
        .parse()
        .map_err(|_| format!("`{text}` is not a number"))?;
    if (0.0..=1.0).contains(&value) {
        Ok(value)
    } else {
        Err(format!("{value} is outside 0..=1"))
    }
}

pub fn run(args: CompareArgs) -> anyhow::Result<ExitCode> {
    let tol = Tolerance {
        per_channel: args.tolerance,
        max_fraction_over: args.max_fraction,
        alpha: args.alpha,
    };
    // Unreadable or mismatched images are exit 2, like a usage mistake: there is
    // no verdict to give.
    if let Some(diff) = &args.diff {
        check_outputs(
            &[Output::file("--diff", diff, Format::Png)],
            &[&args.expected, &args.actual],
        )?;
    }
    let load = |path: &PathBuf| Image::load(path).map_err(|e| UsageError(e.to_string()));
    let expected = load(&args.expected)?;
    let actual = load(&args.actual)?;
    let comparison = compare_images(&expected, &actual, &tol).map_err(|e| {
        UsageError(format!(
            "{} and {}: {e}",
            args.expected.display(),
            args.actual.display()
        ))
    })?;
    if let Some(diff) = &args.diff {
        difference_image(&expected, &actual, &tol)?
            .save_png(diff)
            .context("writing the difference image")?;
    }
    if args.json {
        let record = serde_json::json!({
            "expected": args.expected,
            "actual": args.actual,
            "diff": args.diff,
            "comparison": comparison,
        });
        super::json::print(&record)?;
    } else {
        outln!("{}", comparison.summary());
        if let Some(diff) = &args.diff {
            outln!("difference image: {}", diff.display());
        }
    }
    Ok(ExitCode::from(if comparison.within {
        exit::OK
    } else {
        exit::FAILURE
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tolerances_parse_as_fractions_or_steps_of_255() {
        assert_eq!(parse_tolerance("0.5"), Ok(0.5));
        assert_eq!(parse_tolerance("2/255"), Ok(2.0 / 255.0));
        assert!(parse_tolerance("2/0").is_err());
        assert!(parse_tolerance("1.5").is_err());
        assert!(parse_tolerance("-0.1").is_err());
        assert!(parse_tolerance("nan").is_err());
        assert!(parse_tolerance("abc").is_err());
        assert!(parse_fraction("1.01").is_err());
        assert_eq!(parse_fraction("0.25"), Ok(0.25));
    }
}
