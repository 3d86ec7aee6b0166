//! Real renders on lavapipe with the validation layers on: every validation
//! message fails the test.

mod common;

use common::*;
use shadelab::camera::{Light, OrbitCamera};
use shadelab::gpu::GpuError;
use shadelab::normal_map::NormalMap;
use shadelab::render::{RenderError, RenderSettings};

fn angled(size: u32) -> RenderSettings {
    RenderSettings {
        camera: OrbitCamera {
            azimuth_deg: 45.0,
            elevation_deg: 20.0,
            distance: 3.0,
            ..OrbitCamera::default()
        },
        ..front_view(size)
    }
}

#[test]
fn background_at_the_corners_and_coverage_in_range() {
    let mut r = renderer(None);
    let bg = [0.2, 0.3, 0.4];
    let settings = RenderSettings {
        background: bg,
        ..angled(128)
    };
    let out = r.render(&lit_pair(), &cube(), None, &settings).unwrap();
    assert_clean(&r);
    assert_eq!((out.width, out.height), (128, 128));
    for (x, y) in [(0, 0), (127, 0), (0, 127), (127, 127)] {
        assert_eq!(out.pixel(x, y), [0.2, 0.3, 0.4, 1.0], "corner ({x}, {y})");
    }
    let coverage = covered(&out, bg).len() as f64 / (128.0 * 128.0);
    assert!(
        (0.05..0.6).contains(&coverage),
        "the cube covers {:.1}% of the image",
        coverage * 100.0
    );
    assert_eq!(
        (out.nan_pixels, out.inf_pixels, out.first_bad_pixel),
        (0, 0, None)
    );
}

#[test]
fn plus_y_is_at_the_top_and_plus_x_at_the_right() {
    let mut r = renderer(None);
    let mut mesh = empty_mesh("markers");
    push_quad(&mut mesh, [-0.3, 0.4], [0.3, 0.9], 0.0, [0.0, 0.0, 1.0]);
    push_quad(&mut mesh, [0.4, -0.3], [0.9, 0.3], 0.0, [0.0, 1.0, 0.0]);
    let out = r
        .render(&flat_pair(), &mesh, None, &front_view(64))
        .unwrap();
    assert_clean(&r);
    let mean_of = |channel: usize| {
        let pts: Vec<(u32, u32)> = covered(&out, [0.0; 3])
            .into_iter()
            .filter(|&(x, y)| out.pixel(x, y)[channel] > 0.5)
            .collect();
        assert!(!pts.is_empty(), "channel {channel} not drawn");
        let n = pts.len() as f64;
        (
            pts.iter().map(|p| p.0 as f64).sum::<f64>() / n,
            pts.iter().map(|p| p.1 as f64).sum::<f64>() / n,
        )
    };
    let (bx, by) = mean_of(2);
    assert!(
        by < 20.0 && (bx - 32.0).abs() < 2.0,
        "+Y marker at ({bx}, {by})"
    );
    let (gx, gy) = mean_of(1);
    assert!(
        gx > 44.0 && (gy - 32.0).abs() < 2.0,
        "+X marker at ({gx}, {gy})"
    );
}

/// Mean brightness of the lit pixels in a band below the cube's top face, left
/// and right of the centre.
fn left_right_brightness(light: [f64; 3]) -> (f32, f32) {
    let mut r = renderer(None);
    let settings = RenderSettings {
        light: Light { position: light },
        ..angled(128)
    };
    let out = r.render(&lit_pair(), &cube(), None, &settings).unwrap();
    assert_clean(&r);
    let (mut l, mut nl, mut rt, mut nr) = (0.0, 0, 0.0, 0);
    for (x, y) in covered(&out, [0.0; 3]) {
        if !(70..90).contains(&y) {
            continue;
        }
        let v = luminance(out.pixel(x, y));
        if x < 60 {
            l += v;
            nl += 1;
        } else if x > 68 {
            rt += v;
            nr += 1;
        }
    }
    assert!(nl > 50 && nr > 50, "both side faces visible ({nl}, {nr})");
    (l / nl as f32, rt / nr as f32)
}

