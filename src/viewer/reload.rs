//! Live reload: watching the pair's two files and debouncing the bursts of events
//! one save makes.
//!
//! In: the paths of the vertex and fragment file, and a wake-up callback (the
//! window's event-loop proxy). Out: a channel of change instants, drained by the
//! window into a [`Debounce`] that says when the burst is over and the pair can be
//! recompiled. Refuses: folders that cannot be watched (an error naming them).
//!
//! The folders are watched, not the files, because editors often save by writing
//! a new file and renaming it over the old one, which a watch on the old file's
//! inode would not see.

use notify::event::{AccessKind, AccessMode, ModifyKind, RenameMode};
use notify::{EventKind, RecursiveMode, Watcher};
use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::sync::mpsc::{channel, Receiver};
use std::time::{Duration, Instant};

/// How long the files must be quiet before a reload starts: long enough to
/// cover an editor's truncate-write-rename (a few milliseconds: the events of one
/// save arrive together), short enough to leave most of the 100 ms budget from
/// save to new frame to the compile and the frame itself.
pub const DEBOUNCE: Duration = Duration::from_millis(20);

/// The quiet time after an event that says the file is whole: closed after
/// writing (inotify's IN_CLOSE_WRITE) or renamed into place. Only the events of
/// the same save that arrive together are waited for.
pub const SETTLE_AFTER_CLOSE: Duration = Duration::from_millis(2);

/// One file event that concerns the pair.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Change {
    pub at: Instant,
    /// The file is whole: closed after a write, or renamed over the old one.
    pub complete: bool,
}

#[derive(Debug, thiserror::Error)]
pub enum ReloadError {
    #[error("cannot watch {path} for changes: {source}")]
    Watch {
        path: PathBuf,
        source: notify::Error,
    },
}

/// Coalesces change events: due `delay` after the last one, or only
/// [`SETTLE_AFTER_CLOSE`] after it when the last one said the file is whole.
#[derive(Debug, Clone)]
pub struct Debounce {
    delay: Duration,
    first: Option<Instant>,
    last: Option<Change>,
}

impl Debounce {
    pub fn new(delay: Duration) -> Self {
        Debounce {
            delay,
            first: None,
            last: None,
        }
    }

    /// A change happened.
    pub fn touch(&mut self, change: Change) {
        self.first = Some(self.first.map_or(change.at, |f| f.min(change.at)));
        if self.last.is_none_or(|l| change.at >= l.at) {
            self.last = Some(change);
        }
    }

    /// When the pending burst will be over; `None` when nothing is pending.
    pub fn deadline(&self) -> Option<Instant> {
        self.last.map(|l| {
            l.at + if l.complete {
                SETTLE_AFTER_CLOSE.min(self.delay)
            } else {
                self.delay
            }
        })
    }

    /// When the burst is over at `now`: clears it and returns the instant of its
    /// first event (where the save-to-frame latency starts).
    pub fn take_due(&mut self, now: Instant) -> Option<Instant> {
        match self.deadline() {
            Some(d) if now >= d => {
                self.last = None;
                self.first.take()
            }
            _ => None,
        }
    }
}

/// Watches the folders of a pair's files and reports changes to those files.
pub struct PairWatcher {
    // Held for its Drop: dropping it stops the watch thread.
    _watcher: notify::RecommendedWatcher,
    changes: Receiver<Change>,
}

impl PairWatcher {
    /// Starts watching `files`; `wake` is called (from the watch thread) after
    /// each change is queued.
    pub fn new(
        files: &[&Path],
        wake: impl Fn() + Send + 'static,
    ) -> Result<PairWatcher, ReloadError> {
        let targets: Vec<(PathBuf, OsString)> = files
            .iter()
            .filter_map(|f| Some((folder_of(f), f.file_name()?.to_owned())))
            .collect();
        let (tx, changes) = channel();
        let wanted = targets.clone();
        let mut watcher = notify::recommended_watcher(move |res: notify::Result<notify::Event>| {
            let Ok(event) = res else { return };
            let complete = match event.kind {
                EventKind::Access(AccessKind::Close(AccessMode::Write)) => true,
                EventKind::Modify(ModifyKind::Name(RenameMode::To | RenameMode::Both)) => true,
                // Opening and reading change nothing.
                EventKind::Access(_) => return,
                _ => false,
            };
            let hit = event.paths.iter().any(|p| {
                wanted.iter().any(|(dir, name)| {
                    p.file_name() == Some(name.as_os_str())
                        && p.parent().map(canonical).as_deref() == Some(dir.as_path())
                })
            });
            let change = Change {
                at: Instant::now(),
                complete,
            };
            if hit && tx.send(change).is_ok() {
                wake();
            }
        })
        .map_err(|source| ReloadError::Watch {
            path: files.first().map(|p| p.to_path_buf()).unwrap_or_default(),
            source,
        })?;
        let mut folders: Vec<&PathBuf> = targets.iter().map(|(d, _)| d).collect();
        folders.dedup();
        for dir in folders {
            watcher
                .watch(dir, RecursiveMode::NonRecursive)
                .map_err(|source| ReloadError::Watch {
                    path: dir.clone(),
                    source,
                })?;
        }
        Ok(PairWatcher {
            _watcher: watcher,
            changes,
        })
    }

