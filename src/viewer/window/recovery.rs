//! Opening the window and its device, and going on in new ones when a frame
//! ran past the time limit or the device was lost.
//!
//! In: the [`App`] and the event loop. Out: a window and a device drawing into
//! it, or the viewer's failure when even a new one cannot be made.

use super::*;

impl App {
    pub(super) fn open(&mut self, event_loop: &ActiveEventLoop) -> Result<(), ViewerError> {
        self.open_window(event_loop, self.config.size, None)?;
        self.load_pair()?;
        Ok(())
    }

    /// A window of `size` (at `position`, else where the window manager puts
    /// it) and a new device drawing into it.
    fn open_window(
        &mut self,
        event_loop: &ActiveEventLoop,
        (w, h): (u32, u32),
        position: Option<PhysicalPosition<i32>>,
    ) -> Result<(), ViewerError> {
        let mut attrs = Window::default_attributes()
            .with_title(self.state.title())
            .with_inner_size(PhysicalSize::new(w, h));
        if let Some(p) = position {
            attrs = attrs.with_position(p);
        }
        let window = Arc::new(
            event_loop
                .create_window(attrs)
                .map_err(|e| no_display(&e))?,
        );
        let gpu =
            crate::viewer::present::WindowGpu::new(&self.config, &self.state, window.clone())?;
        self.window = Some(window);
        self.gpu = Some(gpu);
        Ok(())
    }

    /// A frame ran past `--timeout` (or lost the device): the device is
    /// abandoned, leaked with everything the frame used, since the driver may
    /// still run the shader (on lavapipe it does) and destroying or waiting for
    /// it is undefined or endless. Its swapchain keeps the window's surface, so
    /// the window is hidden and left too and the viewer goes on in a new one,
    /// where it was, with a new device, drawing the last good pair again. The
    /// title and the terminal (once) say why; the next save is reloaded as
    /// usual.
    pub(super) fn recover(&mut self, event_loop: &ActiveEventLoop, error: ViewerError) {
        let Some(mut old) = self.gpu.take() else {
            return self.fail(event_loop, error);
        };
        let last_good = old.take_last_good();
        self.abandoned.push(old.instance());
        drop(old);
        let (size, position) = match self.window.take() {
            Some(w) => {
                let size = window_size(&w)
                    .filter(|s| s.width > 0 && s.height > 0)
                    .map_or(self.config.size, |s| (s.width, s.height));
                let position = w.outer_position().ok();
                w.set_visible(false);
                (size, position)
            }
            None => (self.config.size, None),
        };

        let pair = self.state.pairs.current().clone();
        let files = self.config.pair_files(&pair);
        let (location, why) = match crate::viewer::loop_location(&files) {
            Some((file, Some(line))) => (
                format!("{file}:{line}?"),
                format!("line {line} holds the first loop of {file}, the file saved last; "),
            ),
            Some((file, None)) => (file, String::new()),
            None => (pair.clone(), String::new()),
        };
        let reason = match &error {
            ViewerError::Render(RenderError::Gpu(GpuError::Timeout(limit, _))) => {
                format!("looped past {} s (--timeout)", limit.as_secs_f64())
            }
            _ => "lost the GPU device".to_string(),
        };
        let (title, goes_on) = match &last_good {
            Some(_) => (
                format!("{location} — the last save {reason}; showing the last good pair"),
                format!("draws the last good {pair} again"),
            ),
            None => (
                format!("{location} — the pair {reason}; nothing to draw until a fix is saved"),
                "draws nothing until a fix is saved".to_string(),
            ),
        };
        eprintln!(
            "error: {location}: {error}\n\
             note: {why}the viewer goes on with a new device in a new window and {goes_on}; \
             save a fix (or press SPACE) to reload"
        );
        self.state
            .set_abandoned_frame(title, last_good.as_ref().map(|p| &p.interface));
        // The reload that brought the loop is over; its latency is not measured.
        self.awaiting_frame = false;
        self.latency_from = None;
        self.dirty = true;
        match self.open_window(event_loop, size, position) {
            Ok(()) => {
                if let Some(gpu) = self.gpu.as_mut() {
                    gpu.show(last_good);
                }
                self.update_title();
            }
            Err(e) => self.fail(event_loop, e),
        }
    }
}