#[test]
fn the_side_facing_the_light_is_brighter() {
    // Seen from azimuth 45: the +X face is on the right, the +Z face on the left.
    let (left, right) = left_right_brightness([10.0, 0.0, 0.0]);
    assert!(
        right > left + 0.3,
        "light at +X: left {left}, right {right}"
    );
    let (left, right) = left_right_brightness([0.0, 0.0, 10.0]);
    assert!(
        left > right + 0.3,
        "light at +Z: left {left}, right {right}"
    );
}

#[test]
fn a_nearer_face_hides_a_farther_one_in_either_draw_order() {
    let red = [1.0, 0.0, 0.0];
    let green = [0.0, 1.0, 0.0];
    let blue = [0.0, 0.0, 1.0];
    for near_first in [true, false] {
        let mut mesh = empty_mesh("layers");
        let mut quads = vec![
            ([-0.2f32, -0.2f32], [0.2f32, 0.2f32], 0.3f32, red),
            ([-0.6, -0.6], [0.6, 0.6], -0.3, green),
            // Close to the near plane: NDC z is about -0.5, which Vulkan's [0, 1]
            // clip would cut without the OpenGL depth mapping.
            ([0.35, 0.35], [0.45, 0.45], 1.2, blue),
        ];
        if !near_first {
            quads.reverse();
        }
        for (lo, hi, z, c) in quads {
            push_quad(&mut mesh, lo, hi, z, c);
        }
        let mut r = renderer(None);
        let out = r
            .render(&flat_pair(), &mesh, None, &front_view(64))
            .unwrap();
        assert_clean(&r);
        assert_eq!(
            out.pixel(32, 32),
            [1.0, 0.0, 0.0, 1.0],
            "near_first {near_first}"
        );
        assert_eq!(
            out.pixel(20, 44),
            [0.0, 1.0, 0.0, 1.0],
            "near_first {near_first}"
        );
        let blue_pixels = covered(&out, [0.0; 3])
            .into_iter()
            .filter(|&(x, y)| out.pixel(x, y)[2] > 0.9)
            .count();
        assert!(blue_pixels > 4, "the quad near the near plane is drawn");
    }
}

#[test]
fn float_readback_matches_the_png() {
    let dir = tempfile::tempdir().unwrap();
    let mut r = renderer(None);
    let settings = RenderSettings {
        // Over-bright, so the PNG must clamp what the EXR keeps.
        params: [("tint".to_string(), vec![2.0, 1.0, 0.5])].into(),
        ..angled(64)
    };
    let out = r.render(&lit_pair(), &cube(), None, &settings).unwrap();
    assert_clean(&r);
    let png = dir.path().join("x.png");
    let exr = dir.path().join("x.exr");
    out.write_png(shadelab::output::Destination::Named(&png))
        .unwrap();
    out.write_exr(&exr).unwrap();
    let png = image::open(&png).unwrap().to_rgb8();
    let exr = image::open(&exr).unwrap().to_rgba32f();
    assert_eq!(
        exr.as_raw(),
        &out.rgba,
        "the EXR holds the readback exactly"
    );
    assert!(out.rgba.iter().any(|&v| v > 1.0), "some value is over 1");
    for (p8, pf) in png
        .as_raw()
        .chunks_exact(3)
        .zip(exr.as_raw().chunks_exact(4))
    {
        for c in 0..3 {
            let expect = (pf[c].clamp(0.0, 1.0) * 255.0).round() as u8;
            assert_eq!(p8[c], expect);
        }
    }
}

#[test]
fn msaa_changes_only_edge_pixels() {
    let mut r = renderer(None);
    let one = r.render(&flat_pair(), &cube(), None, &angled(96)).unwrap();
    let four_settings = RenderSettings {
        msaa: 4,
        ..angled(96)
    };
    let four = r
        .render(&flat_pair(), &cube(), None, &four_settings)
        .unwrap();
    assert_clean(&r);
    let (w, h) = (96i64, 96i64);
    let mut changed = 0;
    for y in 0..h {
        for x in 0..w {
            let a = one.pixel(x as u32, y as u32);
            let b = four.pixel(x as u32, y as u32);
            if (0..3).all(|c| (a[c] - b[c]).abs() <= 1.0 / 255.0) {
                continue;
            }
            changed += 1;
            // An edge pixel: its 3x3 neighbourhood in the 1x image is not uniform.
            let edge = (-1..=1).any(|dy| {
                (-1..=1).any(|dx| {
                    let (nx, ny) = ((x + dx).clamp(0, w - 1), (y + dy).clamp(0, h - 1));
                    one.pixel(nx as u32, ny as u32) != a
                })
            });
            assert!(
                edge,
                "pixel ({x}, {y}) changed with MSAA but is not on an edge"
            );
        }
    }
    assert!(changed > 20, "MSAA changed only {changed} pixels");
}

