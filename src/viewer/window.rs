//! The window: a winit 0.30 application that owns the GPU objects, turns window
//! events and script commands into [`Action`]s for the [`ViewerState`], and draws
//! one frame per redraw.
//!
//! In: a [`ViewerConfig`]. Out: frames presented to the window, screenshots, the
//! reload diagnostics in the terminal, and a [`ViewerOutcome`] when the window
//! closes. Refuses: a display that cannot open a window ([`ViewerError::NoDisplay`],
//! so the default command can fall back to a PNG), a failing script step. A frame
//! past `--timeout` is not a refusal: its device and window are abandoned and the
//! viewer goes on in new ones (`App::recover`).

use std::collections::VecDeque;
use std::sync::Arc;
use std::time::{Duration, Instant};

use winit::application::ApplicationHandler;
use winit::dpi::{PhysicalPosition, PhysicalSize};
use winit::event::{ElementState, KeyEvent, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop, EventLoopProxy};
use winit::keyboard::{Key as WinitKey, NamedKey};
use winit::window::{Window, WindowId};

use super::controls::{self, Action, Key};
use super::reload::{Debounce, PairWatcher, DEBOUNCE};
use super::script::Command;
use super::{Effect, ViewerConfig, ViewerError, ViewerOutcome, ViewerState};
use crate::gpu::instance::Instance;
use crate::gpu::GpuError;
use crate::render::RenderError;

mod recovery;
mod script_steps;

/// Woken from the file-watch thread.
#[derive(Debug, Clone, Copy)]
enum Wake {
    FileChanged,
}

/// winit's message without the place in winit's own source it was raised
/// (`os error at .../winit-0.30/src/...rs:765: neither WAYLAND_DISPLAY ...`):
/// the student needs the reason, not a path into a dependency.
fn no_display(e: &dyn std::fmt::Display) -> ViewerError {
    let text = e.to_string();
    let reason = match text.split_once(".rs:") {
        Some((_, rest)) => rest
            .split_once(": ")
            .map_or(rest, |(_, reason)| reason)
            .to_string(),
        None => text,
    };
    ViewerError::NoDisplay(reason)
}

thread_local! {
    /// Set while [`window_size`] asks winit, so that the panic hook stays
    /// quiet about the panic it catches.
    static ASKING_SIZE: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// The window's inner size, or `None` when the window is gone: destroyed
/// under the viewer (`xdotool windowclose`, a crashed window manager), winit's
/// X11 back end panics asking for its geometry instead of reporting it.
fn window_size(w: &Window) -> Option<PhysicalSize<u32>> {
    static QUIET_HOOK: std::sync::Once = std::sync::Once::new();
    QUIET_HOOK.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if !ASKING_SIZE.with(|a| a.get()) {
                previous(info);
            }
        }));
    });
    ASKING_SIZE.with(|a| a.set(true));
    let size = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| w.inner_size()));
    ASKING_SIZE.with(|a| a.set(false));
    size.ok()
}

/// A frame slower than this is said on the terminal.
const SLOW_FRAME: Duration = Duration::from_secs(1);

/// Runs the viewer until the window closes, `--frames` are drawn or the script
/// quits.
pub fn run(config: ViewerConfig) -> Result<ViewerOutcome, ViewerError> {
    let event_loop = EventLoop::<Wake>::with_user_event()
        .build()
        .map_err(|e| no_display(&e))?;
    event_loop.set_control_flow(ControlFlow::Poll);
    let proxy = event_loop.create_proxy();
    let mut app = App::new(config, proxy);
    event_loop.run_app(&mut app).map_err(|e| no_display(&e))?;
    app.finish()
}

/// A script step in progress.
#[derive(Debug, Clone, Copy)]
enum Waiting {
    Frames(u32),
    Reload {
        seen: u64,
        until: Instant,
        timeout: Duration,
    },
}

struct App {
    config: ViewerConfig,
    state: ViewerState,
    proxy: EventLoopProxy<Wake>,
    // Field order is drop order: GPU objects that draw into the window go before
    // the window itself.
    gpu: Option<super::present::WindowGpu>,
    window: Option<Arc<Window>>,
    watcher: Option<PairWatcher>,
    debounce: Debounce,
    script: VecDeque<Command>,
    waiting: Option<Waiting>,
    frames_drawn: u64,
    reloads_done: u64,
    /// When a scripted `copy` saved a file: the reload latency starts there.
    saved_at: Option<Instant>,
    /// A reload compiled and its pipeline has not been drawn yet.
    awaiting_frame: bool,
    /// When the save behind that reload happened (none for the first load or
    /// SPACE): the save-to-frame latency is measured from here.
    latency_from: Option<Instant>,
    /// How long the last good reload took to compile, for the latency report.
    last_compile: Duration,
    /// Whether a slow frame was said already.
    said_slow: bool,
    /// When the reload being drawn started, after the debounce.
    reload_started: Option<Instant>,
    /// Something changed since the last frame; frames are drawn on demand
    /// (a still scene costs no CPU) unless the shader animates or a script or
    /// `--frames` wants them.
    dirty: bool,
    cursor: Option<(f64, f64)>,
    dragging: bool,
    shift: bool,
    failure: Option<ViewerError>,
    /// The instances of devices abandoned after a frame past the limit: leaked
    /// with them, and asked for their validation messages at the end.
    abandoned: Vec<Arc<Instance>>,
    outcome: ViewerOutcome,
}

