//! `shadelab devices` on this machine's Vulkan (lavapipe in CI).

use std::process::Command;

#[test]
fn devices_lists_lavapipe_and_says_which_is_picked() {
    let out = Command::new(env!("CARGO_BIN_EXE_shadelab"))
        .args(["devices", "--json"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let devices = v["devices"].as_array().unwrap();
    assert!(!devices.is_empty());
    let picked = v["picked"].as_u64().expect("a device is picked") as usize;
    assert!(devices[picked]["unusable"].is_null());
    assert!(v["reason"].as_str().unwrap().contains("preferred kind"));

    let text = Command::new(env!("CARGO_BIN_EXE_shadelab"))
        .arg("devices")
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&text.stdout);
    assert!(text.contains(&format!("* {picked}:")), "{text}");
}