#[test]
fn bad_sizes_are_clear_errors_and_the_renderer_stays_usable() {
    let mut r = renderer(None);
    for (size, msaa, needle) in [
        ((0, 0), 1, "at least 1 pixel"),
        ((100_000, 100_000), 1, "at most 16384"),
        ((16384, 16384), 4, "MiB limit"),
    ] {
        let settings = RenderSettings {
            size,
            msaa,
            ..front_view(8)
        };
        let err = r
            .render(&flat_pair(), &cube(), None, &settings)
            .unwrap_err();
        assert!(
            matches!(err, RenderError::Gpu(GpuError::BadSize { .. })),
            "{err}"
        );
        assert!(err.to_string().contains(needle), "{err}");
    }
    let settings = RenderSettings {
        msaa: 3,
        ..front_view(8)
    };
    let err = r
        .render(&flat_pair(), &cube(), None, &settings)
        .unwrap_err();
    assert!(err.to_string().contains("3 samples per pixel"), "{err}");
    let out = r
        .render(&flat_pair(), &cube(), None, &front_view(8))
        .unwrap();
    assert_eq!(out.rgba.len(), 8 * 8 * 4);
    assert_clean(&r);
}

#[test]
fn unknown_set_name_lists_the_user_parameters() {
    let mut r = renderer(None);
    let settings = RenderSettings {
        params: [("ambiant".to_string(), vec![0.5])].into(),
        ..angled(16)
    };
    let err = r
        .render(&lit_pair(), &cube(), None, &settings)
        .unwrap_err()
        .to_string();
    assert!(err.contains("no user parameter `ambiant`"), "{err}");
    assert!(err.contains("did you mean 'ambient'"), "{err}");
    assert!(err.contains("tint (vec3, default 1,1,1)"), "{err}");
    assert_clean(&r);
}

#[test]
fn set_overrides_a_default_and_bound_lists_only_what_is_used() {
    let mut r = renderer(None);
    let settings = RenderSettings {
        params: [("tint".to_string(), vec![1.0, 0.0, 0.0])].into(),
        ..angled(32)
    };
    let out = r.render(&lit_pair(), &cube(), None, &settings).unwrap();
    assert_clean(&r);
    let lit = covered(&out, [0.0; 3]);
    assert!(!lit.is_empty());
    for (x, y) in lit {
        let p = out.pixel(x, y);
        assert!(
            p[0] > 0.0 && p[1] == 0.0 && p[2] == 0.0,
            "({x}, {y}) = {p:?}"
        );
    }
    let bound = out.bound.join("\n");
    assert!(bound.contains("tint = 1,0,0 (given)"), "{bound}");
    assert!(bound.contains("ambient = 0.1 (default)"), "{bound}");
    assert!(
        bound.contains("vertex attributes: position (location 0), normal (location 1)\n"),
        "{bound}"
    );
    assert!(!bound.contains("texture"), "{bound}");
}