impl App {
    fn new(config: ViewerConfig, proxy: EventLoopProxy<Wake>) -> Self {
        let state = config.initial_state();
        let script = config.script.iter().cloned().collect();
        App {
            config,
            state,
            proxy,
            gpu: None,
            window: None,
            watcher: None,
            debounce: Debounce::new(DEBOUNCE),
            script,
            waiting: None,
            frames_drawn: 0,
            reloads_done: 0,
            saved_at: None,
            awaiting_frame: false,
            latency_from: None,
            last_compile: Duration::ZERO,
            said_slow: false,
            reload_started: None,
            dirty: true,
            cursor: None,
            dragging: false,
            shift: false,
            failure: None,
            abandoned: Vec::new(),
            outcome: ViewerOutcome::default(),
        }
    }

    fn finish(mut self) -> Result<ViewerOutcome, ViewerError> {
        let mut messages: Vec<String> = self.abandoned.iter().flat_map(|i| i.messages()).collect();
        messages.extend(self.gpu.take().map(|g| g.close()).unwrap_or_default());
        if let Some(e) = self.failure.take() {
            return Err(e);
        }
        if !messages.is_empty() {
            return Err(ViewerError::Validation(messages));
        }
        self.outcome.frames = self.frames_drawn;
        Ok(self.outcome)
    }

    fn fail(&mut self, event_loop: &ActiveEventLoop, error: ViewerError) {
        if self.failure.is_none() {
            self.failure = Some(error);
        }
        event_loop.exit();
    }

    /// (Re)compiles the current pair and watches its files.
    fn load_pair(&mut self) -> Result<(), ViewerError> {
        let files = self.config.pair_files(self.state.pairs.current());
        let proxy = self.proxy.clone();
        let paths: Vec<&std::path::Path> = files.iter().map(|p| p.as_path()).collect();
        self.watcher = Some(PairWatcher::new(&paths, move || {
            let _ = proxy.send_event(Wake::FileChanged);
        })?);
        self.reload(None);
        Ok(())
    }

    /// Compiles the pair; `since` is when the file change that caused it
    /// happened (`None` for the first load and SPACE).
    fn reload(&mut self, since: Option<Instant>) {
        // A scripted save knows its own instant, a little before the watcher's.
        let saved = self.saved_at.take();
        let from = since.map(|s| saved.map_or(s, |t| t.min(s)));
        self.reload_started = Some(Instant::now());
        let Some(gpu) = self.gpu.as_mut() else { return };
        match gpu.load_pair(&self.config, &mut self.state) {
            Ok(compile) => {
                self.awaiting_frame = true;
                self.latency_from = from;
                self.last_compile = compile;
            }
            Err(e) => {
                eprint!("{}", e.printed());
                self.awaiting_frame = false;
                self.latency_from = None;
            }
        }
        self.reloads_done += 1;
        self.dirty = true;
        self.update_title();
    }

    fn update_title(&self) {
        if let Some(w) = &self.window {
            w.set_title(&self.state.title());
        }
    }

    fn act(&mut self, event_loop: &ActiveEventLoop, action: Action) {
        self.dirty = true;
        let effect = self.state.apply(action);
        let result = match effect {
            Effect::Redraw => Ok(()),
            Effect::LoadPair => {
                if matches!(action, Action::CyclePair(_)) {
                    self.state.forget_pipeline();
                    self.load_pair()
                } else {
                    self.reload(None);
                    Ok(())
                }
            }
            Effect::LoadModel | Effect::LoadNormalMap => {
                if let Some(gpu) = self.gpu.as_mut() {
                    let loaded = if effect == Effect::LoadModel {
                        gpu.load_model(&self.state)
                    } else {
                        gpu.load_normal_map(&self.state)
                    };
                    // A model or map that does not load is reported, not fatal:
                    // the pick goes back to the one still drawing.
                    if let Err(e) = loaded {
                        eprintln!("error: {e}");
                        match action {
                            Action::CycleModel(d) => self.state.models.cycle(-d),
                            Action::CycleNormalMap(d) => self.state.normal_maps.cycle(-d),
                            _ => false,
                        };
                    }
                }
                Ok(())
            }
            Effect::Screenshot => {
                // A screenshot that cannot be written (a read-only folder, a
                // full disk) is a message; the viewer goes on.
                let stem =
                    super::screenshot_stem(self.state.pairs.current(), self.state.models.current());
                match self
                    .gpu
                    .as_mut()
                    .ok_or(ViewerError::NothingDrawn)
                    .and_then(|gpu| gpu.screenshot_new(&self.config.screenshot_dir, &stem))
                {
                    Ok(path) => println!("screenshot: {}", path.display()),
                    Err(e) => eprintln!("error: screenshot not saved: {e}"),
                }
                Ok(())
            }
            Effect::PrintKeymap => {
                print!("{}", controls::keymap());
                Ok(())
            }
            Effect::Quit => {
                event_loop.exit();
                Ok(())
            }
        };
        if let Err(e) = result {
            self.fail(event_loop, e);
        }
        self.update_title();
    }

