//! Fitting a problem's model family to a student's picture.
//!
//! In: a view's [`Geometry`], the student's float RGBA pixels and a [`Family`]
//! (which model, evaluated how). Out: a [`Fit`]: the family's linear weights per
//! channel (ambient, diffuse, specular, ...) found by linear least squares, its
//! one nonlinear constant (the specular exponent, Beckmann's m) found by a
//! search in log space, and the fitted picture. The family leaves free what the
//! assignment leaves to the student: every weight per colour channel (so light
//! and object colours are absorbed), the exponent or m, and whether the specular
//! term is gated by N.L > 0, multiplied by N.L, or neither. Refuses nothing: a
//! family that cannot explain a picture fits it badly, which `judge` reports.

use super::views::{Covered, Geometry, VertexGeometry};
use crate::normal_map::NormalMap;
use crate::reference::effects::{
    self, beckmann_d_dot, geometry_g, heidrich_seidel, normalize, reflect,
};
use glam::DVec3;
use std::f64::consts::PI;

/// At most this many linear terms per family.
const MAX_TERMS: usize = 4;

/// Which model a family is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Model {
    /// The vertex colour as it is.
    Unlit,
    /// 0.5 N.L + 0.5 times the colour, plus an ambient colour.
    HalfLife,
    Phong,
    BlinnPhong,
    /// Heidrich-Seidel with the spherical brushing direction.
    Aniso,
    /// Beckmann D, Schlick F (rho0 per channel, linear), the geometry term.
    CookTorrance,
}

impl Model {
    /// The names of the linear terms, in order.
    pub fn terms(self) -> &'static [&'static str] {
        match self {
            Model::Unlit => &["colour"],
            Model::HalfLife => &["half_life", "ambient"],
            Model::Phong | Model::BlinnPhong | Model::Aniso => &["ambient", "diffuse", "specular"],
            Model::CookTorrance => &["ambient", "diffuse", "specular_rho0", "specular_grazing"],
        }
    }

    /// The nonlinear constant's name and search range (log-spaced), if any.
    pub fn nonlinear(self) -> Option<(&'static str, f64, f64)> {
        match self {
            Model::Phong | Model::BlinnPhong | Model::Aniso => Some(("exponent", 0.5, 4096.0)),
            Model::CookTorrance => Some(("m", 0.02, 1.5)),
            _ => None,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Model::Unlit => "unlit colour",
            Model::HalfLife => "Half-Life",
            Model::Phong => "Phong",
            Model::BlinnPhong => "Blinn-Phong",
            Model::Aniso => "Heidrich-Seidel anisotropic",
            Model::CookTorrance => "Cook-Torrance",
        }
    }
}

/// How the specular term meets the light's side of the surface.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Gate {
    /// Zero where N.L <= 0 (the reference shaders).
    Gated,
    /// The lobe alone.
    Ungated,
    /// Times max(N.L, 0), as in the rendering equation.
    TimesNl,
}

/// Where and how the model is evaluated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Family {
    pub model: Model,
    /// Evaluated at the vertices and interpolated (Gouraud).
    pub per_vertex: bool,
    /// The interpolated normal is renormalised in the fragment stage.
    pub renormalised: bool,
    /// The uv-torus normal comes from the normal map.
    pub normal_map: bool,
    /// The light is the framework's `light_direction` (one direction for
    /// every point, the handout's "light direction"), not the direction to
    /// `light_position` from each point.
    pub directional: bool,
}

impl Family {
    pub fn per_pixel(model: Model) -> Family {
        Family {
            model,
            per_vertex: false,
            renormalised: true,
            normal_map: false,
            directional: false,
        }
    }
}

/// The unit vectors at one point: normal, light, view, colour, fibre.
#[derive(Debug, Clone, Copy)]
struct Shading {
    n: DVec3,
    l: DVec3,
    v: DVec3,
    c: DVec3,
    fibre: DVec3,
}

type Terms = [DVec3; MAX_TERMS];

