//! `shadelab setup`: the Debian packages shadelab needs to be built and run
//! (`shadelab::packages`, from the `tools/packages.txt` built into the binary).
//!
//! Out: with `--print-apt`, the apt-get line alone (building and running),
//! for a script or a CI step; else each package shadelab needs to be built,
//! run and to open its viewer window, what it is for, whether dpkg has it
//! installed, and the line for those missing; exit 1 when one is missing.

use clap::Args;
use shadelab::exit;
use shadelab::packages::{self, Package};
use std::process::{Command, ExitCode};

#[derive(Args, Debug)]
pub struct SetupArgs {
    /// Print only the apt-get command that installs every package shadelab
    /// needs to be built and run (run it as root after `apt-get update`).
    #[arg(long)]
    pub print_apt: bool,
}

pub fn run(args: &SetupArgs) -> anyhow::Result<ExitCode> {
    let needed = packages::to_build_and_run();
    if args.print_apt {
        outln!("{}", packages::apt_line(&needed));
        return Ok(ExitCode::from(exit::OK));
    }
    let mut needed = needed;
    needed.extend(packages::for_the_viewer());
    let installed = installed(&needed);
    let mut missing: Vec<Package> = Vec::new();
    for (p, state) in needed.iter().zip(&installed) {
        let state = match state {
            Some(true) => "installed",
            Some(false) => {
                missing.push(*p);
                "missing"
            }
            None => "unknown",
        };
        outln!(
            "{:<24} {:<6} {:<9} {}",
            p.name,
            format!("{:?}", p.used_for).to_lowercase(),
            state,
            p.why
        );
    }
    if installed.iter().any(Option::is_none) {
        outln!("(dpkg-query did not answer: this may not be a Debian system)");
    } else if missing.is_empty() {
        outln!("every package shadelab needs is installed");
    } else {
        outln!(
            "to install the missing ones, as root: apt-get update && {}",
            packages::apt_line(&missing)
        );
    }
    Ok(ExitCode::from(if missing.is_empty() {
        exit::OK
    } else {
        exit::FAILURE
    }))
}

/// Whether dpkg has each package installed; `None` where dpkg-query cannot tell.
fn installed(packages: &[Package]) -> Vec<Option<bool>> {
    packages
        .iter()
        .map(|p| {
            let out = Command::new("dpkg-query")
                .args(["-W", "-f", "${Status}", p.name])
                .output()
                .ok()?;
            Some(String::from_utf8_lossy(&out.stdout).contains("install ok installed"))
        })
        .collect()
}
