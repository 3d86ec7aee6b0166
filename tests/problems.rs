//! The point of each problem of the assignment, measured on real renders of the
//! reference shaders in `glsl/` (lavapipe, validation on): what a student should
//! see, checked on the pixels rather than on the code.

#[path = "problems/lab.rs"]
mod lab;
#[path = "problems/measure.rs"]
mod measure;

use glam::{DMat4, DVec3};
use lab::{overridden, params, scene, Lab};
use measure::{boundary, hit_sphere, hit_torus, pixel_ray, region, Picture};
use shadelab::framework_values::FrameInputs;
use shadelab::render::RenderOutput;
use shadelab::scene::Scene;

/// A clear colour no lighting result here equals bit for bit, so coverage is exact.
const MAGENTA: [f32; 3] = [1.0, 0.0, 1.0];
/// Measurement pictures: small, since lavapipe shares two cores.
const SIZE: (u32, u32) = (256, 256);

fn picture(out: &RenderOutput) -> Picture {
    Picture {
        width: out.width,
        height: out.height,
        rgba: out.rgba.clone(),
    }
}

/// `scene` at the measurement size on the magenta background, with `edit` applied.
fn measured(scene: &Scene, edit: impl FnOnce(&mut shadelab::scene::SceneOverrides)) -> Scene {
    overridden(scene, |o| {
        o.size = Some(SIZE);
        o.background = Some(MAGENTA);
        edit(o);
    })
}

/// World space -> clip space of a scene (the model matrices of the sphere and the
/// uv-torus leave them where the analytic surfaces are).
fn view_projection(scene: &Scene) -> DMat4 {
    let frame = FrameInputs {
        model: DMat4::IDENTITY,
        camera: scene.camera,
        light: scene.light,
        viewport: scene.size,
        time: 0.0,
    };
    frame.projection() * frame.view()
}