#[test]
fn the_normal_map_is_bound_only_when_sampled_and_row_0_is_v_0() {
    let mut r = renderer(None);
    let mut mesh = empty_mesh("quad");
    push_quad(&mut mesh, [-1.0, -1.0], [1.0, 1.0], 0.0, [1.0; 3]);
    // 2x2: red, green / blue, white; row 0 (v = 0) is at the top of the quad.
    let map = NormalMap {
        name: "quadrants".into(),
        width: 2,
        height: 2,
        rgba8: vec![
            255, 0, 0, 255, 0, 255, 0, 255, //
            0, 0, 255, 255, 255, 255, 255, 255,
        ],
    };
    let out = r
        .render(&normal_map_pair(), &mesh, Some(&map), &front_view(64))
        .unwrap();
    assert_clean(&r);
    // The quad spans about pixels 6..58; the texel centres (u, v = 1/4, 3/4) are
    // near pixels 19 and 45, where linear filtering returns the texel itself.
    let near = |p: [f32; 4], q: [f32; 4]| (0..4).all(|c| (p[c] - q[c]).abs() < 0.05);
    assert!(
        near(out.pixel(19, 19), [1.0, 0.0, 0.0, 1.0]),
        "{:?}",
        out.pixel(19, 19)
    );
    assert!(
        near(out.pixel(45, 19), [0.0, 1.0, 0.0, 1.0]),
        "{:?}",
        out.pixel(45, 19)
    );
    assert!(
        near(out.pixel(19, 45), [0.0, 0.0, 1.0, 1.0]),
        "{:?}",
        out.pixel(19, 45)
    );
    assert!(out
        .bound
        .iter()
        .any(|b| b.contains("normal map 'quadrants'")));

    let out = r
        .render(&normal_map_pair(), &mesh, None, &front_view(16))
        .unwrap();
    let p = out.pixel(8, 8);
    assert!((p[0] - 128.0 / 255.0).abs() < 1e-6 && p[2] == 1.0, "{p:?}");
    assert!(out.bound.iter().any(|b| b.contains("flat normal map")));
    assert_clean(&r);
}

#[test]
fn pipelines_are_reused_in_process_and_the_cache_is_kept_on_disk() {
    let dir = tempfile::tempdir().unwrap();
    {
        let mut r = renderer(Some(dir.path()));
        assert_eq!(
            r.pipeline_cache().1,
            0,
            "a fresh cache directory starts cold"
        );
        let first = r.render(&lit_pair(), &cube(), None, &angled(16)).unwrap();
        let second = r.render(&lit_pair(), &cube(), None, &angled(16)).unwrap();
        assert!(!first.timings.pipeline_reused && second.timings.pipeline_reused);
        assert_eq!(first.rgba, second.rgba);
        assert_clean(&r);
    }
    let files: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
    assert_eq!(files.len(), 1, "one cache file");
    let r = renderer(Some(dir.path()));
    let (path, loaded, note) = r.pipeline_cache();
    assert!(loaded > 0, "{path:?} was loaded ({note:?})");
    assert_clean(&r);
}

#[test]
fn both_depth_mappings_draw_the_same_picture() {
    let mut mesh = cube();
    // A quad close to the near plane and one behind the cube.
    push_quad(&mut mesh, [0.3, 0.3], [0.5, 0.5], 1.2, [1.0, 0.0, 1.0]);
    push_quad(&mut mesh, [-1.0, -1.0], [1.0, 1.0], -1.0, [0.5, 0.5, 0.5]);
    let mut with_ext = renderer(None);
    let mut fixup = shadelab::render::Renderer::new(shadelab::render::RendererOptions {
        validation: true,
        cache_dir: None,
        depth_clip_control: false,
        ..shadelab::render::RendererOptions::default()
    })
    .unwrap();
    assert_eq!(
        fixup.depth_mapping(),
        shadelab::gpu::uniforms::DepthMapping::ProjectionFixup
    );
    let a = with_ext
        .render(&flat_pair(), &mesh, None, &angled(64))
        .unwrap();
    let b = fixup
        .render(&flat_pair(), &mesh, None, &angled(64))
        .unwrap();
    assert_clean(&with_ext);
    assert_clean(&fixup);
    let differing = a
        .rgba
        .chunks_exact(4)
        .zip(b.rgba.chunks_exact(4))
        .filter(|(p, q)| (0..3).any(|c| (p[c] - q[c]).abs() > 1.0 / 255.0))
        .count();
    // Depth values round differently, so a pixel or two on an intersection may
    // flip; coverage and occlusion must match.
    assert!(differing <= 2, "{differing} pixels differ");
    assert!(covered(&a, [0.0; 3]).len() > 1000);
}

#[test]
fn counter_clockwise_faces_seen_from_outside_are_front_facing() {
    let mut r = renderer(None);
    let out = r
        .render(&facing_pair(), &cube(), None, &angled(48))
        .unwrap();
    assert_clean(&r);
    let drawn = covered(&out, [0.0; 3]);
    assert!(drawn.len() > 200);
    for (x, y) in drawn {
        assert_eq!(out.pixel(x, y), [0.0, 1.0, 0.0, 1.0], "({x}, {y})");
    }
}