fn lobe(model: Model, s: &Shading, theta: f64, gate: Gate) -> Terms {
    let nl = s.n.dot(s.l);
    let diffuse = s.c * nl.max(0.0);
    let z = DVec3::ZERO;
    match model {
        Model::Unlit => [s.c, z, z, z],
        Model::HalfLife => [s.c * effects::half_life(s.n, s.l), DVec3::ONE, z, z],
        // One formula for the exponent models: the split the fit's fast path uses.
        Model::Phong | Model::BlinnPhong | Model::Aniso => {
            Split::of(model, s).map_or([s.c, diffuse, z, z], |split| split.terms(theta, gate))
        }
        Model::CookTorrance => {
            let vn = s.v.dot(s.n);
            if nl <= 0.0 || vn <= 0.0 {
                return [s.c, diffuse, z, z];
            }
            let h = normalize(s.l + s.v);
            let nh = s.n.dot(h);
            let g = geometry_g(nh, vn, nl, s.v.dot(h));
            // The reference multiplies the handout's D F G / (pi (V.N)(N.L))
            // by N.L, as the rendering equation does; `Ungated` is the
            // handout's formula as written, without it. Both are accepted.
            let times_nl = if gate == Gate::Ungated { 1.0 } else { nl };
            let base = beckmann_d_dot(nh, theta) * g / (PI * (vn * nl).max(1e-12)) * times_nl;
            let x5 = (1.0 - vn).powi(5);
            [
                s.c,
                diffuse,
                DVec3::splat(base * (1.0 - x5)),
                DVec3::splat(base * x5),
            ]
        }
    }
}

/// One shading point of a model whose only nonlinear constant is an exponent
/// on a base (Phong, Blinn-Phong, Heidrich-Seidel), with everything that does
/// not depend on the exponent worked out: the colour and diffuse terms, the
/// logarithm of the base, and the specular term's factor under each gate. The
/// specular term is then `exp(theta * ln_base) * factor[gate]`, the same
/// number as `lobe` computes, at one `exp` per point and exponent.
#[derive(Debug, Clone, Copy)]
struct Split {
    colour: DVec3,
    diffuse: DVec3,
    ln_base: f64,
    /// By [`Gate`]: gated, ungated, times N.L.
    factor: [f64; 3],
}

impl Split {
    fn of(model: Model, s: &Shading) -> Option<Split> {
        let nl = s.n.dot(s.l);
        let (base, diffuse, factor) = match model {
            Model::Phong | Model::BlinnPhong => {
                let base = if model == Model::Phong {
                    reflect(-s.l, s.n).dot(s.v)
                } else {
                    s.n.dot(normalize(s.l + s.v))
                };
                let gated = if nl <= 0.0 { 0.0 } else { 1.0 };
                (base, s.c * nl.max(0.0), [gated, 1.0, nl.max(0.0)])
            }
            Model::Aniso => {
                // The diffuse term is guarded by max(N.L, 0) against light
                // from behind; the highlight is too (the reference, times
                // N.L), or cut where N.L <= 0, or left alone.
                let (diff, hs) = heidrich_seidel(s.l, s.v, s.fibre);
                let shadow = nl.max(0.0);
                let gated = if nl <= 0.0 { 0.0 } else { 1.0 };
                (hs, s.c * diff * shadow, [gated, 1.0, shadow])
            }
            _ => return None,
        };
        Some(Split {
            colour: s.c,
            diffuse,
            ln_base: base.max(0.0).ln(),
            factor,
        })
    }

    fn terms(&self, theta: f64, gate: Gate) -> Terms {
        let g = match gate {
            Gate::Gated => 0,
            Gate::Ungated => 1,
            Gate::TimesNl => 2,
        };
        let spec = (theta * self.ln_base).exp() * self.factor[g];
        [self.colour, self.diffuse, DVec3::splat(spec), DVec3::ZERO]
    }
}

/// A point's shading split for the fast path: at the pixel or at the corners.
#[derive(Debug, Clone, Copy)]
enum SplitPoint {
    Pixel(Split),
    Corners([Split; 3], DVec3),
}

/// Per compared pixel, what a family needs, prepared once per family and view.
pub struct Prepared {
    pub family: Family,
    /// Per point: the shading at the pixel, or at the three corners.
    points: Vec<Point>,
    /// The student's pixel per point, and per channel whether it takes part
    /// in the fit: a channel takes part where it is neither clamped at 0 nor
    /// at 1, so a channel that is black everywhere (a red material) is fitted
    /// to nothing and decides nothing about the others.
    target: Vec<[f64; 3]>,
    fitted: Vec<[bool; 3]>,
    pub pixels: Vec<usize>,
    /// The same points split for the exponent models, where they apply.
    split: Option<Vec<SplitPoint>>,
}

enum Point {
    Pixel(Shading),
    Corners([Shading; 3], DVec3),
}

