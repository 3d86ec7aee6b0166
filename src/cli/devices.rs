//! `shadelab devices`: the Vulkan devices, whether each can run shadelab, and
//! which one `render` would pick and why.

use clap::Args;
use serde::Serialize;
use shadelab::exit;
use shadelab::gpu::device::{choose, list, DeviceSummary};
use shadelab::gpu::instance::Instance;
use std::process::ExitCode;

#[derive(Args, Debug)]
pub struct DevicesArgs {
    /// Print the list as JSON on stdout.
    #[arg(long)]
    pub json: bool,
}

#[derive(Serialize)]
struct Listing {
    devices: Vec<DeviceSummary>,
    picked: Option<usize>,
    reason: String,
}

pub fn run(args: DevicesArgs) -> anyhow::Result<ExitCode> {
    let instance = Instance::new(false)?;
    let devices: Vec<DeviceSummary> = list(&instance)?.into_iter().map(|(_, s)| s).collect();
    let (picked, reason) = match choose(&devices, None) {
        Ok(c) => (Some(c.index), c.reason),
        Err(e) => (None, e.to_string()),
    };
    if args.json {
        let listing = Listing {
            devices,
            picked,
            reason,
        };
        super::json::print(&listing)?;
    } else {
        for d in &devices {
            let mark = if Some(d.index) == picked { "*" } else { " " };
            outln!(
                "{mark} {}: {} ({}, Vulkan {}){}",
                d.index,
                d.name,
                d.kind.describe(),
                d.api_version,
                d.unusable
                    .as_ref()
                    .map(|u| format!(" - unusable: {u}"))
                    .unwrap_or_default()
            );
        }
        outln!("picked: {reason}");
    }
    Ok(ExitCode::from(if picked.is_some() {
        exit::OK
    } else {
        exit::NO_VULKAN
    }))
}
