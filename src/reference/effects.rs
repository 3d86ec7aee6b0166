//! The shading pieces, one function each, in f64, as docs/lighting-math.md and the
//! assignment write them.
//!
//! In: camera-space unit vectors (N, L, V, ...) and the user parameters. Out:
//! scalar or RGB terms that `program` composes into a problem's colour. Nothing here
//! knows which problem it serves. Cook-Torrance's D and F are evaluated with
//! arccos/cos exactly as the assignment writes them; `beckmann_d_dot` and
//! `schlick_f_dot` are the dot-product forms the shaders use, kept for comparison.
//!
//! Guards, the same as the reference shaders' (glsl/), so that the comparison sees
//! the same function: arguments of `acos` are clamped to [-1, 1] (a dot product of
//! unit vectors can exceed 1 by an ulp; fsAniso clamps too), and Beckmann's
//! cos^2(alpha) is floored at [`COS2_FLOOR`] as in fsCookTorrance (below it the
//! exponential is 0 anyway). `normalize` of a zero vector stays NaN as in GLSL, so
//! that a broken input shows instead of being hidden.

use crate::normal_map::NormalMap;
use glam::{DVec2, DVec3};
use std::f64::consts::PI;

/// `reflect(I, N)` as GLSL defines it: `I - 2 dot(N, I) N`.
pub fn reflect(i: DVec3, n: DVec3) -> DVec3 {
    i - 2.0 * n.dot(i) * n
}

/// GLSL `normalize`: x / length(x), NaN for the zero vector.
pub fn normalize(x: DVec3) -> DVec3 {
    x / x.length()
}

/// Lambert's cosine: max(N.L, 0).
pub fn lambert(n: DVec3, l: DVec3) -> f64 {
    n.dot(l).max(0.0)
}

/// Valve's Half-Life wrap: 0.5 N.L + 0.5, half intensity at the terminator.
pub fn half_life(n: DVec3, l: DVec3) -> f64 {
    0.5 * n.dot(l) + 0.5
}

/// Phong's specular lobe, zero where the light is behind the surface.
pub fn phong_specular(n: DVec3, l: DVec3, v: DVec3, shininess: f64) -> f64 {
    if lambert(n, l) > 0.0 {
        reflect(-l, n).dot(v).max(0.0).powf(shininess)
    } else {
        0.0
    }
}

/// Blinn's half-vector lobe, zero where the light is behind the surface.
pub fn blinn_phong_specular(n: DVec3, l: DVec3, v: DVec3, shininess: f64) -> f64 {
    if lambert(n, l) > 0.0 {
        n.dot(normalize(l + v)).max(0.0).powf(shininess)
    } else {
        0.0
    }
}

/// Toon diffuse levels: three steps at 0.33 and 0.66.
pub fn toon_diffuse_level(d: f64) -> f64 {
    if d > 0.66 {
        1.0
    } else if d > 0.33 {
        0.66
    } else {
        0.33
    }
}

/// Toon specular levels: two steps at 0.5.
pub fn toon_specular_level(s: f64) -> f64 {
    if s > 0.5 {
        1.0
    } else {
        0.0
    }
}

/// The silhouette test: true where the outline is drawn (V.N below the threshold).
pub fn is_silhouette(v: DVec3, n: DVec3, threshold: f64) -> bool {
    v.dot(n) < threshold
}

/// Radii of the uv-torus.
pub const TORUS_R: f64 = 1.0;
pub const TORUS_SMALL_R: f64 = 0.25;

/// The analytic uv-torus at (u, v): position and the unnormalised frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TorusFrame {
    pub position: DVec3,
    /// dp/du.
    pub tangent: DVec3,
    /// dp/dv.
    pub bitangent: DVec3,
    /// tangent x bitangent (outward).
    pub normal: DVec3,
}

/// p(u, v) = ((R + r cos v) cos u, (R + r cos v) sin u, r sin v) and its partials.
pub fn torus_frame(u: f64, v: f64) -> TorusFrame {
    let (su, cu) = u.sin_cos();
    let (sv, cv) = v.sin_cos();
    let ring = TORUS_R + TORUS_SMALL_R * cv;
    let tangent = DVec3::new(-ring * su, ring * cu, 0.0);
    let bitangent = DVec3::new(
        -TORUS_SMALL_R * sv * cu,
        -TORUS_SMALL_R * sv * su,
        TORUS_SMALL_R * cv,
    );
    TorusFrame {
        position: DVec3::new(ring * cu, ring * su, TORUS_SMALL_R * sv),
        tangent,
        bitangent,
        normal: tangent.cross(bitangent),
    }
}

