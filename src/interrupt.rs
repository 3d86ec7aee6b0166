//! Interrupted runs leave nothing behind: every temporary file or folder an
//! output is staged in is tracked while it exists, and SIGINT or SIGTERM
//! removes what is tracked and ends the process with 128 + the signal (130,
//! 143), as a shell reports a command killed by it.
//!
//! In: [`install`] once at start (the `shadelab` binary); [`track`] for each
//! temporary path, the returned guard untracks it when the file is renamed
//! into place or dropped. Out: on a signal, the tracked paths removed.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

static TRACKED: Mutex<BTreeMap<u64, PathBuf>> = Mutex::new(BTreeMap::new());
static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

/// A temporary path being written; untracked when dropped.
#[derive(Debug)]
pub struct Tracked(u64);

impl Drop for Tracked {
    fn drop(&mut self) {
        if let Ok(mut t) = TRACKED.lock() {
            t.remove(&self.0);
        }
    }
}

/// Tracks `path` (a file or a folder) until the guard is dropped.
pub fn track(path: &Path) -> Tracked {
    let id = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    if let Ok(mut t) = TRACKED.lock() {
        t.insert(id, path.to_path_buf());
    }
    Tracked(id)
}

/// What is tracked now (for tests).
pub fn tracked() -> Vec<PathBuf> {
    TRACKED
        .lock()
        .map(|t| t.values().cloned().collect())
        .unwrap_or_default()
}

/// Removes every tracked path.
fn remove_tracked() {
    // A signal that arrives while another thread holds the lock still
    // cleans up: the lock is only ever held for one map operation.
    let paths = match TRACKED.lock() {
        Ok(t) => t.values().cloned().collect::<Vec<_>>(),
        Err(poisoned) => poisoned.into_inner().values().cloned().collect(),
    };
    for path in paths {
        let _ = if path.is_dir() {
            std::fs::remove_dir_all(&path)
        } else {
            std::fs::remove_file(&path)
        };
    }
}

/// Installs the handler: a thread waits for SIGINT or SIGTERM, removes what
/// is tracked and ends the process. Returns false where it cannot (the
/// signals then keep their default action).
pub fn install() -> bool {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM]) else {
        return false;
    };
    std::thread::Builder::new()
        .name("signals".into())
        .spawn(move || {
            if let Some(signal) = signals.forever().next() {
                remove_tracked();
                // Ends at once, without running the other threads' teardown
                // (a draw in flight, a device being destroyed).
                signal_hook::low_level::exit(128 + signal);
            }
        })
        .is_ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_guard_untracks_its_path() {
        let dir = tempfile::tempdir().unwrap();
        let a = dir.path().join("a.tmp");
        let guard = track(&a);
        assert!(tracked().contains(&a));
        drop(guard);
        assert!(!tracked().contains(&a));
    }

    #[test]
    fn removal_takes_files_and_folders() {
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("f.tmp");
        let d = dir.path().join("d.tmp");
        std::fs::write(&f, b"x").unwrap();
        std::fs::create_dir(&d).unwrap();
        std::fs::write(d.join("inner"), b"y").unwrap();
        let (_g1, _g2) = (track(&f), track(&d));
        remove_tracked();
        assert!(!f.exists() && !d.exists());
    }
}
