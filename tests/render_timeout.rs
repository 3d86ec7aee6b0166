//! A shader that never finishes ends with a clear error within the fence limit,
//! and the process still exits. Its own test binary: the abandoned draw keeps a
//! driver thread busy until the process ends.

mod common;

use common::*;
use shadelab::gpu::GpuError;
use shadelab::render::{RenderError, Renderer, RendererOptions};
use std::time::{Duration, Instant};

#[test]
fn an_endless_loop_times_out_with_a_clear_error() {
    let mut r = Renderer::new(RendererOptions {
        validation: true,
        cache_dir: None,
        fence_timeout: Duration::from_secs(2),
        ..RendererOptions::default()
    })
    .unwrap();
    let start = Instant::now();
    let mut quad = empty_mesh("screen");
    push_quad(&mut quad, [-3.0, -3.0], [3.0, 3.0], 0.0, [1.0; 3]);
    let err = match r.render(&endless_pair(), &quad, None, &front_view(512)) {
        Ok(_) => panic!("the endless shader finished"),
        Err(e) => e,
    };
    let waited = start.elapsed();
    assert!(
        matches!(err, RenderError::Gpu(GpuError::Timeout(..))),
        "{err}"
    );
    // The limit first, then what the draw was, then the loop.
    let words = err.to_string();
    let at = |w: &str| words.find(w).unwrap_or_else(|| panic!("`{w}` in: {words}"));
    assert!(
        at("time limit was reached") < at("triangles at 512x512"),
        "{words}"
    );
    assert!(
        at("triangles at 512x512") < at("loops without end"),
        "{words}"
    );
    assert!(waited < Duration::from_secs(10), "took {waited:?}");
    // The renderer refuses further work instead of hanging on the lost device.
    let again = r.render(&flat_pair(), &cube(), None, &front_view(8));
    assert!(matches!(again, Err(RenderError::Gpu(GpuError::DeviceLost))));
    assert_clean(&r);
    drop(r);
}