    /// The window was destroyed under the viewer: as closing it, a clean end.
    fn window_lost(&mut self, event_loop: &ActiveEventLoop) {
        eprintln!("the window was closed; the viewer ends");
        self.gpu = None;
        self.window = None;
        event_loop.exit();
    }

    fn screenshot(&mut self, path: &std::path::Path) -> Result<(), ViewerError> {
        let gpu = self.gpu.as_mut().ok_or(ViewerError::NothingDrawn)?;
        gpu.screenshot(path)?;
        println!("screenshot: {}", path.display());
        Ok(())
    }

    fn draw(&mut self, event_loop: &ActiveEventLoop) {
        let (Some(gpu), Some(window)) = (self.gpu.as_mut(), self.window.as_ref()) else {
            return;
        };
        let Some(size) = window_size(window) else {
            return self.window_lost(event_loop);
        };
        let start = Instant::now();
        match gpu.draw_frame(&self.state, (size.width, size.height)) {
            Ok(false) => return,
            Ok(true) => {}
            Err(e) if gpu.is_lost() => return self.recover(event_loop, e),
            Err(e) => return self.fail(event_loop, e),
        }
        let now = Instant::now();
        // A frame that takes seconds (a shader that loops far too long, short
        // of the limit) is said once, not left to look like a frozen window.
        if now - start > SLOW_FRAME && !self.said_slow {
            self.said_slow = true;
            eprintln!(
                "note: a frame took {:.1} s (a shader that loops for very long?); a frame past \
                 {} s (--timeout) is abandoned with its device, and the viewer goes on in a new \
                 window drawing the last good pair",
                (now - start).as_secs_f64(),
                self.config.fence_timeout.as_secs_f64()
            );
        }
        // The frame time is the time to draw and present, not the interval
        // between frames, which on-demand drawing makes meaningless.
        self.state.frame_time = Some(now - start);
        if self.config.report_latency {
            self.outcome.frame_times.push(now - start);
            if let Some(t) = self.gpu.as_ref().and_then(|g| g.last_times()) {
                self.outcome.frame_parts.push(t);
            }
        }
        let changed = std::mem::take(&mut self.dirty);
        if std::mem::take(&mut self.awaiting_frame) {
            if let Some(from) = self.latency_from.take() {
                let latency = now - from;
                self.outcome.reload_latencies.push(latency);
                if self.config.report_latency {
                    let pipeline = self
                        .gpu
                        .as_ref()
                        .and_then(|g| g.last_pipeline_ms())
                        .unwrap_or(0.0);
                    let waited = self
                        .reload_started
                        .map_or(Duration::ZERO, |r| r.saturating_duration_since(from));
                    println!(
                        "reload latency: {:.1} ms (to the reload {:.1} ms, compile {:.1} ms, \
                         pipeline {pipeline:.1} ms)",
                        latency.as_secs_f64() * 1e3,
                        waited.as_secs_f64() * 1e3,
                        self.last_compile.as_secs_f64() * 1e3
                    );
                }
            }
        }
        self.frames_drawn += 1;
        if let Some(Waiting::Frames(n)) = &mut self.waiting {
            *n = n.saturating_sub(1);
        }
        // The title shows the frame time; while frames run continuously a few
        // updates a second are enough and keep the window manager traffic low.
        if changed || self.frames_drawn % 15 == 1 {
            self.update_title();
        }
        if self.config.frames == Some(self.frames_drawn) {
            if let Some(path) = self.config.screenshot.clone() {
                if let Err(e) = self.screenshot(&path) {
                    return self.fail(event_loop, e);
                }
            }
            event_loop.exit();
        }
    }
}