/// For each pixel, where its ray meets the unit sphere.
fn sphere_hits(scene: &Scene) -> Vec<Option<DVec3>> {
    let vp = view_projection(scene);
    let (w, h) = scene.size;
    (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .map(|(x, y)| {
            let (o, d) = pixel_ray(vp, w, h, x, y);
            hit_sphere(o, d, 1.0)
        })
        .collect()
}

/// Pixels inside the object and not on its outline, where the mesh and the
/// analytic surface can disagree by a pixel.
fn interior(covered: &[bool], width: u32) -> Vec<bool> {
    let edge = boundary(covered, width);
    covered.iter().zip(&edge).map(|(c, e)| *c && !*e).collect()
}

/// Only the specular term: ambient and diffuse off.
const SPECULAR_ONLY: [(&str, &[f64]); 2] = [("ka", &[0.0]), ("kd", &[0.0])];

/// The object's pixels with a channel above `threshold`.
fn bright(p: &Picture, threshold: f32) -> Vec<bool> {
    let covered = p.covered(MAGENTA);
    p.mask(|c| c[0].max(c[1]).max(c[2]) > threshold)
        .iter()
        .zip(&covered)
        .map(|(b, c)| *b && *c)
        .collect()
}

fn highlight_area(p: &Picture, threshold: f32) -> usize {
    bright(p, threshold).iter().filter(|m| **m).count()
}

#[test]
fn halflife_puts_the_terminator_at_half_intensity_and_only_the_far_side_goes_black() {
    let mut lab = Lab::new();
    // The sphere, lit from the right and behind, so part of the visible half faces
    // away from the light.
    let s = measured(&scene("halflife"), |o| {
        o.model = Some("sphere".into());
        o.light = Some([6.0, 0.5, -4.0]);
        o.camera = Some((0.0, 0.0, 3.0));
    });
    let color = s.load_mesh().unwrap().vertices[0].color;
    let p = picture(&lab.render(&s));
    let inside = interior(&p.covered(MAGENTA), p.width);
    let hits = sphere_hits(&s);
    let light = DVec3::from_array(s.light.position);
    let (mut at_terminator, mut far_side, mut black) = (0, 0, 0);
    for (i, ((x, y, c), hit)) in p.pixels().zip(&hits).enumerate() {
        let Some(n) = hit.filter(|_| inside[i]) else {
            continue;
        };
        let nl = n.dot((light - n).normalize());
        // The intensity the render shows, relative to the vertex colour.
        let intensity = c[1] as f64 / color[1] as f64;
        if nl.abs() < 0.03 {
            at_terminator += 1;
            assert!(
                (intensity - 0.5).abs() < 0.04,
                "pixel ({x}, {y}) on the terminator has {intensity}, not 0.5"
            );
        }
        if nl < -0.5 {
            far_side += 1;
        }
        if intensity < 0.05 {
            black += 1;
            assert!(
                nl < -0.85,
                "pixel ({x}, {y}) is black although dot(N, L) = {nl}"
            );
        }
    }
    eprintln!("Half-Life: {at_terminator} terminator px, {far_side} far-side px, {black} black px");
    assert!(at_terminator > 100, "terminator pixels: {at_terminator}");
    assert!(far_side > 500, "far-side pixels: {far_side}");
    assert!(black > 0, "no pixel faces straight away from the light");
}

#[test]
fn phong_per_vertex_loses_the_highlight_that_per_pixel_phong_keeps_sharp() {
    let mut lab = Lab::new();
    let per_vertex = measured(&scene("phong_a"), |o| o.params = params(&SPECULAR_ONLY));
    let mut per_pixel = per_vertex.clone();
    per_pixel.shader = "Phong_b".into();
    let a = picture(&lab.render(&per_vertex));
    let b = picture(&lab.render(&per_pixel));
    let (mask_a, mask_b) = (a.covered(MAGENTA), b.covered(MAGENTA));
    let (peak_a, peak_b) = (a.peak(&mask_a), b.peak(&mask_b));
    // ks = 0.5: the per-pixel highlight reaches it where R = V.
    assert!(peak_b > 0.45, "per-pixel peak {peak_b}");
    assert!(
        peak_a < 0.75 * peak_b,
        "per-vertex peak {peak_a} vs per-pixel {peak_b}"
    );
    // Sharp: the per-pixel highlight falls from its peak to a twentieth within a
    // small disc, far smaller than the sphere's outline.
    let core_b = highlight_area(&b, 0.5 * peak_b);
    let halo_b = region(&bright(&b, 0.05 * peak_b), b.width);
    let sphere = region(&mask_b, b.width);
    // Missing: between the vertices almost nothing of it is left.
    let core_a = highlight_area(&a, 0.5 * peak_b);
    eprintln!(
        "Phong_a peak {peak_a:.3}, Phong_b peak {peak_b:.3}; pixels over half the \
         per-pixel peak: {core_a} vs {core_b}; per-pixel halo spread {:.1} px, sphere {:.1} px",
        halo_b.major, sphere.major
    );
    assert!(core_b > 10, "per-pixel core {core_b} px");
    assert!(
        halo_b.major < 0.25 * sphere.major,
        "per-pixel halo {halo_b:?} vs sphere {sphere:?}"
    );
    assert!(
        core_a * 10 < core_b,
        "per-vertex core {core_a} px vs per-pixel {core_b} px"
    );
}

#[test]
fn a_higher_specular_exponent_shrinks_the_highlight_monotonically() {
    let mut lab = Lab::new();
    let base = scene("phong_b");
    let mut areas = Vec::new();
    for shininess in [4.0, 8.0, 16.0, 32.0, 64.0, 128.0, 256.0] {
        let s = measured(&base, |o| {
            o.model = Some("sphere".into());
            o.params = params(&[
                SPECULAR_ONLY[0],
                SPECULAR_ONLY[1],
                ("shininess", &[shininess]),
            ]);
        });
        let p = picture(&lab.render(&s));
        let mask = p.covered(MAGENTA);
        // The peak stays ks: the highlight gets smaller, not dimmer.
        assert!(p.peak(&mask) > 0.45, "shininess {shininess}");
        areas.push((shininess, highlight_area(&p, 0.1)));
    }
    eprintln!("highlight area (px over 0.1) by exponent: {areas:?}");
    for w in areas.windows(2) {
        assert!(w[1].1 < w[0].1, "highlight areas by exponent: {areas:?}");
    }
}

#[test]
fn blinn_phong_has_a_larger_highlight_than_phong_at_the_same_exponent() {
    let mut lab = Lab::new();
    for shininess in [16.0, 32.0, 64.0] {
        let edit = |o: &mut shadelab::scene::SceneOverrides| {
            o.model = Some("sphere".into());
            o.params = params(&[
                SPECULAR_ONLY[0],
                SPECULAR_ONLY[1],
                ("shininess", &[shininess]),
            ]);
        };
        let phong = picture(&lab.render(&measured(&scene("phong_b"), edit)));
        let blinn = picture(&lab.render(&measured(&scene("blinnphong"), edit)));
        let (ap, ab) = (highlight_area(&phong, 0.1), highlight_area(&blinn, 0.1));
        eprintln!("shininess {shininess}: Blinn-Phong {ab} px, Phong {ap} px");
        // The angle between N and H is about half the angle between R and V.
        assert!(
            ab as f64 > 2.0 * ap as f64 && ap > 0,
            "shininess {shininess}: Blinn-Phong {ab} px, Phong {ap} px"
        );
    }
}

#[test]
fn toon_has_three_diffuse_levels_and_two_specular_levels() {
    let mut lab = Lab::new();
    let base = scene("toon");
    let (ka, kd) = (0.1f32, 0.8f32);
    let toon = [1.0f32, 0.55, 0.1];
    // Diffuse alone, outline off: exactly the three bands.
    let s = measured(&base, |o| {
        o.params = params(&[("ks", &[0.0]), ("silhouette", &[-1.0])]);
    });
    let p = picture(&lab.render(&s));
    let levels = p.distinct(&p.covered(MAGENTA));
    assert_eq!(levels.len(), 3, "diffuse levels: {levels:?}");
    for level in [0.33f32, 0.66, 1.0] {
        let expected = toon.map(|c| c * (ka + kd * level));
        assert!(
            levels
                .iter()
                .any(|v| (0..3).all(|k| (f32::from_bits(v[k]) - expected[k]).abs() < 1e-5)),
            "no band at level {level}: {levels:?}"
        );
    }
    // Specular alone: off or full.
    let s = measured(&base, |o| {
        o.params = params(&[SPECULAR_ONLY[0], SPECULAR_ONLY[1], ("silhouette", &[-1.0])]);
    });
    let p = picture(&lab.render(&s));
    let levels: Vec<[f32; 3]> = p
        .distinct(&p.covered(MAGENTA))
        .into_iter()
        .map(|v| v.map(f32::from_bits))
        .collect();
    assert_eq!(levels.len(), 2, "specular levels: {levels:?}");
    assert!(
        levels.contains(&[0.0; 3]) && levels.contains(&[0.5; 3]),
        "{levels:?}"
    );
}

#[test]
fn toon_outlines_where_the_view_grazes_the_surface() {
    let mut lab = Lab::new();
    let base = measured(&scene("toon"), |o| {
        o.model = Some("sphere".into());
        o.camera = Some((0.0, 0.0, 3.0));
    });
    let p = picture(&lab.render(&base));
    let inside = interior(&p.covered(MAGENTA), p.width);
    let eye = base.camera.position();
    let (mut outline, mut outline_black) = (0, 0);
    for (i, ((x, y, c), hit)) in p.pixels().zip(sphere_hits(&base)).enumerate() {
        let Some(n) = hit.filter(|_| inside[i]) else {
            continue;
        };
        let vn = (eye - n).normalize().dot(n);
        let is_black = c == [0.0; 3];
        if vn < 0.2 {
            outline += 1;
            outline_black += is_black as usize;
        } else if vn > 0.3 {
            assert!(!is_black, "pixel ({x}, {y}) with dot(V, N) = {vn} is black");
        }
    }
    assert!(outline > 200, "outline pixels: {outline}");
    assert_eq!(outline_black, outline, "grazing pixels that are not black");
    // silhouette = -1 switches the outline off.
    let off = overridden(&base, |o| o.params = params(&[("silhouette", &[-1.0])]));
    let p = picture(&lab.render(&off));
    let black = p.mask(|c| c == [0.0; 3]).iter().filter(|b| **b).count();
    assert_eq!(black, 0);
}

#[test]
fn the_uv_torus_covers_the_analytic_torus_outline() {
    let mut lab = Lab::new();
    let s = measured(&scene("uv"), |_| {});
    let p = picture(&lab.render(&s));
    let covered = p.covered(MAGENTA);
    let vp = view_projection(&s);
    let (w, h) = s.size;
    let analytic: Vec<bool> = (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .map(|(x, y)| {
            let (o, d) = pixel_ray(vp, w, h, x, y);
            hit_torus(o, d, 1.0, 0.25).is_some()
        })
        .collect();
    let total = analytic.iter().filter(|a| **a).count();
    assert!(total > 5000, "the torus covers only {total} px");
    // A pixel may differ only on the outline (inside or outside it by one pixel).
    let inner_edge = boundary(&analytic, w);
    let outside: Vec<bool> = analytic.iter().map(|a| !a).collect();
    let outer_edge = boundary(&outside, w);
    let mut differ = 0;
    for i in 0..covered.len() {
        if covered[i] != analytic[i] {
            differ += 1;
            assert!(
                inner_edge[i] || outer_edge[i],
                "pixel ({}, {}) differs away from the outline",
                i as u32 % w,
                i as u32 / w
            );
        }
    }
    eprintln!("uv-torus vs analytic outline: {differ} of {total} px differ, all on the outline");
    assert!(differ * 100 < total, "{differ} of {total} px differ");
}

#[test]
fn a_flat_normal_map_changes_nothing_and_a_bumpy_one_does() {
    let mut lab = Lab::new();
    let base = scene("uv");
    let render = |lab: &mut Lab, edit: &dyn Fn(&mut shadelab::scene::SceneOverrides)| {
        picture(&lab.render(&measured(&base, |o| edit(o))))
    };
    let smooth = render(&mut lab, &|o| {
        o.params = params(&[("use_normal_map", &[0.0])])
    });
    let flat = render(&mut lab, &|o| o.normal_map = Some("flat".into()));
    let bumpy = render(&mut lab, &|o| o.normal_map = Some("bumpy".into()));
    let covered = smooth.covered(MAGENTA);
    assert_eq!(covered, flat.covered(MAGENTA));
    let diff = |a: &Picture, b: &Picture| -> Vec<f32> {
        a.rgba
            .chunks_exact(4)
            .zip(b.rgba.chunks_exact(4))
            .zip(&covered)
            .filter(|(_, c)| **c)
            .map(|((x, y), _)| (0..3).map(|k| (x[k] - y[k]).abs()).fold(0.0, f32::max))
            .collect()
    };
    // The flat texel is (128, 128, 255): 8 bits cannot hold 0.5, so its normal
    // leans by 2/255 toward T + B; that is the whole difference.
    let flat_diff = diff(&smooth, &flat);
    let worst = flat_diff.iter().copied().fold(0.0, f32::max);
    eprintln!("flat map vs none: max difference {:.2}/255", worst * 255.0);
    assert!(worst < 8.0 / 255.0, "flat map differs by up to {worst}");
    let bumpy_diff = diff(&smooth, &bumpy);
    let changed = bumpy_diff.iter().filter(|d| **d > 8.0 / 255.0).count();
    eprintln!(
        "bumpy map vs none: {changed} of {} px differ by over 8/255",
        bumpy_diff.len()
    );
    assert!(
        changed * 5 > bumpy_diff.len(),
        "bumpy map changed {changed} of {} px",
        bumpy_diff.len()
    );
}

#[test]
fn the_anisotropic_highlight_stretches_across_the_brushing_direction() {
    let mut lab = Lab::new();
    // Seen from +X, the scratches (object-space meridians around Z) run across the
    // picture, horizontally.
    let edit = |o: &mut shadelab::scene::SceneOverrides| {
        o.model = Some("sphere".into());
        o.camera = Some((90.0, 0.0, 3.0));
        o.light = Some([5.0, 1.0, 1.0]);
        o.params = params(&SPECULAR_ONLY);
    };
    let aniso = picture(&lab.render(&measured(&scene("aniso"), edit)));
    let peak = aniso.peak(&aniso.covered(MAGENTA));
    let r = region(&bright(&aniso, 0.25 * peak), aniso.width);
    eprintln!("Aniso highlight: {r:?}");
    assert!(r.count > 50, "{r:?}");
    assert!(r.major > 3.0 * r.minor, "not elongated: {r:?}");
    assert!(
        r.major_axis.y.abs() > 0.9,
        "not across the scratches: {r:?}"
    );
    assert!(r.height > 3 * r.width, "extent {}x{} px", r.width, r.height);
    // Phong under the same light is round: the stretch comes from the model.
    let phong = picture(&lab.render(&measured(&scene("phong_b"), edit)));
    let peak = phong.peak(&phong.covered(MAGENTA));
    let r = region(&bright(&phong, 0.25 * peak), phong.width);
    eprintln!("Phong highlight under the same light: {r:?}");
    assert!(r.major < 1.5 * r.minor, "Phong is elongated too: {r:?}");
}

#[test]
fn cook_torrance_roughness_spreads_the_highlight_and_lowers_its_peak() {
    let mut lab = Lab::new();
    let mut series = Vec::new();
    for m in [0.05, 0.4, 0.5, 0.6] {
        let s = measured(&scene("cooktorrance"), |o| {
            o.params = params(&[
                SPECULAR_ONLY[0],
                SPECULAR_ONLY[1],
                ("ct_terms", &[1.0]),
                ("m", &[m]),
            ]);
        });
        let p = picture(&lab.render(&s));
        let peak = p.peak(&p.covered(MAGENTA));
        let spread = highlight_area(&p, 0.5 * peak);
        series.push((m, peak, spread));
    }
    eprintln!("D only, (m, peak, half-peak area px): {series:?}");
    for w in series.windows(2) {
        assert!(w[1].1 < w[0].1, "peaks by m: {series:?}");
        assert!(w[1].2 > w[0].2, "half-peak areas by m: {series:?}");
    }
}

#[test]
fn cook_torrance_fresnel_energy_falls_with_rho0_and_an_rgb_rho0_tints() {
    let mut lab = Lab::new();
    let base = scene("cooktorrance");
    let mut energies = Vec::new();
    for rho in [1.0, 0.8, 0.5, 0.1] {
        let s = measured(&base, |o| {
            o.params = params(&[
                SPECULAR_ONLY[0],
                SPECULAR_ONLY[1],
                ("ct_terms", &[2.0]),
                ("rho0", &[rho, rho, rho]),
            ]);
        });
        let p = picture(&lab.render(&s));
        energies.push((rho, p.energy(&p.covered(MAGENTA))[1]));
    }
    eprintln!("F only, (rho0, green energy): {energies:?}");
    for w in energies.windows(2) {
        assert!(w[1].1 < w[0].1, "specular energy by rho0: {energies:?}");
    }
    // Full model with a reddish rho0: the highlight is red > green > blue, where a
    // grey rho0 leaves it grey.
    let tinted = measured(&base, |o| {
        o.params = params(&[
            SPECULAR_ONLY[0],
            SPECULAR_ONLY[1],
            ("rho0", &[1.0, 0.5, 0.1]),
        ]);
    });
    let p = picture(&lab.render(&tinted));
    let [r, g, b] = p.energy(&p.covered(MAGENTA));
    assert!(
        r > 1.5 * g && g > 1.5 * b && b > 0.0,
        "energy r {r} g {g} b {b}"
    );
    let grey = measured(&base, |o| o.params = params(&SPECULAR_ONLY));
    let p = picture(&lab.render(&grey));
    let [r, g, b] = p.energy(&p.covered(MAGENTA));
    assert!(
        (r - g).abs() < 1e-3 * r && (g - b).abs() < 1e-3 * g,
        "grey rho0 tints: {r} {g} {b}"
    );
}

#[test]
fn every_scene_renders_without_nan_or_infinity() {
    let mut lab = Lab::new();
    for entry in Scene::available(&lab::scenes_dir()).unwrap() {
        let name = &entry.name;
        let s = entry.load().unwrap();
        let s = overridden(&s, |o| o.size = Some(SIZE));
        let out = lab.render(&s);
        let bad = out.rgba.iter().filter(|v| !v.is_finite()).count();
        assert_eq!(bad, 0, "{name}: {bad} non-finite values");
        assert_eq!((out.nan_pixels, out.inf_pixels), (0, 0), "{name}");
    }
}

/// Renders that put many pixels where the formulas divide by small cosines or take
/// acos and atan at their limits; `Lab::render` fails on any NaN or infinity.
#[test]
fn grazing_and_polar_cases_stay_finite() {
    let mut lab = Lab::new();
    // Cook-Torrance with the light grazing the sphere's outline as seen from the
    // camera (V.N and N.L both near 0 there), very smooth and very rough.
    let ct = scene("cooktorrance");
    for terms in [0.0, 1.0, 2.0] {
        for m in [0.01, 1.0] {
            let s = measured(&ct, |o| {
                o.model = Some("sphere".into());
                o.camera = Some((0.0, 0.0, 3.0));
                o.light = Some([0.0, 0.0, -6.0]);
                o.params = params(&[("ct_terms", &[terms]), ("m", &[m])]);
            });
            lab.render(&s);
        }
    }
    // Aniso looking straight at the pole of its brushing direction, where
    // atan(y, x) has no direction and acos(z) sits at 1.
    let s = measured(&scene("aniso"), |o| {
        o.camera = Some((0.0, 0.0, 3.0));
        o.light = Some([0.0, 0.0, 5.0]);
    });
    lab.render(&s);
}