fn shading_at(g: &VertexGeometry, geo: &Geometry, fam: Family, map: Option<&NormalMap>) -> Shading {
    let mut n = if fam.renormalised {
        normalize(g.normal)
    } else {
        g.normal
    };
    if fam.normal_map {
        if let Some(map) = map {
            let texel = effects::sample_bilinear_repeat(map, effects::torus_texcoord(g.uv));
            n = effects::tangent_to_frame(
                effects::decode_normal(texel),
                normalize(g.tangent),
                normalize(g.bitangent),
                n,
            );
        }
    }
    let fibre = if fam.model == Model::Aniso {
        effects::brushing_direction(g.object_position)
    } else {
        DVec3::ZERO
    };
    Shading {
        n,
        l: match fam.directional {
            true => geo.light_direction,
            false => normalize(geo.light - g.position),
        },
        v: normalize(-g.position),
        c: g.color,
        fibre,
    }
}

impl Prepared {
    /// `rgba` is the student's picture; `compare[pixel]` says which pixels count.
    pub fn new(
        geometry: &Geometry,
        family: Family,
        rgba: &[f32],
        compare: &[bool],
        normal_map: Option<&NormalMap>,
        fibre_matrix: glam::DMat3,
    ) -> Prepared {
        let (mut points, mut target, mut fitted, mut pixels) = (vec![], vec![], vec![], vec![]);
        for c in geometry.covered.iter().filter(|c| compare[c.pixel]) {
            let p = &rgba[c.pixel * 4..c.pixel * 4 + 3];
            let y = [p[0] as f64, p[1] as f64, p[2] as f64];
            points.push(point(geometry, c, family, normal_map, fibre_matrix));
            fitted.push(y.map(|v| v.is_finite() && v < 0.999 && v > 0.0005));
            target.push(y);
            pixels.push(c.pixel);
        }
        let split = points
            .iter()
            .map(|p| match p {
                Point::Pixel(s) => Some(SplitPoint::Pixel(Split::of(family.model, s)?)),
                Point::Corners(s, w) => {
                    let [a, b, c] = s.map(|s| Split::of(family.model, &s));
                    Some(SplitPoint::Corners([a?, b?, c?], *w))
                }
            })
            .collect();
        Prepared {
            family,
            points,
            target,
            fitted,
            pixels,
            split,
        }
    }

    fn terms(&self, i: usize, theta: f64, gate: Gate) -> Terms {
        if let Some(split) = &self.split {
            return match &split[i] {
                SplitPoint::Pixel(s) => s.terms(theta, gate),
                SplitPoint::Corners(s, w) => {
                    let t = s.map(|s| s.terms(theta, gate));
                    std::array::from_fn(|k| t[0][k] * w.x + t[1][k] * w.y + t[2][k] * w.z)
                }
            };
        }
        match &self.points[i] {
            Point::Pixel(s) => lobe(self.family.model, s, theta, gate),
            Point::Corners(s, w) => {
                let t = s.map(|s| lobe(self.family.model, &s, theta, gate));
                std::array::from_fn(|k| t[0][k] * w.x + t[1][k] * w.y + t[2][k] * w.z)
            }
        }
    }
}

fn point(
    g: &Geometry,
    c: &Covered,
    fam: Family,
    map: Option<&NormalMap>,
    fm: glam::DMat3,
) -> Point {
    let fix = |mut s: Shading| {
        if fam.model == Model::Aniso {
            s.fibre = normalize(fm * s.fibre);
        }
        s
    };
    if fam.per_vertex {
        let s = g.corners(c).map(|v| fix(shading_at(v, g, fam, map)));
        Point::Corners(s, c.weights)
    } else {
        Point::Pixel(fix(shading_at(&g.at(c), g, fam, map)))
    }
}

/// A family fitted to a picture.
#[derive(Debug, Clone)]
pub struct Fit {
    pub family: Family,
    pub gate: Gate,
    /// The nonlinear constant, when the model has one.
    pub theta: Option<f64>,
    /// Per term, the RGB weight.
    pub weights: Vec<DVec3>,
    /// Per prepared point, the fitted colour (unclamped).
    pub model: Vec<DVec3>,
    /// Root-mean-square residual over the fitted pixels and channels.
    pub rms: f64,
}

impl Fit {
    /// The term's weight as one number (the mean of the channels).
    pub fn weight(&self, term: &str) -> Option<f64> {
        let k = self.family.model.terms().iter().position(|t| *t == term)?;
        let w = self.weights[k];
        Some((w.x + w.y + w.z) / 3.0)
    }
}