    /// Moves the changes seen so far into `debounce`.
    pub fn drain_into(&self, debounce: &mut Debounce) {
        for change in self.changes.try_iter() {
            debounce.touch(change);
        }
    }
}

/// The canonical folder of a file, so events (which carry absolute paths) and
/// the paths the user typed compare equal.
fn folder_of(file: &Path) -> PathBuf {
    match file.parent() {
        Some(p) if !p.as_os_str().is_empty() => canonical(p),
        _ => canonical(Path::new(".")),
    }
}

fn canonical(dir: &Path) -> PathBuf {
    dir.canonicalize().unwrap_or_else(|_| dir.to_path_buf())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicUsize, Ordering};
    use std::sync::Arc;

    fn change(at: Instant, complete: bool) -> Change {
        Change { at, complete }
    }

    #[test]
    fn debounce_waits_for_the_burst_to_end() {
        let t0 = Instant::now();
        let ms = Duration::from_millis;
        let mut d = Debounce::new(ms(50));
        assert_eq!(d.take_due(t0), None);
        d.touch(change(t0, false));
        d.touch(change(t0 + ms(30), false));
        assert_eq!(d.deadline(), Some(t0 + ms(80)));
        assert_eq!(d.take_due(t0 + ms(60)), None, "quiet for only 30 ms");
        assert_eq!(
            d.take_due(t0 + ms(80)),
            Some(t0),
            "latency counts from the first"
        );
        assert_eq!(d.deadline(), None);
        assert_eq!(d.take_due(t0 + ms(200)), None, "fires once per burst");
    }

    #[test]
    fn a_closed_or_renamed_file_needs_only_a_short_settle() {
        let t0 = Instant::now();
        let ms = Duration::from_millis;
        let mut d = Debounce::new(ms(50));
        d.touch(change(t0, false));
        d.touch(change(t0 + ms(1), true));
        assert_eq!(d.deadline(), Some(t0 + ms(1) + SETTLE_AFTER_CLOSE));
        // A write after the close (another save) waits the whole delay again.
        d.touch(change(t0 + ms(2), false));
        assert_eq!(d.deadline(), Some(t0 + ms(52)));
        // An event delivered late does not move the deadline back.
        d.touch(change(t0 + ms(1), true));
        assert_eq!(d.deadline(), Some(t0 + ms(52)));
        assert_eq!(d.take_due(t0 + ms(52)), Some(t0));
    }

    #[test]
    fn watcher_sees_writes_and_renames_onto_the_pair_but_not_other_files() {
        let dir = tempfile::tempdir().unwrap();
        let vs = dir.path().join("vsA.txt");
        let fs = dir.path().join("fsA.txt");
        std::fs::write(&vs, "v").unwrap();
        std::fs::write(&fs, "f").unwrap();
        let wakes = Arc::new(AtomicUsize::new(0));
        let w = wakes.clone();
        let watcher = PairWatcher::new(&[&vs, &fs], move || {
            w.fetch_add(1, Ordering::SeqCst);
        })
        .unwrap();
        let settle = || std::thread::sleep(Duration::from_millis(150));
        let drained = |watcher: &PairWatcher| {
            let mut d = Debounce::new(Duration::from_secs(60));
            watcher.drain_into(&mut d);
            d
        };
        let pending = |watcher: &PairWatcher| drained(watcher).deadline().is_some();

        std::fs::write(dir.path().join("other.txt"), "x").unwrap();
        settle();
        assert!(
            !pending(&watcher),
            "a file outside the pair reloads nothing"
        );

        let before = Instant::now();
        std::fs::write(&fs, "f2").unwrap();
        settle();
        let d = drained(&watcher);
        let due = d.deadline().expect("a write to the fragment file");
        assert!(
            due < before + Duration::from_secs(1),
            "the write ends with the file closed, so only a short settle is due"
        );
        assert!(wakes.load(Ordering::SeqCst) > 0);

        let tmp = dir.path().join("vsA.txt.swp");
        std::fs::write(&tmp, "v2").unwrap();
        settle();
        assert!(!pending(&watcher), "the editor's temporary file");
        let before = Instant::now();
        std::fs::rename(&tmp, &vs).unwrap();
        settle();
        let due = drained(&watcher)
            .deadline()
            .expect("a rename over the vertex file");
        assert!(
            due < before + Duration::from_secs(1),
            "a file renamed into place is whole"
        );
    }

    #[test]
    fn an_unwatchable_folder_is_an_error_naming_it() {
        let err = PairWatcher::new(&[Path::new("/nonexistent-dir/vsA.txt")], || {})
            .err()
            .unwrap()
            .to_string();
        assert!(err.contains("/nonexistent-dir"), "{err}");
    }
}
