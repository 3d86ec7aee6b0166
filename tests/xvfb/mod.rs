//! A private X server (Xvfb) for the tests that open a window: each test starts
//! its own on a free display; without Xvfb the test says so and skips, and
//! under CI it fails (`skip::missing`).

use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};

/// A private X server, stopped when dropped.
pub struct Xvfb {
    child: Child,
    pub display: String,
}

impl Xvfb {
    /// Starts Xvfb on a free display, or `None` (with the reason printed) when
    /// it is not installed.
    pub fn start() -> Option<Xvfb> {
        let found = Command::new("sh")
            .args(["-c", "command -v Xvfb"])
            .output()
            .map(|o| o.status.success())
            .unwrap_or(false);
        if !found {
            super::skip::missing("Xvfb", "tools/setup installs the xvfb package");
            return None;
        }
        // -displayfd: the server picks a free display and writes its number.
        let mut child = Command::new("Xvfb")
            .args([
                "-displayfd",
                "1",
                "-screen",
                "0",
                "1280x1024x24",
                "-nolisten",
                "tcp",
            ])
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("Xvfb is installed but does not start");
        let mut line = String::new();
        BufReader::new(child.stdout.take().unwrap())
            .read_line(&mut line)
            .expect("Xvfb prints its display number");
        let number = line.trim();
        assert!(!number.is_empty(), "Xvfb did not report a display");
        Some(Xvfb {
            child,
            display: format!(":{number}"),
        })
    }
}

impl Drop for Xvfb {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}