/// The normal-map coordinate of the uv-torus: (4u / 2pi, v / 2pi).
pub fn torus_texcoord(uv: DVec2) -> DVec2 {
    DVec2::new(4.0 * uv.x / (2.0 * PI), uv.y / (2.0 * PI))
}

/// `texture(texNormalMap, tc)` with the runner's sampler: bilinear, repeat wrap in
/// both directions, texel centres at (i + 0.5) / size, no mipmaps, UNORM texels.
/// Row 0 is t = 0. Returns RGBA in [0, 1].
pub fn sample_bilinear_repeat(map: &NormalMap, tc: DVec2) -> [f64; 4] {
    let (w, h) = (map.width as i64, map.height as i64);
    let x = tc.x * w as f64 - 0.5;
    let y = tc.y * h as f64 - 0.5;
    let (x0, y0) = (x.floor(), y.floor());
    let (fx, fy) = (x - x0, y - y0);
    let texel = |i: i64, j: i64| {
        let (i, j) = (i.rem_euclid(w) as usize, j.rem_euclid(h) as usize);
        let at = (j * w as usize + i) * 4;
        let px = &map.rgba8[at..at + 4];
        [0, 1, 2, 3].map(|c| px[c] as f64 / 255.0)
    };
    let (x0, y0) = (x0 as i64, y0 as i64);
    let (a, b, c, d) = (
        texel(x0, y0),
        texel(x0 + 1, y0),
        texel(x0, y0 + 1),
        texel(x0 + 1, y0 + 1),
    );
    [0, 1, 2, 3].map(|k| {
        let top = a[k] + (b[k] - a[k]) * fx;
        let bottom = c[k] + (d[k] - c[k]) * fx;
        top + (bottom - top) * fy
    })
}

/// A normal-map texel's RGB expanded to a unit tangent-space normal.
pub fn decode_normal(rgba: [f64; 4]) -> DVec3 {
    normalize(DVec3::new(rgba[0], rgba[1], rgba[2]) * 2.0 - DVec3::ONE)
}

/// Tangent space (T, B, N as x, y, z) -> the frame's space, normalised.
pub fn tangent_to_frame(n: DVec3, t: DVec3, b: DVec3, nn: DVec3) -> DVec3 {
    normalize(n.x * t + n.y * b + n.z * nn)
}

/// The spherical brushing direction of Heidrich-Seidel at object-space point p:
/// u = acos(z), v = atan(y, x) on the unit sphere, T = dp/du with p(u, v) =
/// (sin u cos v, sin u sin v, cos u). At the poles atan(0, 0) is undefined in GLSL;
/// here it is 0 (IEEE atan2), so T is (+-1, 0, 0) there: finite, one of the
/// directions the neighbourhood's T tends to.
pub fn brushing_direction(p: DVec3) -> DVec3 {
    let q = normalize(p);
    let u = q.z.clamp(-1.0, 1.0).acos();
    let v = q.y.atan2(q.x);
    let (su, cu) = u.sin_cos();
    let (sv, cv) = v.sin_cos();
    DVec3::new(cu * cv, cu * sv, -su)
}

/// Heidrich-Seidel diffuse and specular factors for fibre direction T:
/// diff = sqrt(1 - (L.T)^2), spec = max(diff sqrt(1 - (V.T)^2) - (L.T)(V.T), 0).
pub fn heidrich_seidel(l: DVec3, v: DVec3, t: DVec3) -> (f64, f64) {
    let lt = l.dot(t);
    let vt = v.dot(t);
    let diff = (1.0 - lt * lt).max(0.0).sqrt();
    let spec = (diff * (1.0 - vt * vt).max(0.0).sqrt() - lt * vt).max(0.0);
    (diff, spec)
}

/// The floor on cos^2(alpha) in Beckmann D (fsCookTorrance's `max(NH * NH, 1e-8)`).
pub const COS2_FLOOR: f64 = 1e-8;

/// Beckmann D with alpha = arccos(N.H), as the assignment writes it.
pub fn beckmann_d(nh: f64, m: f64) -> f64 {
    let alpha = nh.clamp(-1.0, 1.0).acos();
    let c = alpha.cos();
    let c2 = (c * c).max(COS2_FLOOR);
    let gamma = (1.0 - c2) / (c2 * m * m);
    (-gamma).exp() / (PI * m * m * c2 * c2)
}

/// Beckmann D from the dot product alone (the shaders' form).
pub fn beckmann_d_dot(nh: f64, m: f64) -> f64 {
    let nh2 = (nh * nh).max(COS2_FLOOR);
    (-(1.0 - nh2) / (nh2 * m * m)).exp() / (PI * m * m * nh2 * nh2)
}

/// Schlick's Fresnel with phi = arccos(N.V), as the assignment writes it.
pub fn schlick_f(rho0: DVec3, vn: f64) -> DVec3 {
    let phi = vn.clamp(-1.0, 1.0).acos();
    rho0 + (DVec3::ONE - rho0) * (1.0 - phi.cos()).powi(5)
}