/// Least squares per channel for a fixed nonlinear constant and gate, over
/// every `stride`-th point of each view in `ps` (one view, or all the
/// views of a problem for constants they share).
fn solve(ps: &[&Prepared], theta: f64, gate: Gate, stride: usize) -> (Vec<DVec3>, f64) {
    let k = ps.first().map_or(0, |p| p.family.model.terms().len());
    let mut ata = [[[0.0; MAX_TERMS]; MAX_TERMS]; 3];
    let mut aty = [[0.0; MAX_TERMS]; 3];
    let mut yty = [0.0; 3];
    let mut rows = 0usize;
    for p in ps {
        for i in (0..p.points.len())
            .step_by(stride)
            .filter(|i| p.fitted[*i].iter().any(|f| *f))
        {
            let t = p.terms(i, theta, gate);
            for ch in (0..3).filter(|ch| p.fitted[i][*ch]) {
                rows += 1;
                let y = p.target[i][ch];
                yty[ch] += y * y;
                for a in 0..k {
                    aty[ch][a] += t[a][ch] * y;
                    for b in a..k {
                        ata[ch][a][b] += t[a][ch] * t[b][ch];
                    }
                }
            }
        }
    }
    for m in ata.iter_mut() {
        for a in 0..k {
            for b in 0..a {
                m[a][b] = m[b][a];
            }
        }
    }
    let weights: Vec<DVec3> = {
        let per_channel: Vec<[f64; MAX_TERMS]> =
            (0..3).map(|ch| gauss(ata[ch], aty[ch], k)).collect();
        (0..k)
            .map(|a| DVec3::new(per_channel[0][a], per_channel[1][a], per_channel[2][a]))
            .collect()
    };
    // The squared residual from the normal equations, |y|^2 - 2 w.A'y + w'A'Aw,
    // without a second pass over the pixels.
    let mut sum = 0.0;
    for ch in 0..3 {
        let w: Vec<f64> = weights.iter().map(|w| w[ch]).collect();
        let mut r = yty[ch];
        for a in 0..k {
            r -= 2.0 * w[a] * aty[ch][a];
            for b in 0..k {
                r += w[a] * ata[ch][a][b] * w[b];
            }
        }
        sum += r.max(0.0);
    }
    // Over the fitted channel values (rows counts each once).
    (weights, (sum / rows.max(1) as f64).sqrt())
}

fn eval(weights: &[DVec3], t: &Terms) -> DVec3 {
    weights.iter().zip(t).map(|(w, t)| *w * *t).sum()
}

/// Solves the k x k system by Gaussian elimination with partial pivoting; a
/// term that no pixel exercises (a zero column) gets weight 0.
fn gauss(
    mut a: [[f64; MAX_TERMS]; MAX_TERMS],
    mut b: [f64; MAX_TERMS],
    k: usize,
) -> [f64; MAX_TERMS] {
    let scale = (0..k).map(|i| a[i][i]).fold(0.0, f64::max).max(1e-300);
    for (i, row) in a.iter_mut().enumerate().take(k) {
        row[i] += scale * 1e-12;
    }
    for col in 0..k {
        let pivot = (col..k)
            .max_by(|x, y| a[*x][col].abs().total_cmp(&a[*y][col].abs()))
            .unwrap_or(col);
        a.swap(col, pivot);
        b.swap(col, pivot);
        if a[col][col].abs() < scale * 1e-14 {
            continue;
        }
        for r in col + 1..k {
            let f = a[r][col] / a[col][col];
            for c in col..k {
                a[r][c] -= f * a[col][c];
            }
            b[r] -= f * b[col];
        }
    }
    let mut x = [0.0; MAX_TERMS];
    for r in (0..k).rev() {
        if a[r][r].abs() < scale * 1e-14 {
            continue;
        }
        let s: f64 = (r + 1..k).map(|c| a[r][c] * x[c]).sum();
        x[r] = (b[r] - s) / a[r][r];
    }
    x
}