/// The viewer's key for a winit key, if it has one.
fn key_of(event: &KeyEvent) -> Option<Key> {
    match &event.logical_key {
        WinitKey::Named(named) => match named {
            NamedKey::Space => Some(Key::Space),
            NamedKey::Tab => Some(Key::Tab),
            NamedKey::F12 => Some(Key::F12),
            NamedKey::ArrowLeft => Some(Key::Left),
            NamedKey::ArrowRight => Some(Key::Right),
            NamedKey::ArrowUp => Some(Key::Up),
            NamedKey::ArrowDown => Some(Key::Down),
            NamedKey::Escape => Some(Key::Escape),
            _ => None,
        },
        // Shift turns `[` into `{` on many layouts; both mean the same key here.
        WinitKey::Character(c) => match c.as_str() {
            "{" => Some(Key::LeftBracket),
            "}" => Some(Key::RightBracket),
            other => Key::from_name(other),
        },
        _ => None,
    }
}

/// Keys whose auto-repeat is wanted: holding them keeps moving.
fn repeats(key: Key) -> bool {
    matches!(
        key,
        Key::LeftBracket | Key::RightBracket | Key::Left | Key::Right | Key::Up | Key::Down
    )
}

impl ApplicationHandler<Wake> for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.window.is_some() {
            return;
        }
        if let Err(e) = self.open(event_loop) {
            self.fail(event_loop, e);
        }
    }

    fn user_event(&mut self, _event_loop: &ActiveEventLoop, event: Wake) {
        match event {
            Wake::FileChanged => {
                if let Some(w) = &self.watcher {
                    w.drain_into(&mut self.debounce);
                }
            }
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, id: WindowId, event: WindowEvent) {
        // A window left hidden after its device was abandoned says nothing.
        if self.window.as_ref().is_some_and(|w| w.id() != id) {
            return;
        }
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::RedrawRequested => self.draw(event_loop),
            WindowEvent::Resized(_) | WindowEvent::ScaleFactorChanged { .. } => self.dirty = true,
            WindowEvent::ModifiersChanged(m) => self.shift = m.state().shift_key(),
            WindowEvent::KeyboardInput { event, .. } => {
                if event.state != ElementState::Pressed {
                    return;
                }
                let Some(key) = key_of(&event) else { return };
                if event.repeat && !repeats(key) {
                    return;
                }
                if let Some(a) = controls::action_for_key(key, self.shift) {
                    self.act(event_loop, a);
                }
            }
            WindowEvent::MouseInput {
                state,
                button: MouseButton::Left,
                ..
            } => self.dragging = state == ElementState::Pressed,
            WindowEvent::CursorMoved { position, .. } => {
                let now = (position.x, position.y);
                if let (true, Some(prev)) = (self.dragging, self.cursor) {
                    let a = controls::action_for_drag(now.0 - prev.0, now.1 - prev.1, self.shift);
                    self.act(event_loop, a);
                }
                self.cursor = Some(now);
            }
            WindowEvent::MouseWheel { delta, .. } => {
                let steps = match delta {
                    MouseScrollDelta::LineDelta(_, y) => y as f64,
                    // Touchpads report pixels; about 50 of them make one step.
                    MouseScrollDelta::PixelDelta(p) => p.y / 50.0,
                };
                self.act(event_loop, controls::action_for_wheel(steps));
            }
            _ => {}
        }
    }

    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        if let Some(w) = &self.watcher {
            w.drain_into(&mut self.debounce);
        }
        if let Some(first) = self.debounce.take_due(Instant::now()) {
            self.reload(Some(first));
        }
        self.step_script(event_loop);
        if let Some(w) = &self.window {
            let Some(size) = window_size(w) else {
                return self.window_lost(event_loop);
            };
            if size.width == 0 || size.height == 0 {
                // Minimised: nothing to draw; wake for the debounce or poll slowly.
                let wake = self
                    .debounce
                    .deadline()
                    .unwrap_or_else(|| Instant::now() + Duration::from_millis(100));
                event_loop.set_control_flow(ControlFlow::WaitUntil(wake));
            } else if let Some(deadline) = self.debounce.deadline() {
                // A save is being debounced: a frame now would only delay the
                // reload past the deadline, so wait for it and draw after.
                event_loop.set_control_flow(ControlFlow::WaitUntil(deadline));
            } else if self.dirty
                || self.config.frames.is_some()
                || matches!(self.waiting, Some(Waiting::Frames(_)))
                || self.state.animated()
            {
                event_loop.set_control_flow(ControlFlow::Poll);
                w.request_redraw();
            } else if let Some(Waiting::Reload { until, .. }) = self.waiting {
                // A script waiting for a save to be picked up draws nothing
                // meanwhile, like a still scene in front of a student's editor.
                event_loop.set_control_flow(ControlFlow::WaitUntil(until));
            } else {
                // A still scene: sleep until an input or file event.
                event_loop.set_control_flow(ControlFlow::Wait);
            }
        }
    }
}