/// Schlick's Fresnel from the dot product alone (the shaders' form).
pub fn schlick_f_dot(rho0: DVec3, vn: f64) -> DVec3 {
    rho0 + (DVec3::ONE - rho0) * (1.0 - vn).powi(5)
}

/// The Cook-Torrance geometry term min(1, 2 NH VN / VH, 2 NH NL / VH).
pub fn geometry_g(nh: f64, vn: f64, nl: f64, vh: f64) -> f64 {
    1.0f64.min((2.0 * nh * vn / vh).min(2.0 * nh * nl / vh))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit(x: f64, y: f64, z: f64) -> DVec3 {
        DVec3::new(x, y, z).normalize()
    }

    #[test]
    fn half_life_is_half_at_the_terminator_and_full_facing_the_light() {
        let n = DVec3::Z;
        assert_eq!(half_life(n, DVec3::X), 0.5);
        assert_eq!(half_life(n, DVec3::Z), 1.0);
        assert_eq!(half_life(n, -DVec3::Z), 0.0);
        assert_eq!(lambert(n, DVec3::X), 0.0);
    }

    #[test]
    fn phong_highlight_peaks_where_the_reflection_meets_the_view() {
        let n = DVec3::Z;
        let l = unit(1.0, 0.0, 1.0);
        let mirror = unit(-1.0, 0.0, 1.0);
        assert!((phong_specular(n, l, mirror, 32.0) - 1.0).abs() < 1e-13);
        // Away from the mirror direction the lobe falls off, faster with shininess.
        let off = unit(-1.0, 0.2, 1.0);
        let (s8, s64) = (
            phong_specular(n, l, off, 8.0),
            phong_specular(n, l, off, 64.0),
        );
        assert!(s64 < s8 && s8 < 1.0);
        // No highlight with the light behind the surface, even in the mirror direction.
        assert_eq!(
            phong_specular(n, unit(1.0, 0.0, -1.0), unit(-1.0, 0.0, -1.0), 1.0),
            0.0
        );
        // Blinn-Phong peaks at the same place: there H = N.
        assert!((blinn_phong_specular(n, l, mirror, 32.0) - 1.0).abs() < 1e-13);
    }

    #[test]
    fn toon_levels_are_the_documented_steps() {
        assert_eq!(toon_diffuse_level(0.9), 1.0);
        assert_eq!(toon_diffuse_level(0.66), 0.66);
        assert_eq!(toon_diffuse_level(0.5), 0.66);
        assert_eq!(toon_diffuse_level(0.33), 0.33);
        assert_eq!(toon_diffuse_level(0.0), 0.33);
        assert_eq!(toon_specular_level(0.51), 1.0);
        assert_eq!(toon_specular_level(0.5), 0.0);
        assert!(is_silhouette(DVec3::X, DVec3::Z, 0.25));
        assert!(!is_silhouette(DVec3::Z, DVec3::Z, 0.25));
        assert!(
            !is_silhouette(-DVec3::Z, DVec3::Z, -1.0),
            "-1 switches the outline off"
        );
    }

    #[test]
    fn cook_torrance_acos_form_equals_the_dot_form() {
        let rho0 = DVec3::new(0.8, 0.5, 0.1);
        for m in [0.01, 0.05, 0.25, 0.4, 0.6] {
            for i in 1..=1000 {
                let nh = i as f64 / 1000.0;
                let (a, b) = (beckmann_d(nh, m), beckmann_d_dot(nh, m));
                assert!(a.is_finite() && b.is_finite());
                // Relative to the peak 1 / (pi m^2) where D is large, absolute below.
                assert!(
                    (a - b).abs() <= 1e-12 * b.abs().max(1.0),
                    "D at m {m}, N.H {nh}: {a} vs {b}"
                );
            }
        }
        for i in 0..=1000 {
            let vn = i as f64 / 1000.0;
            let (a, b) = (schlick_f(rho0, vn), schlick_f_dot(rho0, vn));
            assert!((a - b).abs().max_element() < 1e-12, "F at {vn}");
        }
        // The clamp keeps acos defined one ulp above 1, where the dot form is fine.
        let above = 1.0f64 + f64::EPSILON;
        assert!((beckmann_d(above, 0.25) - beckmann_d_dot(1.0, 0.25)).abs() < 1e-12);
        assert!(schlick_f(rho0, above).is_finite());
    }

    #[test]
    fn beckmann_d_peaks_at_n_dot_h_one() {
        let m: f64 = 0.25;
        let peak = beckmann_d(1.0, m);
        assert!((peak - 1.0 / (PI * m * m)).abs() < 1e-12);
        assert!(beckmann_d(0.95, m) < peak);
        // Fresnel: rho0 head-on, 1 at grazing.
        let rho0 = DVec3::splat(0.2);
        assert!((schlick_f(rho0, 1.0) - rho0).abs().max_element() < 1e-15);
        assert!((schlick_f(rho0, 0.0) - DVec3::ONE).abs().max_element() < 1e-15);
        assert_eq!(geometry_g(1.0, 1.0, 1.0, 1.0), 1.0);
        assert!((geometry_g(0.9, 0.1, 0.8, 0.5) - 0.36).abs() < 1e-15);
    }

    #[test]
    fn torus_frame_is_the_derivative_of_the_position() {
        let h = 1e-6;
        for &(u, v) in &[(0.0, 0.0), (1.0, 2.0), (3.0, 5.5), (6.0, 0.3)] {
            let f = torus_frame(u, v);
            let du = (torus_frame(u + h, v).position - torus_frame(u - h, v).position) / (2.0 * h);
            let dv = (torus_frame(u, v + h).position - torus_frame(u, v - h).position) / (2.0 * h);
            assert!((du - f.tangent).length() < 1e-8);
            assert!((dv - f.bitangent).length() < 1e-8);
            // The normal points away from the tube's centre line.
            let centre = DVec3::new(u.cos(), u.sin(), 0.0) * TORUS_R;
            let outward = (f.position - centre).normalize();
            assert!((f.normal.normalize() - outward).length() < 1e-12);
        }
        // The seams close: u and v at 0 and 2 pi give the same frame.
        let (a, b) = (torus_frame(0.0, 0.0), torus_frame(2.0 * PI, 2.0 * PI));
        assert!((a.position - b.position).length() < 1e-15);
        assert!((a.normal - b.normal).length() < 1e-15);
    }

    #[test]
    fn bilinear_repeat_sampling_matches_the_gpu_convention() {
        // 2x2 texels: red channel 0, 255 on the top row, 51, 102 on the bottom row.
        let map = NormalMap {
            name: "t".into(),
            width: 2,
            height: 2,
            rgba8: vec![0, 0, 0, 255, 255, 0, 0, 255, 51, 0, 0, 255, 102, 0, 0, 255],
        };
        let red = |s: f64, t: f64| sample_bilinear_repeat(&map, DVec2::new(s, t))[0];
        // Texel centres return the texel.
        assert!((red(0.25, 0.25) - 0.0).abs() < 1e-15);
        assert!((red(0.75, 0.25) - 1.0).abs() < 1e-15);
        assert!((red(0.25, 0.75) - 0.2).abs() < 1e-15);
        // Halfway between two centres: the mean.
        assert!((red(0.5, 0.25) - 0.5).abs() < 1e-15);
        // At s = 0 the left texel blends with the right one across the wrap.
        assert!((red(0.0, 0.25) - 0.5).abs() < 1e-15);
        // Repeat: shifting by whole periods changes nothing.
        assert!((red(0.6 + 3.0, 0.1 - 2.0) - red(0.6, 0.1)).abs() < 1e-12);
        // A flat texel (128, 128, 255) decodes to nearly +Z.
        let n = decode_normal([128.0 / 255.0, 128.0 / 255.0, 1.0, 1.0]);
        assert!((n - DVec3::Z).length() < 0.01);
    }

    #[test]
    fn brushing_direction_is_tangent_to_the_sphere_and_finite_at_the_poles() {
        for p in [
            DVec3::new(0.3, 0.4, 0.5),
            DVec3::new(0.0, 1.0, 0.0),
            DVec3::new(0.0, -1.0, 0.2),
            DVec3::new(-1.0, 0.0, 0.0),
        ] {
            let t = brushing_direction(p);
            assert!((t.length() - 1.0).abs() < 1e-12);
            assert!(t.dot(p).abs() < 1e-12, "T is tangent at {p}");
        }
        for pole in [
            DVec3::Z,
            -DVec3::Z,
            DVec3::new(0.0, 0.0, 1e-100),
            DVec3::new(0.0, -0.0, -2.0),
        ] {
            let t = brushing_direction(pole);
            assert!(
                t.is_finite() && (t.length() - 1.0).abs() < 1e-12,
                "{pole}: {t}"
            );
        }
        // Heidrich-Seidel: light along the fibre gives no diffuse; perpendicular, full.
        let (d, _) = heidrich_seidel(DVec3::X, DVec3::Z, DVec3::X);
        assert_eq!(d, 0.0);
        let (d, s) = heidrich_seidel(DVec3::Z, unit(0.0, 1.0, 1.0), DVec3::X);
        assert_eq!(d, 1.0);
        assert!((s - 1.0).abs() < 1e-15);
    }
}