/// The minimum of `f` on [a, b] by golden-section search: where, and its value.
fn golden(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64) -> (f64, f64) {
    let phi = 0.5 * (5f64.sqrt() - 1.0);
    let (mut c, mut d) = (b - phi * (b - a), a + phi * (b - a));
    let (mut fc, mut fd) = (f(c), f(d));
    for _ in 0..22 {
        if fc < fd {
            b = d;
            d = c;
            fd = fc;
            c = b - phi * (b - a);
            fc = f(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + phi * (b - a);
            fd = f(d);
        }
    }
    let x = 0.5 * (a + b);
    (x, f(x))
}

/// Fits the family: per gate a coarse grid of the nonlinear constant and a
/// golden-section search around its best; the lowest residual wins.
pub fn fit(p: &Prepared) -> Fit {
    let (gate, theta, weights, rms) = constants(&[p]);
    Fit::with(p, gate, theta, weights, Some(rms))
}

/// The constants of `family` fitted over all of a problem's views at once
/// (the student's constants are the same in every view): a term one view
/// cannot show, such as a small highlight between the vertices of a coarse
/// mesh, is fitted from the views that show it. Then applied to each view.
pub fn fit_joint(ps: &[&Prepared]) -> Vec<Fit> {
    let (gate, theta, weights, _) = constants(ps);
    ps.iter()
        .map(|p| Fit::with(p, gate, theta, weights.clone(), None))
        .collect()
}

impl Fit {
    /// The fit of given constants to one view: the model at each point,
    /// and `rms` where the solve already has it, else the residual over
    /// the view's fitted pixels and channels.
    fn with(
        p: &Prepared,
        gate: Gate,
        theta: Option<f64>,
        weights: Vec<DVec3>,
        rms: Option<f64>,
    ) -> Fit {
        let model: Vec<DVec3> = (0..p.points.len())
            .map(|i| eval(&weights, &p.terms(i, theta.unwrap_or(1.0), gate)))
            .collect();
        let rms = rms.unwrap_or_else(|| {
            let (mut sum, mut rows) = (0.0, 0usize);
            for (i, m) in model.iter().enumerate() {
                for ch in (0..3).filter(|ch| p.fitted[i][*ch]) {
                    sum += (m[ch] - p.target[i][ch]).powi(2);
                    rows += 1;
                }
            }
            (sum / rows.max(1) as f64).sqrt()
        });
        Fit {
            family: p.family,
            gate,
            theta,
            weights,
            model,
            rms,
        }
    }
}

/// The gate, nonlinear constant, weights and residual of the family of
/// `ps` (views of one family), over all of them.
fn constants(ps: &[&Prepared]) -> (Gate, Option<f64>, Vec<DVec3>, f64) {
    let model = ps[0].family.model;
    let gates: &[Gate] = match model {
        Model::Phong | Model::BlinnPhong => &[Gate::Gated, Gate::Ungated, Gate::TimesNl],
        Model::CookTorrance => &[Gate::Gated, Gate::Ungated],
        Model::Aniso => &[Gate::TimesNl, Gate::Gated, Gate::Ungated],
        _ => &[Gate::Gated],
    };
    // Per gate, a coarse grid of the nonlinear constant on about 3000 points,
    // then a golden-section search around its best on about 6000; the gate
    // whose search ends lowest wins (a gate chosen on the grid alone can be the
    // wrong one where N.L is small over the highlight, as in a grazing light).
    let points: usize = ps.iter().map(|p| p.points.len()).sum();
    let coarse = (points / 3000).max(1);
    let stride = (points / 6000).max(1);
    let (gate, theta) = match model.nonlinear() {
        None => (Gate::Gated, None),
        Some((_, lo, hi)) => {
            let (lo, hi) = (lo.ln(), hi.ln());
            let steps = 24;
            let at = |k: usize| lo + (hi - lo) * k as f64 / steps as f64;
            let mut best = (f64::INFINITY, Gate::Gated, 1.0);
            for &gate in gates {
                let k = (0..=steps)
                    .map(|k| (solve(ps, at(k).exp(), gate, coarse).1, k))
                    .min_by(|a, b| a.0.total_cmp(&b.0))
                    .map_or(0, |(_, k)| k);
                let (theta, rms) = golden(
                    |x| solve(ps, x.exp(), gate, stride).1,
                    at(k.saturating_sub(1)),
                    at((k + 1).min(steps)),
                );
                if rms < best.0 {
                    best = (rms, gate, theta.exp());
                }
            }
            (best.1, Some(best.2))
        }
    };
    let (weights, rms) = solve(ps, theta.unwrap_or(1.0), gate, 1);
    (gate, theta, weights, rms)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gauss_solves_a_small_system_and_leaves_an_unused_term_at_zero() {
        let mut a = [[0.0; MAX_TERMS]; MAX_TERMS];
        a[0][0] = 2.0;
        a[0][1] = 1.0;
        a[1][0] = 1.0;
        a[1][1] = 3.0;
        let x = gauss(a, [5.0, 10.0, 0.0, 0.0], 3);
        assert!(
            (x[0] - 1.0).abs() < 1e-9 && (x[1] - 3.0).abs() < 1e-9,
            "{x:?}"
        );
        assert_eq!(x[2], 0.0);
    }
}
