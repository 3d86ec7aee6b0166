//! The `--script` commands, run between frames: each either acts at once or
//! waits for frames or a reload.
//!
//! In: the [`App`] with its script. Out: actions on the state, screenshots,
//! files written, and the viewer's failure when a step fails.

use super::*;

impl App {
    /// Runs script commands until one has to wait for frames or a reload.
    pub(super) fn step_script(&mut self, event_loop: &ActiveEventLoop) {
        loop {
            match self.waiting {
                Some(Waiting::Frames(0)) => self.waiting = None,
                Some(Waiting::Frames(_)) => return,
                Some(Waiting::Reload {
                    seen,
                    until,
                    timeout,
                }) => {
                    if self.reloads_done > seen && !self.awaiting_frame {
                        self.waiting = None;
                    } else if Instant::now() > until {
                        return self.fail(
                            event_loop,
                            ViewerError::Script(format!(
                                "wait-reload: no reload finished and drawn within {timeout:?}"
                            )),
                        );
                    } else {
                        return;
                    }
                }
                None => {}
            }
            let Some(command) = self.script.pop_front() else {
                return;
            };
            match command {
                Command::Frames(n) => self.waiting = Some(Waiting::Frames(n)),
                Command::Key { key, shift } => {
                    if let Some(a) = controls::action_for_key(key, shift) {
                        self.act(event_loop, a);
                    }
                }
                Command::Drag { dx, dy, shift } => {
                    self.act(event_loop, controls::action_for_drag(dx, dy, shift))
                }
                Command::Wheel(steps) => self.act(event_loop, controls::action_for_wheel(steps)),
                Command::Resize { width, height } => {
                    if let Some(w) = &self.window {
                        let _ = w.request_inner_size(PhysicalSize::new(width, height));
                    }
                }
                Command::Write(path) => {
                    if let Err(e) = self.screenshot(&path) {
                        return self.fail(event_loop, e);
                    }
                }
                Command::Copy { from, to } => {
                    let at = Instant::now();
                    if let Err(e) = std::fs::copy(&from, &to) {
                        return self.fail(
                            event_loop,
                            ViewerError::Script(format!(
                                "copy {} {}: {e}",
                                from.display(),
                                to.display()
                            )),
                        );
                    }
                    self.saved_at = Some(at);
                }
                Command::WaitReload(timeout) => {
                    self.waiting = Some(Waiting::Reload {
                        seen: self.reloads_done,
                        until: Instant::now() + timeout,
                        timeout,
                    })
                }
                Command::Title => println!("title: {}", self.state.title()),
                Command::Quit => {
                    event_loop.exit();
                    return;
                }
            }
            if self.failure.is_some() {
                return;
            }
        }
    }
}
