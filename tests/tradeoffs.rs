//! `shadelab tradeoffs` on lavapipe with the validation layers on (every message
//! fails): small sizes and few draws, asserting what each choice does to the
//! error against the f64 reference. Times are recorded, never asserted.

use shadelab::render::{Renderer, RendererOptions};
use shadelab::tradeoffs::{self, ErrorFigures, Group, Measurement, Timing, TradeoffsConfig};
use std::path::PathBuf;
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

const DRAWS: usize = 3;

fn config() -> TradeoffsConfig {
    TradeoffsConfig {
        size: (128, 128),
        draws: DRAWS,
        grids: vec![8, 32, 128],
        reference_grid: 512,
        resolutions: vec![64, 128],
        ..TradeoffsConfig::new(&root())
    }
}

fn error_of<'a>(all: &'a [Measurement], choice: &str) -> &'a ErrorFigures {
    let m = all
        .iter()
        .find(|m| m.choice == choice)
        .unwrap_or_else(|| panic!("no choice `{choice}` in {all:#?}"));
    m.error.as_ref().expect("measured against the reference")
}

#[test]
fn each_choice_moves_the_error_the_way_the_model_says() {
    let mut renderer = Renderer::new(RendererOptions {
        validation: true,
        cache_dir: None,
        ..RendererOptions::default()
    })
    .expect("lavapipe");
    let measured = tradeoffs::measure(&mut renderer, &config()).unwrap_or_else(|e| panic!("{e}"));
    let messages = renderer.validation_messages();
    assert!(messages.is_empty(), "{messages:?}");
    let all = &measured.measurements;

    // Per-pixel Phong is the model; per vertex and without the normalize miss the
    // highlight between the coarse sphere's vertices.
    let per_vertex = error_of(all, "Phong_a (per vertex)");
    let per_pixel = error_of(all, "Phong_b (per pixel)");
    let unnormalized = error_of(all, "Phong_b without FS normalize");
    assert!(
        per_pixel.mean < per_vertex.mean / 100.0,
        "{per_pixel:?} {per_vertex:?}"
    );
    assert!(
        per_pixel.mean < unnormalized.mean / 100.0,
        "{per_pixel:?} {unnormalized:?}"
    );
    assert!(per_pixel.within_1_255 > 0.99 && per_vertex.within_1_255 < 0.5);
    assert!(per_pixel.compared_pixels > 5000);

    // The arccos/cos round trip adds f32 error; it never removes any.
    let acos = error_of(all, "CookTorrance as written (arccos/cos)");
    let dot = error_of(all, "CookTorrance dot products");
    assert!(dot.mean <= acos.mean, "{dot:?} {acos:?}");
    assert_eq!(dot.compared_pixels, acos.compared_pixels);
    assert!(dot.compared_pixels > 2000);

    // Four samples per pixel get the silhouette pixels nearer to the
    // supersampled reference than one does.
    let one = error_of(all, "MSAA 1x");
    let four = error_of(all, "MSAA 4x");
    assert!(four.mean < one.mean * 0.75, "{four:?} {one:?}");
    assert!(one.compared_pixels > 100 && one.compared_pixels == four.compared_pixels);

    // A finer uv-torus is nearer to the analytic one.
    let grids: Vec<f64> = [8, 32, 128]
        .iter()
        .map(|g| error_of(all, &format!("uv-torus {g}x{g}")).mean)
        .collect();
    assert!(grids.windows(2).all(|w| w[1] < w[0]), "{grids:?}");
    assert!(grids[2] < grids[0] / 10.0, "{grids:?}");

    // Every render size is timed; the reference is timed and exact.
    for side in [64, 128] {
        let e = error_of(all, &format!("Phong_b at {side}x{side}"));
        assert!(e.within_1_255 > 0.99, "{side}: {e:?}");
        let r = all
            .iter()
            .find(|m| m.choice == format!("f64 reference at {side}x{side}"))
            .unwrap();
        assert!(r.error.is_none() && r.group == Group::Reference);
        assert!(matches!(r.timing, Timing::Cpu(s) if s.median_ms > 0.0));
    }
    for m in all.iter().filter(|m| m.group != Group::Reference) {
        match &m.timing {
            Timing::Gpu { timestamps, frame } => {
                assert_eq!(frame.runs, DRAWS, "{}", m.choice);
                assert!(frame.min_ms > 0.0 && frame.min_ms <= frame.max_ms);
                if let Some(t) = timestamps {
                    assert_eq!(t.runs, DRAWS, "{}", m.choice);
                }
            }
            Timing::Cpu(_) => panic!("{} was timed on the CPU", m.choice),
        }
    }

    let dir = tempfile::tempdir().unwrap();
    let (md, png) = measured.write(dir.path()).unwrap();
    let table = std::fs::read_to_string(md).unwrap();
    let rows = table.lines().filter(|l| l.starts_with("| ")).count();
    assert_eq!(rows, all.len() + 1, "{table}");
    assert!(table.contains("llvmpipe"), "{table}");
    let plot = image::open(png).unwrap().to_rgb8();
    for g in Group::ALL {
        let c = image::Rgb(g.colour());
        assert!(plot.pixels().any(|p| *p == c), "no {g:?} point");
    }
}

#[test]
fn zero_draws_and_bad_sizes_are_usage_errors() {
    for args in [
        &["tradeoffs", "--draws", "0"][..],
        &["tradeoffs", "--size", "12"][..],
        &["tradeoffs", "--size", "5000x5000"][..],
    ] {
        let out = Command::new(env!("CARGO_BIN_EXE_shadelab"))
            .args(args)
            .current_dir(root())
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{stderr}");
        assert!(
            stderr.contains("--draws") || stderr.contains("WxH") || stderr.contains("5000x5000"),
            "{stderr}"
        );
    }
}

#[test]
fn a_missing_variant_shader_is_named() {
    let mut renderer = Renderer::new(RendererOptions {
        cache_dir: None,
        ..RendererOptions::default()
    })
    .expect("lavapipe");
    let config = TradeoffsConfig {
        variants: root().join("no-such-folder").into(),
        size: (32, 32),
        draws: 1,
        ..TradeoffsConfig::new(&root())
    };
    let err = tradeoffs::phong(&mut renderer, &config)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("fsPhong_b_unnormalized.txt") && err.contains("no-such-folder"),
        "{err}"
    );
}

#[test]
fn resubmitting_a_recorded_draw_gives_the_same_picture() {
    let mut renderer = Renderer::new(RendererOptions {
        validation: true,
        cache_dir: None,
        ..RendererOptions::default()
    })
    .expect("lavapipe");
    let scene = shadelab::scene::Scene::find("phong_b", &root().join("scenes")).unwrap();
    let sources = shadelab::compiler::discover::find_pair(&root().join("glsl"), "Phong_b").unwrap();
    let pair = shadelab::compiler::compile_pair(&sources, &Default::default())
        .unwrap_or_else(|_| panic!("Phong_b compiles"))
        .pair;
    let mesh = scene.load_mesh().unwrap();
    let settings = shadelab::render::RenderSettings {
        size: (64, 48),
        ..scene.render_settings()
    };
    let once = renderer.render(&pair, &mesh, None, &settings).unwrap();
    let (again, times) = renderer
        .time_draws(&pair, &mesh, None, &settings, 4)
        .unwrap();
    assert_eq!(once.rgba, again.rgba);
    assert!(once.rgba.iter().any(|v| *v > 0.1), "the bunny is drawn");
    assert_eq!(times.submit_ms.len(), 4);
    assert!(times.gpu_ms.is_empty() || times.gpu_ms.len() == 4);
    let messages = renderer.validation_messages();
    assert!(messages.is_empty(), "{messages:?}");
}
